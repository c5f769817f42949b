"""The polach law (Polach, Wear 258, 2005): formula, slope, kernels and stability."""
import math

import numpy as np
import pytest

from squeal_ros.model import build_model
from squeal_ros.model.creep import shear_modulus
from squeal_ros.model.friction import POLACH, friction_force, friction_slope, law_from_params
from squeal_ros.model.hertz import wheel_rail_ellipse
from squeal_ros.model.iteration import Simulator
from squeal_ros.model.stability import critical_value, mode_stability
from squeal_ros.params import ParameterError, defaults
from squeal_ros.params.friction_sets import FRICTION_SETS, set_params

Q, U, R0, RAIL, C11, C22 = 40e3, 4.17, 0.33, 0.3, 4.0, 3.5


def values(fset='dry', sx=0.0, V=0.3, **extra):
    out = defaults()
    out.update({'friction.law': 'polach', 'friction.normal_load': Q,
                'friction.rolling_speed': U, 'contact.rolling_radius': R0,
                'contact.rail_head_radius': RAIL, 'contact.kalker_c11': C11,
                'contact.kalker_c22': C22, 'friction.longitudinal_creepage': sx,
                'crabbing_speed': V, **set_params(FRICTION_SETS[fset])})
    out.update(extra)
    return out


def by_hand(fset, sx, sy):
    """F_y written out as Polach states it: μ(w), ε = G π a b c_jj s/(4 Q μ), F s_y/s."""
    p = FRICTION_SETS[fset]
    c = wheel_rail_ellipse(Q, R0, 0.0, RAIL, 2e11, 0.3)
    G = 2e11 / (2 * 1.3)
    s = math.hypot(sx, sy)
    mu = p['mu0'] * ((1 - p['A']) * math.exp(-p['B'] * U * s) + p['A'])
    cjj = math.sqrt((C11 * sx / s) ** 2 + (C22 * sy / s) ** 2)
    eps = G * math.pi * c.a * c.b * cjj * s / (4 * Q * mu)
    F = 2 * Q * mu / math.pi * (p['k_A'] * eps / (1 + (p['k_A'] * eps) ** 2)
                                + math.atan(p['k_S'] * eps))
    return F * sy / s


@pytest.mark.parametrize('fset', ['dry', 'wet'])
@pytest.mark.parametrize('sx', [0.0, 0.03])
@pytest.mark.parametrize('sy', [2e-5, 4e-4, 0.01, 0.072, -0.05])   # rising and falling branch
def test_law_against_its_formula(fset, sx, sy):
    law = law_from_params(values(fset, sx, V=0.3))
    v = 0.3 - sy * U                              # s_y = (V - v)/U
    assert law(v, 0.3) == pytest.approx(by_hand(fset, sx, sy), rel=1e-12)


@pytest.mark.parametrize('fset', ['dry', 'wet'])
def test_both_branches(fset):
    """Rising at small creepage with Kalker's linear slope (for k_A = k_S = 1: exactly
    G a b c22), falling with the slip velocity at large creepage towards Q μ0 A."""
    law = law_from_params(values(fset))
    p = FRICTION_SETS[fset]
    c = wheel_rail_ellipse(Q, R0, 0.0, RAIL, 2e11, 0.3)
    G = shear_modulus(2e11, 0.3)
    linear = (p['k_A'] + p['k_S']) / 2 * G * c.a * c.b * C22     # dF_y/ds_y at s = 0
    assert law(-1e-9 * U, 0.0) / 1e-9 == pytest.approx(linear, rel=1e-6)
    forces = [law(-sy * U, 0.0) for sy in (0.001, 0.01, 0.05, 0.2, 1.0, 10.0)]
    peak = int(np.argmax(forces))
    assert 0 < peak < len(forces) - 1                         # rises, then falls
    assert forces[-1] == pytest.approx(Q * p['mu0'] * p['A'], rel=0.02)
    one = law_from_params(values(fset, **{'friction.polach_k_a': 1.0, 'friction.polach_k_s': 1.0}))
    assert one(-1e-9 * U, 0.0) / 1e-9 == pytest.approx(G * c.a * c.b * C22, rel=1e-6)


@pytest.mark.parametrize('fset', ['dry', 'wet'])
@pytest.mark.parametrize('sx', [0.0, 0.03])
def test_slope_against_a_finite_difference(fset, sx):
    p = law_from_params(values(fset, sx)).packed()
    for v in (-0.5, -0.1, 0.0, 0.1, 0.25, 0.2999, 0.3, 0.30001, 0.31, 0.7):
        h = 1e-7
        fd = (friction_force(POLACH, v + h, 0.3, p)
              - friction_force(POLACH, v - h, 0.3, p)) / (2 * h)
        if sx == 0.0 and abs(v - 0.3) < 2 * h:
            continue                                # |s| has a kink at s = 0 without s_x
        assert friction_slope(POLACH, v, 0.3, p) == pytest.approx(fd, rel=1e-5, abs=1e-3)


def test_longitudinal_creepage_turns_the_slope_negative():
    """At the tram case (ψ = 72 mrad, V = 0.3 m/s) dry friction falls (dF/dv > 0 at rest)
    without s_x; with s_x = 3 % the force's turning towards s_x damps (dF/dv < 0)."""
    independent = law_from_params(values('dry', 0.0)).slope(0.0, 0.3)
    rigid = law_from_params(values('dry', 0.03)).slope(0.0, 0.3)
    assert independent > 0 > rigid


def test_unset_inputs_are_refused():
    for name in ('friction.polach_mu0', 'contact.kalker_c22', 'contact.rail_head_radius',
                 'contact.rolling_radius'):
        with pytest.raises(ParameterError) as err:
            law_from_params(values(**{name: 0.0}))
        assert err.value.name == name and '\n' not in str(err.value)


def single_mode(eta=1e-3, g_imag=3e-5, **extra):
    p = values('dry', 0.0)
    p.update({'modes.source': 'table', 'modes.m': [2], 'modes.n': [1],
              'modes.frequency_hz': [800.0], 'modes.g_imag': [g_imag],
              'modes.loss_factor': [eta], 'time_step': 2e-5}, **extra)
    return build_model(p)


def test_single_mode_stability_boundary_is_analytic():
    """dJ/dt = -iψJ + γ Re(cJ), c = -iψ g (g = i g_i): σ = γ ω g_i/2 - ω η exactly, so the
    mode is quiet for η > η_c = γ g_i/2 (γ = dF/dv at rest)."""
    model = single_mode()
    gamma = friction_slope(POLACH, 0.0, model.crabbing_speed, model.friction.packed())
    omega = 2 * math.pi * 800.0
    sigma = mode_stability(model, method='continuous')[0].growth_rate_per_s
    assert gamma > 0
    assert sigma == pytest.approx(gamma * omega * 3e-5 / 2 - omega * 1e-3, rel=1e-9)
    eta_c = critical_value(model, (2, 1), 'modes.loss_factor', (1e-3, 0.5), method='continuous')
    assert eta_c == pytest.approx(gamma * 3e-5 / 2, rel=1e-8)


@pytest.mark.parametrize('integration', ['paper', 'linear_hold'])
def test_kernels_agree_and_the_limit_cycle_is_bounded(integration):
    model = single_mode(integration=integration)
    fast = Simulator(model, 'fast').advance(4000)
    ref = Simulator(model, 'reference').advance(4000)
    assert np.array_equal(fast.velocity, ref.velocity)
    assert np.array_equal(fast.friction_force, ref.friction_force)
    run = Simulator(model, 'fast').advance(int(1.0 / model.time_step))
    assert not run.divergences
    v = run.velocity
    last = np.max(np.abs(v[-5000:]))
    assert 1e-3 < last < 0.3 * 2      # grew from rest into a bounded cycle (|v - V| stays O(V))


def test_a_route_gives_polach_its_rolling_speed_and_longitudinal_creepage():
    """On a route the law takes U and |s_x| = h/R of the route's radius at each block."""
    from squeal_ros.model.route import Route, with_rolling_speed
    from squeal_ros.runs.pipeline import simulate_route
    curve = {'operation.mode': 'curve', 'operation.wheelbase': 1.8,
             'operation.half_gauge': 0.75, 'operation.bogie': 'rigid'}
    route = Route({'parameters': curve, 'speed': [[0.0, 4.0]],
                   'segments': [{'type': 'curve', 'length': 0.4, 'radius': 50.0},
                                {'type': 'curve', 'length': 0.4, 'radius': 25.0}]},
                  defaults('model'))
    st = route.states([0.05, 0.15])
    np.testing.assert_allclose(st['longitudinal_creepage'], [0.75 / 50, 0.75 / 25], rtol=1e-12)
    model = single_mode()
    moved = with_rolling_speed(model, 4.0, 0.015)
    assert moved.friction.coeffs[1] == 4.0 and moved.friction.coeffs[10] == 0.015
    assert with_rolling_speed(moved, 4.0, 0.015) is moved
    run = simulate_route(model, route, 0.2)
    assert run.velocity.size == int(round(0.2 / model.time_step))
