"""MCAP rosbag2 recordings without a ROS graph: written, compressed, split, truncated and
read back sample for sample."""
import numpy as np
import pytest
from rclpy.serialization import serialize_message

from squeal_ros.io.recording import BagRecorder, bag_summary, read_bag_blocks
from squeal_ros.nodes.blocks import make_block

from block_series import tone_blocks
from helpers import ROOT


def test_bag_round_trip_without_ros_graph(tmp_path):
    t = np.arange(3000) * 6e-6
    v = 5e-5 * np.sin(2 * np.pi * 6460 * t)
    path = tmp_path / 'bag'
    with BagRecorder(path, {'/wheel/contact_velocity': 'std_msgs/msg/Float64MultiArray'}) as rec:
        for i in range(0, 3000, 1000):
            rec.write('/wheel/contact_velocity', 1_000_000 + i,
                      serialize_message(make_block(t[i:i + 1000], v[i:i + 1000])))
    assert (path / 'metadata.yaml').exists()
    assert list(path.glob('*.mcap'))
    assert bag_summary(path) == {'/wheel/contact_velocity': 3}
    t2, v2, topic = read_bag_blocks(path, 'contact_velocity')
    assert topic == '/wheel/contact_velocity'
    assert np.array_equal(t2, t) and np.array_equal(v2, v)


def test_recorder_refuses_to_overwrite(tmp_path):
    with pytest.raises(FileExistsError):
        BagRecorder(tmp_path, {'/x/contact_velocity': 'std_msgs/msg/Float64MultiArray'})


def test_cli_analyzes_a_recording_with_a_dropped_block(tmp_path, capsys):
    import json

    from squeal_ros.cli import main
    from squeal_ros.model.iteration import simulate
    from squeal_ros.model.system import build_model
    run = simulate(build_model({}), 0.3)
    path = tmp_path / 'bag'
    with BagRecorder(path, {'/contact_velocity': 'std_msgs/msg/Float64MultiArray',
                            '/friction_force': 'std_msgs/msg/Float64MultiArray'}) as rec:
        for k, i in enumerate(range(0, len(run.t), 1667)):
            if k == 10:
                continue                                    # a dropped block
            sl = slice(i, i + 1667)
            rec.write('/contact_velocity', i, serialize_message(make_block(run.t[sl],
                                                                           run.velocity[sl])))
            rec.write('/friction_force', i, serialize_message(make_block(
                run.t[sl], run.friction_force[sl])))
    assert main(['analyze', str(path), '--params-file', f'{ROOT}/config/wheel.yaml',
                 '--json']) == 0
    verdict = json.loads(capsys.readouterr().out)
    assert verdict['gaps'] == 1 and verdict['mode'] == [3, 1]
    assert verdict['frequency_hz'] == pytest.approx(6460, rel=0.005)


def _write_bag(path, raws, **options):
    with BagRecorder(path, {'/contact_velocity': 'std_msgs/msg/Float64MultiArray'},
                     **options) as rec:
        for k, raw in enumerate(raws):
            rec.write('/contact_velocity', 10**9 + k * 10**7, raw)   # 100 blocks/s
    return rec


@pytest.mark.parametrize('compression', ['zstd', 'lz4'])
def test_chunks_are_compressed_and_read_back_by_an_independent_reader(tmp_path, compression):
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    t, v, raws = tone_blocks(60)
    _write_bag(tmp_path / 'plain', raws, compression='none')
    _write_bag(tmp_path / 'packed', raws, compression=compression)
    size = {name: sum(f.stat().st_size for f in (tmp_path / name).glob('*.mcap'))
            for name in ('plain', 'packed')}
    # noisy doubles: zstd saves ~20 %, lz4 (fast, byte-oriented) little - both smaller
    assert size['packed'] < (0.85 if compression == 'zstd' else 1.0) * size['plain'], size
    (mcap_file,) = (tmp_path / 'packed').glob('*.mcap')
    with open(mcap_file, 'rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert chunks and {c.compression for c in chunks} == {compression}
    t2, v2, _ = read_bag_blocks(tmp_path / 'packed', 'contact_velocity')
    assert np.array_equal(t2, t) and np.array_equal(v2, v)
    # rosbags (not our reader) opens the bag directory too: metadata.yaml + MCAP summary
    with AnyReader([tmp_path / 'packed'],
                   default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        assert [c.msgcount for c in reader.connections] == [60]
        got = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert np.array_equal(np.concatenate([np.asarray(m.data)[1667:] for m in got]), v)


def test_bag_splits_by_size_and_by_duration(tmp_path):
    import yaml
    t, v, raws = tone_blocks(50)
    _write_bag(tmp_path / 'by_size', raws, compression='none', split_size=300_000)
    files = sorted((tmp_path / 'by_size').glob('*.mcap'))
    assert len(files) >= 4                      # 50 x 26.7 kB in files of ~300 kB
    info = yaml.safe_load((tmp_path / 'by_size' / 'metadata.yaml').read_text())
    info = info['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == [f'by_size_{i}.mcap' for i in range(len(files))]
    assert sum(f['message_count'] for f in info['files']) == 50 == info['message_count']
    t2, v2, _ = read_bag_blocks(tmp_path / 'by_size', 'contact_velocity')
    assert np.array_equal(t2, t) and np.array_equal(v2, v)
    _write_bag(tmp_path / 'by_time', raws, split_duration=0.1)     # 10 blocks per file
    info = yaml.safe_load((tmp_path / 'by_time' / 'metadata.yaml').read_text())
    counts = [f['message_count'] for f in info['rosbag2_bagfile_information']['files']]
    assert counts == [10] * 5
    assert bag_summary(tmp_path / 'by_time') == {'/contact_velocity': 50}


def test_recorder_refuses_unknown_compression(tmp_path):
    with pytest.raises(ValueError, match='allowed: zstd, lz4, none'):
        BagRecorder(tmp_path / 'x', {'/contact_velocity': 'std_msgs/msg/Float64MultiArray'},
                    compression='gzip')


def test_truncated_file_reads_up_to_its_last_complete_chunk(tmp_path):
    from squeal_ros.io.mcap_bag import ScanReport, scan_bag
    t, v, raws = tone_blocks(40)
    _write_bag(tmp_path / 'bag', raws, chunk_size=100_000)      # ~4 blocks per chunk
    (f,) = (tmp_path / 'bag').glob('*.mcap')
    data = f.read_bytes()
    f.write_bytes(data[:len(data) // 2])                          # cut inside a chunk
    report = ScanReport()
    n = sum(1 for _ in scan_bag(tmp_path / 'bag', None, report))
    assert report.truncated == [f.name]
    assert 8 <= n < 40 and n % 4 == 0
    t2, v2, _ = read_bag_blocks(tmp_path / 'bag', 'contact_velocity')
    assert np.array_equal(t2, t[:t2.size]) and np.array_equal(v2, v[:v2.size])
