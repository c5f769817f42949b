"""The wheel node on the tram vehicle (``vehicle.file``) driven by the route node in
lockstep along config/route_tram_curve.yaml: quiet on the straight, squeal in the curve at
the offline run's frequency; the route sends V, U and the longitudinal creepage s_x."""
import os
import time

import numpy as np
import yaml
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray

from squeal_ros.model.system import build_model
from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.route import RouteNode
from squeal_ros.nodes.wheel import WheelNode
from squeal_ros.params.vehicle import vehicle_file_params

from conftest import ROOT
from helpers import Spinner, wait
from topic_recorder import Recorder

TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_example.yaml')
ROUTE = os.path.join(ROOT, 'config', 'route_tram_curve.yaml')


def _rms(v):
    return float(np.sqrt(np.mean(np.asarray(v) ** 2)))


def dominant_frequency(v, dt):
    """The frequency [Hz] of the largest peak of the Hann-windowed spectrum of ``v``."""
    spec = np.abs(np.fft.rfft((v - np.mean(v)) * np.hanning(len(v))))
    return float(np.argmax(spec[1:]) + 1) / (len(v) * dt)


def _pair(ctx, route_file):
    wheel = WheelNode(context=ctx, autostart=False, parameter_overrides=[
        Parameter('vehicle.file', value=TRAM), Parameter('crabbing_speed', value=0.0),
        Parameter('lockstep', value=True), Parameter('lockstep_timeout', value=30.0),
        Parameter('real_time_factor', value=0.0)])
    route = RouteNode(context=ctx, parameter_overrides=[
        Parameter('route_file', value=route_file), Parameter('route_lockstep', value=True),
        Parameter('vehicle.file', value=TRAM)])
    return wheel, route


def _run(ctx, wheel, route, until, topics=None):
    rec = Recorder(ctx, topics or {'contact_velocity': Float64MultiArray})
    exs = []
    for n in (wheel, route, rec.node):
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(n)
        exs.append(Spinner(ex))
    try:
        wait(lambda: route._client.services_are_ready()
              and route._pub_u.get_subscription_count() >= 1, 20, 'discovery')
        wheel.start()
        dt = wheel.model.time_step
        wait(lambda: wheel.sample * dt >= until, 300, f'wheel at {until} s')
        wheel.stop()
        assert wheel.counts()['lockstep_timeout'] == 0
        return [read_block(m) for m in rec.get('contact_velocity')], dt
    finally:
        for sp in exs:
            sp.close()
        rec.node.destroy_node()


def test_tram_route_squeals_in_the_curve_and_is_quiet_on_the_straight(ros_context):
    from squeal_ros.runs.pipeline import simulate_route
    wheel, route = _pair(ros_context, ROUTE)
    try:
        started = time.perf_counter()
        blocks, dt = _run(ros_context, wheel, route, 1.6)
        wall = time.perf_counter() - started
        # the vehicle file is loaded into the wheel's parameters at configure
        own = vehicle_file_params(TRAM)
        assert wheel.get_parameter('friction.law').value == 'polach'
        assert wheel.get_parameter('friction.normal_load').value == own['friction.normal_load']
        assert wheel.model.modes.wheel is not None               # the FE wheel
        # the route sent U (the polach law's rolling speed) and s_x (independent wheels: 0)
        assert wheel.get_parameter('friction.rolling_speed').value == \
            route.route.state(1.0).rolling_speed
        assert wheel.get_parameter('friction.longitudinal_creepage').value == 0.0
        t0 = np.array([t[0] for t, _ in blocks])
        peak = np.array([np.max(np.abs(v)) for _, v in blocks])
        # straight: V = 0 until the transition at 1 m (0.24 s): the wheel stays at rest
        straight = peak[t0 < 0.2]
        curve = peak[t0 > 1.3]
        assert straight.size > 10 and curve.size > 10
        assert np.max(straight) < 1e-9 < 1e-3 < np.min(curve)
        # the live blocks are the offline route run's: sample for sample through the
        # straight and the transition (to 0.48 s); in the curve the live wheel rebuilds its
        # model from the parameters per block, the offline run replaces U in place, and the
        # two differ by rounding, so there the level and the frequency are compared
        model = build_model({**vehicle_file_params(TRAM), 'crabbing_speed': 0.0})
        n = max(int(round(t[-1] / dt)) + 1 for t, _ in blocks)
        ref = simulate_route(model, route.route, n * dt)
        diff = 0.0
        for t, v in blocks:
            k = int(round(t[0] / dt))
            if t[-1] < 0.48:
                assert np.array_equal(v, ref.velocity[k:k + len(v)]), f'block at {t[0]:.4f} s'
            diff = max(diff, float(np.max(np.abs(v - ref.velocity[k:k + len(v)]))))
        late_ref = ref.velocity[int(1.3 / dt):n]
        late_live = np.concatenate([v for t, v in blocks if t[0] > 1.3])
        assert abs(_rms(late_live) / _rms(late_ref) - 1) < 0.05
        print(f'live vs offline: largest difference {diff:.3g} m/s '
              f'(peak {np.max(np.abs(ref.velocity)):.3g} m/s)')
        # at the frequency of the offline run's limit cycle
        late = np.concatenate([v for t, v in blocks if t[0] > 1.3])
        f_live = dominant_frequency(late, dt)
        f_ref = dominant_frequency(ref.velocity[int(1.3 / dt):n], dt)
        assert abs(f_live - f_ref) <= 2.0 / (len(late) * dt)
        print(f'tram route to 1.6 s: {wall:.1f} s wall, squeal at {f_live:.1f} Hz')
    finally:
        for n in (wheel, route):
            n.destroy_node()


def test_route_sends_the_longitudinal_creepage_of_a_rigid_axle(ros_context, tmp_path):
    """The same route with rigid axles: s_x = h/R = 0.75/25 = 0.03 in the curve."""
    with open(ROUTE, encoding='utf-8') as fh:
        doc = yaml.safe_load(fh)
    doc['route']['parameters']['operation.bogie'] = 'rigid'
    rigid = tmp_path / 'rigid.yaml'
    rigid.write_text(yaml.safe_dump(doc))
    wheel, route = _pair(ros_context, str(rigid))
    try:
        _run(ros_context, wheel, route, 0.7)
        assert wheel.get_parameter('friction.longitudinal_creepage').value == \
            0.75 / 25.0 == route.route.state(0.65).longitudinal_creepage
    finally:
        for n in (wheel, route):
            n.destroy_node()


def test_a_bad_vehicle_file_is_refused_in_one_line(ros_context, tmp_path):
    import pytest

    from squeal_ros.params import ParameterError
    bad = tmp_path / 'v.yaml'
    bad.write_text('vehicle: {name: x, wheel: {file: nowhere.yaml, load: 40kN}}\n')
    for path, says in ((str(tmp_path / 'missing.yaml'), 'cannot read'),
                       (str(bad), 'cannot read the wheel file')):
        with pytest.raises(ParameterError) as err:
            WheelNode(context=ros_context, parameter_overrides=[
                Parameter('vehicle.file', value=path)])
        assert err.value.name == 'vehicle.file' and says in str(err.value)
        assert '\n' not in str(err.value)
