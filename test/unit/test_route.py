"""Routes: segments, clothoids, speed profile; squeal starts and stops where the route
says."""
import math

import numpy as np
import pytest

from squeal_ros.analysis.spectra import rms_level_db
from squeal_ros.model import build_model
from squeal_ros.model.route import Route, load_route
from squeal_ros.params import ParameterError, defaults
from squeal_ros.runs.pipeline import simulate_route

CURVE = {'operation.mode': 'curve', 'operation.wheelbase': 0.025}


def _route(segments, speed=((0.0, 1e-3),), params=CURVE):
    return Route({'parameters': dict(params), 'segments': list(segments),
                  'speed': [list(p) for p in speed]}, defaults('model'))


def test_clothoid_curvature_is_linear_and_position_follows_the_speed():
    r = _route([{'type': 'straight', 'length': 1.0},
                {'type': 'transition', 'length': 2.0, 'radius': 10.0},
                {'type': 'curve', 'length': 1.0, 'radius': 10.0},
                {'type': 'exit', 'length': 2.0}], speed=[(0.0, 2.0), (6.0, 4.0)])
    s = np.array([0.5, 1.0, 2.0, 2.999, 3.5, 4.0, 5.0, 6.0, 9.0])
    np.testing.assert_allclose(r.curvature_at(s),
                               [0, 0, 0.05, 0.09995, 0.1, 0.1, 0.05, 0.0, 0.0], atol=1e-12)
    # ds/dt = U(s) = 2 + s/3: t(s) = 3 ln(1 + s/6)
    for pos in (1.0, 3.0, 6.0):
        assert r.time_at(pos) == pytest.approx(3 * math.log(1 + pos / 6), rel=1e-6)
        assert r.position_at([3 * math.log(1 + pos / 6)])[0] == pytest.approx(pos, rel=1e-6)
    st = r.state(r.time_at(3.5))
    assert st.radius == pytest.approx(10.0)
    assert st.angle_of_attack == pytest.approx(math.atan(0.025 / 10.0))
    assert st.crabbing_speed == pytest.approx(st.speed * math.sin(math.atan(0.0025)))
    assert r.state(0.1).crabbing_speed == 0.0


@pytest.mark.parametrize('segments, where', [
    ([{'type': 'straight', 'length': -1.0}], 'segments[0].length'),
    ([{'type': 'straight', 'length': 0.0}], 'segments[0].length'),
    ([{'type': 'curve', 'length': 1.0, 'radius': 0.0}], 'segments[0].radius'),
    ([{'type': 'curve', 'length': 1.0, 'radius': -5.0}], 'segments[0].radius'),
    ([{'type': 'straight', 'length': 2.0}, {'type': 'curve', 'length': 1.0, 'radius': 5.0,
                                             'start': 1.0}], 'segments[1].start'),
    ([{'type': 'straight', 'length': 2.0}, {'type': 'curve', 'length': 1.0, 'radius': 5.0,
                                             'start': 3.0}], 'segments[1].start'),
    ([{'type': 'bend', 'length': 1.0}], 'segments[0]'),
])
def test_bad_segments_are_refused_with_one_line(segments, where):
    with pytest.raises(ParameterError) as err:
        _route(segments)
    assert err.value.name == f'route {where}'
    assert '\n' not in str(err.value)


def test_bad_speed_profile_and_missing_mode_are_refused():
    seg = [{'type': 'straight', 'length': 1.0}]
    with pytest.raises(ParameterError, match='speed'):
        _route(seg, speed=[(0.0, 0.0)])
    with pytest.raises(ParameterError, match='does not increase'):
        _route(seg, speed=[(0.0, 1.0), (0.0, 2.0)])
    with pytest.raises(ParameterError, match="operation.mode 'curve'"):
        _route(seg, params={})


def _windows(run, dt, width=0.02):
    n = int(round(width / dt))
    levels = [rms_level_db(run.velocity[i:i + n]) for i in range(0, len(run.t) - n + 1, n)]
    return np.array(levels), width


def test_geometry_impossible_at_the_tightest_radius_is_refused_before_the_run():
    """Symmetric rigid bogie: arcsin(L/2R) needs L <= 2R; checked at the tightest curve."""
    params = {**CURVE, 'operation.position': 'symmetric', 'operation.wheelbase': 2.5}
    segments = [{'type': 'straight', 'length': 1.0},
                {'type': 'transition', 'length': 1.0, 'radius': 1.0},
                {'type': 'curve', 'length': 1.0, 'radius': 1.0}]
    with pytest.raises(ParameterError) as err:
        _route(segments, params=params)
    assert err.value.name == 'route segments' and 'tightest radius 1 m' in str(err.value)
    assert 'operation.wheelbase' in str(err.value)
    _route(segments[:1] + [{**s, 'radius': 1.25} for s in segments[1:]], params=params)


def test_peak_crabbing_speed_of_a_route():
    r = _route([{'type': 'straight', 'length': 1.0},
                {'type': 'curve', 'length': 1.0, 'radius': 10.0}], speed=[(0.0, 2.0)])
    assert r.duration == pytest.approx(1.0)
    t, V = r.peak_crabbing_speed()
    assert t >= 0.5 and V == pytest.approx(2.0 * math.sin(math.atan(0.025 / 10.0)))
    assert r.peak_crabbing_speed(0.4)[1] == 0.0             # still on the straight


def test_rig_sweep_squeals_above_the_threshold_angle_only():
    model = build_model({})
    route = load_route('config/rig_sweep.yaml', model.params)
    run = simulate_route(model, route, 2.2)
    assert not run.divergences
    levels, w = _windows(run, model.time_step)
    loud = np.flatnonzero(levels > 60.0)
    # rest state unstable once V = U sin(alpha) > F0/|Gamma| (continuous stick/slip law)
    v_star = model.params['friction.f0'] / -model.params['friction.stick_slope']
    alpha_star = math.asin(v_star / 0.2)
    t_on, t_off = alpha_star / 3e-4, 2.0 - alpha_star / 3e-4
    assert t_on < loud[0] * w < t_on + 0.1
    assert t_off - 0.1 < (loud[-1] + 1) * w < t_off + 0.05
    assert np.all(levels[int(t_on / w) + 5:int(t_off / w) - 5] > 60.0)
    assert np.all(levels[:int(t_on / w)] < 40.0) and np.all(levels[-10:] < 40.0)


def test_tight_curve_quiet_squeal_quiet_and_deterministic():
    model = build_model({})
    route = load_route('config/route_tight_curve.yaml', model.params)
    run = simulate_route(model, route, 1.2)
    levels, w = _windows(run, model.time_step)
    t_curve_in = route.time_at(0.2e-3)
    t_curve_out, t_exit_end = route.time_at(0.7e-3), route.time_at(0.8e-3)
    assert np.all(levels[:int(t_curve_in / w)] < 0.0)                 # straight: at rest
    core = levels[int((t_curve_in + 0.1) / w):int(t_curve_out / w)]
    assert core.min() > 80.0                                         # the curve squeals
    assert np.all(levels[int((t_exit_end + 0.15) / w):] < 0.0)        # quiet again
    again = simulate_route(model, route, 1.2)
    assert np.array_equal(again.velocity, run.velocity)


def test_rolling_speed_follows_the_route_for_the_creep_curve_law():
    from squeal_ros.model.route import with_rolling_speed
    creep = build_model({'friction.law': 'creep_curve'})
    faster = with_rolling_speed(creep, 0.2)
    assert faster.friction.coeffs[1] == 0.2 and faster.params['friction.rolling_speed'] == 0.2
    assert with_rolling_speed(creep, creep.params['friction.rolling_speed']) is creep
    stick = build_model({})
    assert with_rolling_speed(stick, 0.2) is stick          # U is no coefficient of eq 5.2
    # a route with a speed change: U per block follows it, deterministically
    r = _route([{'type': 'curve', 'length': 1.0, 'radius': 100.0}],
               speed=[(0.0, 0.05), (0.002, 0.1)])
    run1 = simulate_route(creep, r, 0.05)
    run2 = simulate_route(creep, r, 0.05)
    assert np.array_equal(run1.velocity, run2.velocity)
    const = Route({'parameters': CURVE, 'segments': [{'type': 'curve', 'length': 1.0,
                                                      'radius': 100.0}],
                   'speed': [[0.0, 0.05]]}, defaults('model'))
    assert not np.array_equal(simulate_route(creep, const, 0.05).friction_force,
                              run1.friction_force)
