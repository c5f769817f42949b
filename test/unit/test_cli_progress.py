"""Progress of long commands: whole lines in logs, and a bag analysed with one type store."""
import json

import pytest

from helpers import config, run_cli


def test_progress_for_logs_is_whole_lines(capsys):
    code, _, err = run_cli(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                           '--duration', '0.05', '--json', '--progress')
    assert code == 0 and '\r' not in err
    lines = [ln for ln in err.splitlines() if ln.startswith('simulating 0.05 s [')]
    assert lines and lines[-1].split(']')[1].strip().startswith('100%'), err


@pytest.fixture
def bag(tmp_path):
    from rclpy.serialization import serialize_message

    from squeal_ros.io.recording import BagRecorder
    from squeal_ros.model.iteration import simulate
    from squeal_ros.nodes.blocks import make_block

    from helpers import case_model
    run = simulate(case_model('fig8b.yaml'), 1.0)
    path = tmp_path / 'bag'
    with BagRecorder(path, {'/contact_velocity': 'std_msgs/msg/Float64MultiArray',
                            '/friction_force': 'std_msgs/msg/Float64MultiArray'}) as rec:
        for i in range(0, len(run.t), 1667):
            sl = slice(i, i + 1667)
            for topic, x in (('/contact_velocity', run.velocity), ('/friction_force',
                                                                   run.friction_force)):
                rec.write(topic, i, serialize_message(make_block(run.t[sl], x[sl])))
    return path


def test_analyze_reads_a_bag_with_one_type_store_and_shows_progress(capsys, bag,
                                                                    monkeypatch):
    """The Jazzy type store (which compiles its codecs on first use, 25 ms per message
    when one was made per message: 1.5 MB/s of bag) is built once for all the messages of
    all reads; the read rate itself is a benchmark figure (benchmarks/bench_analyze.py)."""
    import os

    import rosbags.typesys

    from squeal_ros.io import mcap_bag
    from squeal_ros.io.recording import read_run
    built = []
    real = rosbags.typesys.get_typestore
    monkeypatch.setattr(rosbags.typesys, 'get_typestore',
                        lambda *a, **k: built.append(1) or real(*a, **k))
    mcap_bag._typestore.cache_clear()
    read_run(bag)
    t, v, F, _ = read_run(bag)
    assert t.size == v.size == F.size > 160000
    assert len(built) == 1
    code, out, err = run_cli(capsys, 'analyze', str(bag), '--json', '--progress')
    assert code == 0 and json.loads(out)['status'] == 'squeal'
    assert 'reading bag [' in err and '100%' in err.splitlines()[-1] and '\r' not in err
    assert os.path.basename(str(bag)) == 'bag'
