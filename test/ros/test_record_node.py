"""The record node in this process: live topics into an MCAP bag, read back sample for
sample, and an unknown compression refused."""
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

from squeal_ros.io.recording import bag_summary, read_run
from squeal_ros.nodes.blocks import make_block
from squeal_ros.nodes.record import RecordNode


def test_record_node_writes_live_topics(ros_context, tmp_path):
    out = tmp_path / 'live'
    rec = RecordNode(context=ros_context, parameter_overrides=[
        rclpy.parameter.Parameter('output', value=str(out)),
        rclpy.parameter.Parameter('topics', value=['contact_velocity', 'friction_force',
                                                   'crabbing_speed'])])
    src = rclpy.create_node('source', context=ros_context)
    qos = rclpy.qos.QoSProfile(depth=100, reliability=rclpy.qos.ReliabilityPolicy.RELIABLE)
    pv = src.create_publisher(type(make_block([0.0], [0.0])), 'contact_velocity', qos)
    pf = src.create_publisher(type(make_block([0.0], [0.0])), 'friction_force', qos)
    pc = src.create_publisher(Float64, 'crabbing_speed', qos)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(rec)
    ex.add_node(src)
    deadline = time.monotonic() + 10
    while pv.get_subscription_count() == 0 and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    t = np.arange(2000) * 6e-6
    v = np.cos(t * 1e4) * 1e-5
    for i in range(0, 2000, 500):
        pv.publish(make_block(t[i:i + 500], v[i:i + 500]))
        pf.publish(make_block(t[i:i + 500], 2 * v[i:i + 500]))
        ex.spin_once(timeout_sec=0.01)
    pc.publish(Float64(data=2.5e-5))
    deadline = time.monotonic() + 5
    while sum(rec.recorder.counts.values()) < 9 and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    rec.close()
    ex.shutdown()
    rec.destroy_node()
    src.destroy_node()
    assert bag_summary(out) == {'/contact_velocity': 4, '/friction_force': 4, '/crabbing_speed': 1}
    t2, v2, F2, _ = read_run(out)
    assert np.array_equal(t2, t) and np.array_equal(v2, v) and np.array_equal(F2, 2 * v)


def test_record_node_refuses_an_unknown_compression(ros_context, tmp_path):
    from squeal_ros.params import ParameterError
    with pytest.raises(ParameterError, match="compression: 'gzip' is not offered; allowed: "
                                             'zstd, lz4, none'):
        RecordNode(context=ros_context, parameter_overrides=[
            rclpy.parameter.Parameter('output', value=str(tmp_path / 'x')),
            rclpy.parameter.Parameter('compression', value='gzip')])
    assert not (tmp_path / 'x').exists()


def test_record_node_records_a_wheels_sound_pressure_and_analyze_ignores_it(
        harness, ros_context, tmp_path, capsys):
    import json

    from squeal_ros.cli import main
    from squeal_ros.io.recording import read_bag_blocks
    from squeal_ros.model.iteration import Simulator
    from squeal_ros.model.sound_replay import PressureStream
    from squeal_ros.model.system import build_model

    from helpers import ROOT, Spinner
    from wheel_probe import DT
    wheel, probe = harness(autostart=False, real_time_factor=5.0)
    out = tmp_path / 'sound'
    rec = RecordNode(context=ros_context, parameter_overrides=[
        rclpy.parameter.Parameter('output', value=str(out)),
        rclpy.parameter.Parameter('topics', value=['contact_velocity', 'friction_force',
                                                   'sound_pressure'])])
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(rec)
    spinner = Spinner(ex)
    try:
        probe.wait(lambda: wheel._sound.pub.get_subscription_count() >= 1
                   and all(s.get_publisher_count() >= 1 for s in rec._subs), 10, 'discovery')
        wheel.start()
        probe.wait(lambda: rec.recorder.counts.get('/sound_pressure', 0) >= 50
                   and rec.recorder.counts.get('/contact_velocity', 0) >= 50, 20, '50 blocks')
        wheel.stop()
    finally:
        spinner.close()
        rec.destroy_node()
    assert bag_summary(out)['/sound_pressure'] >= 50
    t, p, topic = read_bag_blocks(out, 'sound_pressure')
    t_v, v, _, _ = read_run(out)
    assert topic == '/sound_pressure'
    # the recorded pressure is the replay of the wheel's own run, sample for sample
    k = np.rint(t / DT).astype(int)
    ref = Simulator(build_model({}))
    ps = PressureStream()
    ps.before(ref)
    run = ref.advance(int(max(k[-1], np.rint(t_v[-1] / DT))) + 1)
    p_off = ps.pressure(run)
    scale = np.max(np.abs(p_off))
    assert scale > 0 and len(k) >= 50 * 1667
    np.testing.assert_allclose(p, p_off[k], rtol=0, atol=1e-9 * scale)
    k_v = np.rint(t_v / DT).astype(int)
    assert np.array_equal(v, run.velocity[k_v])
    # analyze judges the contact velocity beside it; the pressure is no velocity
    assert main(['analyze', str(out), '--params-file', f'{ROOT}/config/wheel.yaml',
                 '--json']) == 0
    verdict = json.loads(capsys.readouterr().out)
    assert verdict['mode'] == [3, 1] and verdict['gaps'] == 0
    assert verdict['frequency_hz'] == pytest.approx(6460, rel=0.005)
    assert main(['analyze', str(out), '--topic', 'sound_pressure']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ['squeal: error: --topic sound_pressure: the sound pressure [Pa] at the '
                   "receiver (blocks; its dB(A) is the spectrum node's sound_level_a); "
                   'analyze judges a velocity: allowed: /contact_velocity']
