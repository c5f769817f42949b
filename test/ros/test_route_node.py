"""The ``route`` node drives a wheel from its /clock, and survives a wheel restart;
the wheel's sound_pressure block and the spectrum node's sound_level_a."""
import math
import os

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64, Float64MultiArray

from squeal_ros.model.iteration import Simulator
from squeal_ros.model.sound_replay import PressureStream
from squeal_ros.model.system import build_model
from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.route import RouteNode
from squeal_ros.nodes.spectrum import SpectrumNode
from squeal_ros.nodes.wheel import BLOCK_QOS, WheelNode
from squeal_ros.params import ParameterError

from conftest import ROOT
from helpers import Spinner, wait
from topic_recorder import Recorder

RIG = os.path.join(ROOT, 'config', 'rig_sweep.yaml')


def _wheel(ctx, **params):
    over = [Parameter(k, value=v) for k, v in
            {'crabbing_speed': 0.0, 'real_time_factor': 2.0, **params}.items()]
    return WheelNode(context=ctx, parameter_overrides=over)


def test_route_node_drives_the_wheel_and_survives_a_restart(ros_context):
    route = RouteNode(context=ros_context,
                      parameter_overrides=[Parameter('route_file', value=RIG)])
    rec = Recorder(ros_context, {'contact_velocity': Float64MultiArray})
    ex_r = SingleThreadedExecutor(context=ros_context)
    ex_r.add_node(route)
    spin_r = Spinner(ex_r)
    ex_rec = SingleThreadedExecutor(context=ros_context)
    ex_rec.add_node(rec.node)
    spin_rec = Spinner(ex_rec)
    wheels = []
    try:
        for attempt in range(2):
            wheel = _wheel(ros_context)
            wheels.append(wheel)
            ex_w = SingleThreadedExecutor(context=ros_context)
            ex_w.add_node(wheel)
            spin_w = Spinner(ex_w)
            try:
                wait(lambda wheel=wheel: wheel.sample * 6e-6 > 0.6, 60, 'wheel at 0.6 s')
                t = wheel.sample * 6e-6
                # V follows the route's V(t) of the wheel's time (within a few blocks)
                assert wheel.crabbing_speed == pytest.approx(
                    route.route.state(t).crabbing_speed, abs=6e-5 * 0.1)
                assert wheel.crabbing_speed > 1e-5
            finally:
                spin_w.close()
                wheel.stop()
            if attempt == 0:
                assert route.jumps_back == 0
                blocks = [read_block(m) for m in rec.get('contact_velocity')]
                early = [np.max(np.abs(x)) for t, x in blocks if t[-1] < 0.12]
                late = [np.max(np.abs(x)) for t, x in blocks if 0.45 < t[0] < 0.6]
                assert early and late
                assert max(early) < 3e-6 < 1.5e-5 < min(late)     # quiet, then squeal
                wheel.destroy_node()
                wheels.pop()
        assert route.jumps_back >= 1       # the second wheel restarted time at 0
    finally:
        spin_r.close()
        spin_rec.close()
        for w in wheels:
            w.destroy_node()
        route.destroy_node()
        rec.node.destroy_node()


def test_route_node_refuses_a_missing_or_bad_route(ros_context, tmp_path):
    with pytest.raises(ParameterError, match='route_file'):
        RouteNode(context=ros_context)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('route:\n  parameters: {operation.mode: rig, operation.rig_radius: 0.2, '
                   'operation.rig_angular_speed: 1.0}\n  misalignment: [[0, 0], [-1, 0]]\n')
    with pytest.raises(ParameterError, match='misalignment'):
        RouteNode(context=ros_context, parameter_overrides=[Parameter('route_file',
                                                                      value=str(bad))])


def test_wheel_sound_pressure_equals_offline_and_spectrum_gives_sound_level_a(ros_context):
    wheel = WheelNode(context=ros_context, autostart=False, parameter_overrides=[
        Parameter('real_time_factor', value=2.0),
        Parameter('modes.loss_factor', value=[0.07, 0.07, 0.07, 0.004, 0.02])])
    spec = SpectrumNode(context=ros_context)
    rec = Recorder(ros_context, {'sound_pressure': Float64MultiArray,
                                 'sound_level_a': Float64})
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (spec, rec.node):
        ex.add_node(n)
    spin = Spinner(ex)
    ex_w = SingleThreadedExecutor(context=ros_context)
    ex_w.add_node(wheel)
    spin_w = Spinner(ex_w)
    try:
        wait(lambda: wheel._sound.pub.get_subscription_count() >= 2, 10, "discovery")
        wheel.start()
        wait(lambda: len(rec.get('sound_level_a')) >= 3, 60, 'sound_level_a')
        wheel.stop()
        blocks = [read_block(m) for m in rec.get('sound_pressure')]
        sim, ps = Simulator(build_model(wheel.model.params)), PressureStream()
        ps.before(sim)
        n = max(int(round(t[-1] / 6e-6)) + 1 for t, _ in blocks)
        ref = ps.pressure(sim.advance(n))
        for t, p in blocks:
            k = int(round(t[0] / 6e-6))
            np.testing.assert_allclose(p, ref[k:k + len(p)], rtol=0,
                                       atol=1e-9 * np.max(np.abs(ref)))
        levels = [m.data for m in rec.get('sound_level_a')]
        assert all(math.isfinite(x) for x in levels)
        # the limit cycle's level, as the offline A-weighting of the same signal gives it
        from squeal_ros.analysis.spectra import welch_psd
        from squeal_ros.analysis.weighting import a_weighted_level_db
        f, psd = welch_psd(ref[-int(round(0.1 / 6e-6)):], 1 / 6e-6, segment_duration=0.02)
        assert levels[-1] == pytest.approx(a_weighted_level_db(f, psd), abs=0.2)
    finally:
        spin.close()
        spin_w.close()
        for n in (wheel, spec, rec.node):
            n.destroy_node()


def test_demo_with_a_route_shows_position_radius_v_and_level(ros_context, capsys):
    from types import SimpleNamespace

    from squeal_ros.nodes.demo import run_demo
    route = os.path.join(ROOT, 'config', 'route_tight_curve.yaml')
    summary = run_demo(SimpleNamespace(strategy='friction_modifier', duration=0.6,
                                       control_on=5.0, control_off=6.0, plot=None,
                                       noise_psd=0.0, route=route), context=ros_context)
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if ln.startswith('t = ')]
    assert any(' mm, R ' in ln and 'um/s' in ln and 'dB(A)' in ln and 'SQUEAL' in ln
               for ln in lines), out
    before = {p['phase']: p for p in summary['phases']}['before']
    assert before['frequency_hz'] == pytest.approx(6460, rel=0.01)


def test_wheel_takes_the_rolling_speed_of_the_creep_curve_law(ros_context):
    wheel = _wheel(ros_context, **{'friction.law': 'creep_curve', 'real_time_factor': 1.0,
                                   'crabbing_speed': 5e-5})
    node = Node('pub', context=ros_context)
    pub = node.create_publisher(Float64, 'rolling_speed', BLOCK_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(wheel)
    ex.add_node(node)
    spin = Spinner(ex)
    try:
        wait(lambda: pub.get_subscription_count() >= 1, 10, 'discovery')
        pub.publish(Float64(data=0.125))
        wait(lambda: wheel.model.friction.coeffs[1] == 0.125, 10, 'U applied')
        assert wheel.model.params['friction.rolling_speed'] == 0.125
        pub.publish(Float64(data=float('nan')))
        wait(lambda: wheel.counts()['rolling_speed.invalid'] == 1, 10, 'refusal counted')
        assert wheel.model.friction.coeffs[1] == 0.125
    finally:
        spin.close()
        wheel.destroy_node()
        node.destroy_node()


def test_wheel_v_follows_operation_parameters_at_run_time(ros_context):
    wheel = _wheel(ros_context, **{'operation.mode': 'rig', 'operation.rig_radius': 0.2,
                                   'operation.rig_angular_speed': 1.0,
                                   'operation.rig_misalignment': 2.5e-4})
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(wheel)
    spin = Spinner(ex)
    try:
        assert wheel.crabbing_speed == pytest.approx(0.2 * math.sin(2.5e-4))
        res = wheel.set_parameters([Parameter('operation.rig_misalignment', value=1e-4)])
        assert res[0].successful
        wait(lambda: wheel.crabbing_speed == pytest.approx(0.2 * math.sin(1e-4)), 10,
              'V from the new misalignment')
        res = wheel.set_parameters([Parameter('operation.rig_radius', value=0.0)])
        assert not res[0].successful and 'operation.rig_radius' in res[0].reason
    finally:
        spin.close()
        wheel.destroy_node()


def test_lockstep_route_run_is_the_offline_run_bit_for_bit(ros_context):
    """Squeal starts and stops where the route says, deterministic with lockstep: the live
    blocks equal ``simulate --route`` sample for sample."""
    from squeal_ros.runs.pipeline import simulate_route
    wheel = WheelNode(context=ros_context, autostart=False, parameter_overrides=[
        Parameter('crabbing_speed', value=0.0), Parameter('lockstep', value=True),
        Parameter('lockstep_timeout', value=30.0), Parameter('real_time_factor', value=0.0)])
    route = RouteNode(context=ros_context, parameter_overrides=[
        Parameter('route_file', value=RIG), Parameter('route_lockstep', value=True)])
    rec = Recorder(ros_context, {'contact_velocity': Float64MultiArray})
    exs = []
    for n in (wheel, route, rec.node):
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(n)
        exs.append(Spinner(ex))
    try:
        wait(lambda: route._client.services_are_ready()
              and wheel._pub_v.get_subscription_count() >= 1
              and route._pub_u.get_subscription_count() >= 1, 20, 'discovery')
        wheel.start()
        wait(lambda: wheel.sample * 6e-6 >= 0.4, 120, 'wheel at 0.4 s')
        wheel.stop()
        assert wheel.counts()['lockstep_timeout'] == 0
        blocks = [read_block(m) for m in rec.get('contact_velocity')]
        model = build_model({'crabbing_speed': 0.0})
        n = max(int(round(t[-1] / 6e-6)) + 1 for t, _ in blocks)
        ref = simulate_route(model, route.route, n * 6e-6)
        assert len(blocks) > 30
        for t, v in blocks:
            k = int(round(t[0] / 6e-6))
            assert np.array_equal(v, ref.velocity[k:k + len(v)]), f'block at {t[0]:.4f} s'
        early = [np.max(np.abs(v)) for t, v in blocks if t[-1] < 0.12]
        late = [np.max(np.abs(v)) for t, v in blocks if t[0] > 0.3]
        assert max(early) < 3e-6 < 5e-6 < min(late)      # squeals past the threshold angle
    finally:
        for sp in exs:
            sp.close()
        for n in (wheel, route, rec.node):
            n.destroy_node()


def test_sound_pressure_can_be_switched_off(ros_context):
    wheel = _wheel(ros_context, publish_sound_pressure=False)
    rec = Recorder(ros_context, {'sound_pressure': Float64MultiArray,
                                 'contact_velocity': Float64MultiArray})
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (wheel, rec.node):
        ex.add_node(n)
    spin = Spinner(ex)
    try:
        wait(lambda: len(rec.get('contact_velocity')) >= 20, 30, 'blocks')
        assert rec.get('sound_pressure') == []
        assert wheel.set_parameters([Parameter('publish_sound_pressure', value=True)])[0] \
            .successful
        wait(lambda: len(rec.get('sound_pressure')) >= 3, 30, 'sound_pressure')
    finally:
        spin.close()
        for n in (wheel, rec.node):
            n.destroy_node()


def test_lockstep_route_sets_the_rolling_speed_of_a_creep_curve_wheel(ros_context):
    """The route file runs the default stick/slip law, the wheel its own creep_curve: the
    node follows the wheel's law and sets U = Omega r_t = 0.2 m/s along with V."""
    wheel = WheelNode(context=ros_context, autostart=False, parameter_overrides=[
        Parameter('crabbing_speed', value=0.0), Parameter('lockstep', value=True),
        Parameter('lockstep_timeout', value=30.0), Parameter('real_time_factor', value=0.0),
        Parameter('friction.law', value='creep_curve')])
    route = RouteNode(context=ros_context, parameter_overrides=[
        Parameter('route_file', value=RIG), Parameter('route_lockstep', value=True)])
    assert route.route.values['friction.law'] == 'stick_slip'
    exs = []
    for n in (wheel, route):
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(n)
        exs.append(Spinner(ex))
    try:
        wait(lambda: route._client.services_are_ready()
              and route._pub_u.get_subscription_count() >= 1, 20, 'discovery')
        assert wheel.get_parameter('friction.rolling_speed').value == 0.05
        wheel.start()
        wait(lambda: wheel.sample * 6e-6 >= 0.05, 60, 'wheel at 0.05 s')
        wheel.stop()
        assert wheel.get_parameter('friction.rolling_speed').value == pytest.approx(0.2)
        assert wheel.counts()['lockstep_timeout'] == 0
    finally:
        for sp in exs:
            sp.close()
        for n in (wheel, route):
            n.destroy_node()


def test_wheel_warns_when_operation_parameters_leave_the_laws_range(ros_context):
    """Rig at 0.05 rad: V = 10 mm/s, far beyond the stick/slip law's range: a warning at
    configure, none after a change back to the paper's 50 um/s, one again on the way out."""
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    logs = []
    probe = Node('law_probe', context=ros_context)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    probe.create_subscription(Log, '/rosout', lambda m: logs.append(m), qos)

    def law_warnings():
        return [m.msg for m in list(logs) if m.name == 'wheel' and 'stick_slip diverges' in m.msg]
    wheel = _wheel(ros_context, **{'operation.mode': 'rig', 'operation.rig_radius': 0.2,
                                   'operation.rig_angular_speed': 1.0,
                                   'operation.rig_misalignment': 0.05})
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (wheel, probe):
        ex.add_node(n)
    spin = Spinner(ex)
    try:
        wait(lambda: len(law_warnings()) == 1, 20, 'the warning of configure on /rosout')
        assert 'V = 0.01 m/s' in law_warnings()[0]
        assert wheel.set_parameters([Parameter('operation.rig_misalignment',
                                               value=2.5e-4)])[0].successful
        assert wheel.set_parameters([Parameter('operation.rig_misalignment',
                                               value=0.04)])[0].successful
        wait(lambda: len(law_warnings()) == 2, 20, 'the warning of the change on /rosout')
        assert 'V = 0.008 m/s' in law_warnings()[1]
    finally:
        spin.close()
        wheel.destroy_node()
        probe.destroy_node()


def test_an_unreadable_route_file_is_refused_naming_the_parameter(ros_context):
    with pytest.raises(ParameterError) as err:
        RouteNode(context=ros_context,
                  parameter_overrides=[Parameter('route_file', value='no/such/route.yaml')])
    assert err.value.name == 'route_file' and 'cannot read no/such/route.yaml' in str(err.value)


def test_route_node_warns_when_its_route_leaves_the_laws_range(ros_context, tmp_path):
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    fast = tmp_path / 'fast.yaml'
    fast.write_text('route:\n  parameters: {operation.mode: curve, operation.wheelbase: 2.5}\n'
                    '  segments: [{type: straight, length: 1.0}, {type: curve, length: 5.0, '
                    'radius: 100}]\n  speed: [[0, 5.0]]\n')
    logs = []
    probe = Node('route_law_probe', context=ros_context)
    probe.create_subscription(Log, '/rosout', logs.append, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(probe)
    spin = Spinner(ex)
    route = None
    try:
        route = RouteNode(context=ros_context,
                          parameter_overrides=[Parameter('route_file', value=str(fast))])
        wait(lambda: any('route reaches V = 0.125 m/s at t = 0.2 s' in m.msg
                          and 'stick_slip diverges' in m.msg for m in list(logs)), 20,
              'the warning on /rosout')
    finally:
        spin.close()
        if route is not None:
            route.destroy_node()
        probe.destroy_node()
