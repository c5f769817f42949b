"""Controllers closing the loop around the wheel, and the demo that shows them."""
import time
from types import SimpleNamespace

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from std_msgs.msg import Bool, Float64, Float64MultiArray

from squeal_ros.nodes.controller import ControllerNode
from squeal_ros.nodes.demo import run_demo
from squeal_ros.nodes.wheel import WheelNode

from loop import run_closed_loop

P = Parameter


def demo(ctx, strategy, duration, on, off, noise=0.0):
    return run_demo(SimpleNamespace(strategy=strategy, duration=duration, control_on=on,
                                    control_off=off, plot=None, noise_psd=noise), context=ctx)


def levels(summary):
    return {p['phase']: p['tone_level_db'] for p in summary['phases']}


def _lockstep_run(ctx, seconds):
    return run_closed_loop(ctx, seconds, wheel=[
        P('lockstep', value=True), P('real_time_factor', value=0.0),
        P('block_duration', value=0.00015), P('lockstep_timeout', value=5.0)], controller=[
        P('strategy', value='active'), P('target_frequency', value=6460.0)], timeout=60)


def test_lockstep_closed_loop_is_deterministic(ros_context):
    t1, v1, c1 = _lockstep_run(ros_context, 0.1)
    t2, v2, c2 = _lockstep_run(ros_context, 0.1)
    n = min(len(v1), len(v2))
    assert n >= int(0.1 / 6e-6)
    assert c1['lockstep_timeout'] == 0 and c2['lockstep_timeout'] == 0
    assert np.array_equal(t1[:n], t2[:n]) and np.array_equal(v1[:n], v2[:n])


def test_controller_survives_a_missing_wheel_and_a_wheel_restart(ros_context):
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='friction_modifier'), P('trigger_hold', value=0.0),
        P('target_node', value='no_such_wheel')])
    src = rclpy.create_node('squeal_source', context=ros_context)
    pub = src.create_publisher(Bool, 'squealing', 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(ctl)
    ex.add_node(src)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.5:
        pub.publish(Bool(data=True))
        start = time.monotonic()
        ex.spin_once(timeout_sec=0.05)
        assert time.monotonic() - start < 1.0          # never blocks on the absent wheel
    assert ctl.counts['service_unavailable'] >= 1 and not ctl.acting
    ex.remove_node(ctl)
    ctl.destroy_node()
    # active controller: the wheel goes away and comes back (time restarts at 0)
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='active'), P('target_frequency', value=6460.0)])
    ex.add_node(ctl)
    for _round in range(2):
        wheel = WheelNode(context=ros_context, parameter_overrides=[
            P('real_time_factor', value=1.0)])
        ex.add_node(wheel)
        sent = ctl.counts['blocks_sent']
        t0 = time.monotonic()
        while time.monotonic() - t0 < 1.5:
            ex.spin_once(timeout_sec=0.02)
        assert ctl.counts['blocks_sent'] > sent + 20
        wheel.stop()
        ex.remove_node(wheel)
        wheel.destroy_node()
    assert ctl.counts['gap'] >= 1                      # the restart was seen and handled
    ex.shutdown()
    ctl.destroy_node()
    src.destroy_node()


def test_killed_controller_does_not_hang_a_lockstep_wheel(ros_context):
    wheel = WheelNode(context=ros_context, autostart=False, parameter_overrides=[
        P('lockstep', value=True), P('lockstep_timeout', value=0.05),
        P('block_duration', value=0.001), P('real_time_factor', value=0.0)])
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='active'), P('target_frequency', value=6460.0)])
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(wheel)
    ex.add_node(ctl)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.0:
        ex.spin_once(timeout_sec=0.02)
    wheel.start()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.0:
        ex.spin_once(timeout_sec=0.02)
    ex.remove_node(ctl)
    ctl.destroy_node()
    before = wheel.counts()['lockstep_timeout']
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.0:
        ex.spin_once(timeout_sec=0.02)
    assert wheel.counts()['lockstep_timeout'] > before + 5     # advances on timeouts
    wheel.stop()
    ex.shutdown()
    wheel.destroy_node()


def test_unanswered_parameter_call_times_out_and_the_measure_still_acts_later(ros_context):
    """A wheel whose parameter service never answers: no false 'applied', a timeout, retry."""
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='friction_modifier'), P('trigger_hold', value=0.0),
        P('target_node', value='mute_wheel')])
    mute = rclpy.create_node('mute_wheel', context=ros_context)
    mute.declare_parameter('friction.gamma', 15000.0)
    src = rclpy.create_node('squeal_source2', context=ros_context)
    pub = src.create_publisher(Bool, 'squealing', 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(ctl)
    ex.add_node(src)
    wheel_ex = SingleThreadedExecutor(context=ros_context)   # not spun: requests go unanswered
    wheel_ex.add_node(mute)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 4.0:
        pub.publish(Bool(data=True))
        ex.spin_once(timeout_sec=0.05)
    assert ctl.counts['service_timeout'] >= 1
    assert not ctl.acting and not any('applied' in a['action'] for a in ctl.actions)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 5.0 and not ctl.acting:   # the wheel answers again
        pub.publish(Bool(data=True))
        ex.spin_once(timeout_sec=0.02)
        wheel_ex.spin_once(timeout_sec=0.02)
    assert ctl.acting
    assert mute.get_parameter('friction.gamma').value == pytest.approx(2000.0)
    ctl.set_parameters([P('enabled', value=False)])           # release restores gamma
    t0 = time.monotonic()
    while time.monotonic() - t0 < 5.0 and ctl.acting:
        ex.spin_once(timeout_sec=0.02)
        wheel_ex.spin_once(timeout_sec=0.02)
    assert not ctl.acting and mute.get_parameter('friction.gamma').value == 15000.0
    ex.shutdown()
    wheel_ex.shutdown()
    for n in (ctl, mute, src):
        n.destroy_node()


def test_switching_strategy_releases_the_measure_in_force(ros_context):
    from std_msgs.msg import Float64
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='crabbing_speed'), P('trigger_hold', value=0.0)])
    src = rclpy.create_node('squeal_source3', context=ros_context)
    pub = src.create_publisher(Bool, 'squealing', 10)
    speeds = []
    src.create_subscription(Float64, 'crabbing_speed', lambda m: speeds.append(m.data), 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(ctl)
    ex.add_node(src)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2.0 and not ctl.acting:
        pub.publish(Bool(data=True))
        ex.spin_once(timeout_sec=0.05)
    assert ctl.acting
    ctl.set_parameters([P('strategy', value='friction_modifier')])
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.0:
        ex.spin_once(timeout_sec=0.05)
    assert speeds[0] == pytest.approx(5e-6) and speeds[-1] == pytest.approx(50e-6)
    ex.shutdown()
    ctl.destroy_node()
    src.destroy_node()


def test_friction_modifier_is_reapplied_to_a_restarted_wheel(ros_context):
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='friction_modifier'), P('trigger_hold', value=0.0),
        P('release_after', value=3600.0)])
    src = rclpy.create_node('squeal_source4', context=ros_context)
    pub = src.create_publisher(Bool, 'squealing', 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(ctl)
    ex.add_node(src)
    for round_ in range(2):
        wheel = WheelNode(context=ros_context, parameter_overrides=[
            P('real_time_factor', value=1.0)])
        ex.add_node(wheel)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 6.0 and \
                wheel.get_parameter('friction.gamma').value != 2000.0:
            pub.publish(Bool(data=True))
            ex.spin_once(timeout_sec=0.02)
        assert wheel.get_parameter('friction.gamma').value == 2000.0, round_
        wheel.stop()
        ex.remove_node(wheel)
        wheel.destroy_node()
    assert ctl.acting and any('again' in a['action'] for a in ctl.actions)
    ex.shutdown()
    ctl.destroy_node()
    src.destroy_node()


def test_controller_subscribes_to_contact_velocity_only_under_force_strategies(ros_context):
    """Operational measures need no velocity: no subscription, so no per-block CPU."""
    ctl = ControllerNode(context=ros_context, parameter_overrides=[
        P('strategy', value='friction_modifier'), P('enabled', value=False)])
    probe = rclpy.create_node('velocity_graph_probe', context=ros_context)
    pub = probe.create_publisher(Float64MultiArray, 'contact_velocity', 10)
    fpub = probe.create_publisher(Float64, 'squeal_frequency', 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(ctl)
    ex.add_node(probe)

    def settle(expected: tuple[int, int]) -> tuple[int, int]:
        end = time.monotonic() + 5
        while (pub.get_subscription_count(), fpub.get_subscription_count()) != expected \
                and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        return pub.get_subscription_count(), fpub.get_subscription_count()
    try:
        assert settle((0, 0)) == (0, 0)
        for strategy, expected in (('active', (1, 1)), ('crabbing_speed', (0, 0)),
                                   ('dither', (1, 0)), ('friction_modifier', (0, 0))):
            assert ctl.set_parameters([P('strategy', value=strategy)])[0].successful
            assert settle(expected) == expected, strategy
    finally:
        ex.shutdown()
        ctl.destroy_node()
        probe.destroy_node()


def test_demo_plot_marks_when_control_is_on(ros_context, tmp_path, monkeypatch):
    from types import SimpleNamespace

    from matplotlib.figure import Figure
    figures = []
    real = Figure.savefig
    monkeypatch.setattr(Figure, 'savefig', lambda fig, *a, **k: (figures.append(fig),
                                                                 real(fig, *a, **k)))
    png = tmp_path / 'demo.png'
    opts = SimpleNamespace(strategy='dither', duration=0.8, control_on=0.3, control_off=0.6,
                           plot=str(png), noise_psd=0.0)
    run_demo(opts, context=ros_context)
    assert png.stat().st_size > 20000 and len(figures) == 1
    spans = [p for p in figures[0].axes[0].patches if 'control on' in str(p.get_label())]
    assert len(spans) == 1
    x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()   # a Rectangle
    assert x0 == pytest.approx(0.3) and x1 == pytest.approx(0.6)
