"""Integration schemes: eq 4.5 and the linear and quadratic holds.

Order of convergence against a closed-form solution, discrete stability of the
new maps against simulated growth, kernels and chunking, refusals, the implicit
step, and the growth-rate estimate of the verdict against the eigenvalues.
"""
import math
import pathlib

import numpy as np
import pytest
from scipy import integrate, linalg

from squeal_ros.analysis.modal_fit import leading_growth_rate
from squeal_ros.analysis.verdict import run_summary
from squeal_ros.model import implicit
from squeal_ros.model.friction import friction_force, friction_slope, slope_range
from squeal_ros.model.iteration import Simulator, hold_forces, simulate
from squeal_ros.model.schemes import SCHEMES, hold_weights, phi_functions
from squeal_ros.model.stability import mode_stability, system_matrix
from squeal_ros.model.system import build_model
from squeal_ros.params import ParameterError
from squeal_ros.params.paramfile import resolve

import helpers
from helpers import ROOT

CONFIG = pathlib.Path(ROOT) / 'config'
HOLDS = ('linear_hold', 'quadratic_hold')

# one mode (Table 1's (2,1) entry at paper scale), linear law: a closed-form solution
ONE_MODE = {'modes.source': 'table', 'modes.m': [2], 'modes.n': [1],
            'modes.frequency_hz': [3655.0], 'modes.g_imag': [3.472e-6],
            'modes.loss_factor': [0.007], 'friction.law': 'linear',
            'friction.f0': 1.06929, 'friction.gamma': 15000.0, 'velocity_limit': 1e6}

LAWS = {**helpers.LAWS, 'stick_slip_printed': {'friction.delta_v': 10e-6}}


def _case(name, **extra):
    return {**resolve([str(CONFIG / f'{name}.yaml')], []), **extra}


def _exact_state(params, T):
    """J(T) of dJ/dt = -iψJ + F0 + γ Re(cJ), J(0) = 0, by the matrix exponential."""
    f, eta, g = params['modes.frequency_hz'][0], params['modes.loss_factor'][0], \
        1j * params['modes.g_imag'][0]
    psi = 2 * np.pi * f * (1 - 1j * eta)
    c = -1j * psi * g
    rot = -1j * psi
    A = np.array([[rot.real, -rot.imag], [rot.imag, rot.real]])
    A += params['friction.gamma'] * np.outer([1.0, 0.0], [c.real, -c.imag])
    B = np.array([params['friction.f0'], 0.0])
    x = np.linalg.solve(A, (linalg.expm(A * T) - np.eye(2)) @ B)
    return x[0] + 1j * x[1]


@pytest.mark.parametrize('scheme,order', [('paper', 1), ('linear_hold', 2),
                                          ('quadratic_hold', 3)])
def test_order_of_convergence_on_the_closed_form_linear_case(scheme, order):
    T = 0.01
    exact = _exact_state(ONE_MODE, T)
    errors = []
    for dt in (1e-5, 5e-6, 2.5e-6):
        sim = Simulator(build_model({**ONE_MODE, 'time_step': dt, 'integration': scheme}))
        sim.advance(int(round(T / dt)))
        errors.append(abs(sim.J[0] - exact) / abs(exact))
    measured = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(abs(p - order) < 0.2 for p in measured), (errors, measured)


@pytest.mark.parametrize('scheme', SCHEMES)
def test_discrete_stability_of_the_map_matches_the_simulated_growth(scheme):
    model = build_model(_case('fig7b', integration=scheme, velocity_limit=1e3))
    predicted = max(s.growth_rate_per_s for s in mode_stability(model))
    run = simulate(model, 0.03)
    f = [s for s in mode_stability(model) if s.growth_rate_per_s == predicted][0].frequency_hz
    # independent of the pencil: slope of the log of the peaks between 15 and 25 ms
    v = run.velocity
    k = np.arange(int(0.015 / model.time_step), int(0.025 / model.time_step))
    period = int(round(1 / (f * model.time_step)))
    peaks = np.array([np.max(np.abs(v[i:i + period])) for i in k[::period][:-1]])
    slope = np.polyfit(k[::period][:-1][:len(peaks)] * model.time_step, np.log(peaks), 1)[0]
    assert abs(slope / predicted - 1) <= 0.01
    sigma, freq, _ = leading_growth_rate(v[k], model.time_step, f)
    assert abs(sigma / predicted - 1) <= 1e-6
    assert abs(freq / f - 1) <= 1e-6


def test_hold_schemes_converge_to_the_continuous_growth_rate():
    params = _case('fig8b')
    cont = max(s.growth_rate_per_s for s in
               mode_stability(build_model(params), method='continuous'))
    err = {s: abs(max(m.growth_rate_per_s for m in
                      mode_stability(build_model({**params, 'integration': s}))) / cont - 1)
           for s in SCHEMES}
    assert err['paper'] > 0.03                      # the half-step delay of eq 4.5
    assert err['linear_hold'] < 0.01
    assert err['quadratic_hold'] < 0.001


@pytest.mark.parametrize('scheme', HOLDS)
def test_chunked_run_is_bit_identical_to_one_run(scheme):
    """Random chunk lengths, steps in V, control force, noise, feedback and divergence
    resets (velocity_limit 30 µm/s is crossed ~36 times in 30000 samples; the limit
    cycle reaches ~73 µm/s), one chunk boundary exactly at a divergence."""
    params = {'integration': scheme, 'observers.radius': [0.03], 'observers.angle': [0.5],
              'feedback.enabled': True, 'feedback.gain': 2000.0, 'feedback.delay': 3e-5,
              'feedback.actuator_angle': 0.7, 'feedback.band_center': 6400.0,
              'excitation.noise_psd': 1e-8, 'velocity_limit': 3e-5}
    model = build_model(params)
    n = 30000
    rng = np.random.default_rng(3)
    V = 50e-6 * (1 + 0.3 * (np.arange(n) // 5000 % 2))      # steps in V
    u = 0.05 * rng.standard_normal(n)
    one = Simulator(model).advance(n, V, u)
    assert len(one.divergences) >= 20
    cut = one.divergences[len(one.divergences) // 2]
    sim = Simulator(model)
    parts, starts = [], []
    while sim.sample < n:
        k = min(int(rng.integers(1, 2500)), n - sim.sample)
        s = sim.sample
        if s < cut < s + k:
            k = cut - s                  # the next chunk starts with a reset
        starts.append(s)
        parts.append(sim.advance(k, V[s:s + k], u[s:s + k]))
    assert parts[starts.index(cut)].divergences[0] == cut
    for field in ('t', 'velocity', 'friction_force', 'feedback_force'):
        joined = np.concatenate([getattr(p, field) for p in parts])
        assert np.array_equal(joined, getattr(one, field)), field
    # the forces the sound replay rebuilds (F_{k+1}, F_{k-1}): the same to rounding
    # (a chunk's last end force is the kernel's own, inside a chunk F_{k+1} - u_{k+1} + u_k)
    for i in (0, 1):
        joined = np.concatenate([hold_forces(p)[i] for p in parts])
        ref = hold_forces(one)[i]
        assert np.array_equal(np.isnan(joined), np.isnan(ref))
        assert np.isnan(ref).all() == (i == 1 and scheme == 'linear_hold')
        if not np.isnan(ref).all():
            np.testing.assert_allclose(joined, ref, rtol=0,
                                       atol=1e-15 * np.nanmax(np.abs(ref)))
    assert np.array_equal(np.concatenate([p.observer_velocity for p in parts], axis=1),
                          one.observer_velocity)
    got = [d for p in parts for d in p.divergences]
    assert got and got == one.divergences


@pytest.mark.parametrize('scheme', HOLDS)
@pytest.mark.parametrize('law', sorted(LAWS))
def test_fast_kernel_agrees_with_reference_to_1e9(law, scheme):
    params = dict(LAWS[law], **{'observers.radius': [0.025], 'observers.angle': [1.0],
                                'integration': scheme, 'feedback.enabled': True,
                                'feedback.gain': 500.0, 'feedback.delay': 1.2e-5})
    model = build_model(params)
    n = 6000
    rng = np.random.default_rng(1)
    V = 50e-6 * (1 + 0.2 * np.sin(np.arange(n) / 700.0))
    u = 0.05 * rng.standard_normal(n)
    fast = Simulator(model, 'fast').advance(n, V, u)
    ref = Simulator(model, 'reference').advance(n, V, u)
    for field in ('velocity', 'friction_force', 'feedback_force'):
        a, b = getattr(fast, field), getattr(ref, field)
        assert np.max(np.abs(a - b)) <= 1e-9 * max(np.max(np.abs(b)), 1e-30), field
    assert np.max(np.abs(fast.observer_velocity - ref.observer_velocity)) <= \
        1e-9 * np.max(np.abs(ref.observer_velocity))
    assert np.max(np.abs(ref.velocity)) > 0


@pytest.mark.parametrize('scheme', HOLDS)
def test_divergence_resets_or_stops_without_nan(scheme):
    model = build_model({'friction.law': 'linear', 'integration': scheme,
                         'velocity_limit': 1e-3})
    run = simulate(model, 0.1)
    assert len(run.divergences) >= 2 and not run.stopped
    assert np.all(np.isfinite(run.velocity)) and np.max(np.abs(run.velocity)) <= 1e-3
    first = run.divergences[0]
    assert run.velocity[first] == 0.0          # restarted from rest at that sample
    ref = Simulator(model, 'reference').advance(first + 10)
    assert ref.divergences == [first]
    stop = simulate(build_model({'friction.law': 'linear', 'integration': scheme,
                                 'velocity_limit': 1e-3, 'divergence_policy': 'stop'}), 0.1)
    assert stop.stopped and stop.divergences == [first] and len(stop.t) == first


@pytest.mark.parametrize('scheme', HOLDS)
def test_stiff_stick_branch_is_stable_at_the_papers_step(scheme):
    model = build_model(_case('fig8b', integration=scheme))
    assert model.time_step == 6e-6 and model.friction.coeffs[2] == -1e5
    radius = np.max(np.abs(np.linalg.eigvals(system_matrix(model, -1e5))))
    assert radius < 1.0
    run = simulate(model, 0.3)
    assert not run.divergences
    tail = run.velocity[-20000:]
    assert 45e-6 < np.max(np.abs(tail)) < 60e-6          # limit cycle of about V
    summary = run_summary(run.t, run.velocity, run.friction_force, model)
    assert summary['squeal'] and summary['mode'] == [3, 1]
    assert abs(summary['frequency_hz'] - 6463.0) < 5.0


def test_switching_scheme_mid_run_keeps_the_state():
    paper = Simulator(build_model({}))
    sim = Simulator(build_model({}))
    paper.advance(3000)
    sim.advance(3000)
    before = sim.J
    sim.set_model(build_model({'integration': 'quadratic_hold'}))
    assert np.array_equal(sim.J, before)
    blk = sim.advance(3000)
    # the first sample is the velocity of the kept state, as the paper scheme sees it
    assert abs(blk.velocity[0] - paper.advance(1).velocity[0]) <= 1e-12 * abs(blk.velocity[0])
    assert np.all(np.isfinite(blk.velocity))
    sim.set_model(build_model({'integration': 'paper'}))
    assert np.all(np.isfinite(sim.advance(100).velocity))


def test_unknown_scheme_and_ill_posed_steps_are_refused():
    with pytest.raises(ParameterError, match='integration'):
        build_model({'integration': 'runge_kutta'})
    # slip slope so large that 1 - beta gamma <= 0: the implicit step is not unique
    with pytest.raises(ParameterError, match="integration.*unique"):
        build_model({'integration': 'linear_hold', 'friction.law': 'linear',
                     'friction.gamma': 1e9})
    # a stick slope far stiffer than the paper's at a coarse step: quadratic hold unstable
    stiff = {'friction.stick_slope': -3e8, 'time_step': 4e-5}
    with pytest.raises(ParameterError, match="quadratic_hold.*unstable"):
        build_model({**stiff, 'integration': 'quadratic_hold'})
    build_model({**stiff, 'integration': 'linear_hold'})        # A-stable: accepted
    assert build_model({'friction.law': 'linear', 'friction.gamma': 1e9}).integration == 'paper'


def test_phi_functions_and_weights_match_quadrature():
    for mu in (1e-9j, -0.003 - 0.2j, -0.02 - 1.5j, -0.5 + 3.0j):
        p1, p2, p3 = (complex(x[0]) for x in phi_functions(np.array([mu])))

        def moment(n, mu=mu):
            re = integrate.quad(lambda s: (np.exp(mu * (1 - s)) * s ** n).real, 0, 1,
                                epsabs=0, epsrel=1e-13)[0]
            im = integrate.quad(lambda s: (np.exp(mu * (1 - s)) * s ** n).imag, 0, 1,
                                epsabs=0, epsrel=1e-13)[0]
            return re + 1j * im
        m0, m1, m2 = moment(0), moment(1), moment(2) / 2
        for got, want in ((p1, m0), (p2, m1), (p3, m2)):
            assert abs(got - want) <= 1e-12 * abs(want)
    # the quadratic weights integrate a quadratic F exactly; both holds sum to eq 4.5's b
    psi, dt = np.array([2 * np.pi * 3000 * (1 - 0.01j)]), 1e-5
    one = np.ones(1)
    b = (1 - np.exp(-1j * psi * dt)) / (1j * psi)
    for scheme in ('linear_hold', 'quadratic_hold'):
        w = hold_weights(scheme, psi, one, one, dt)
        assert abs(w.wm + w.w0 + w.w1 - b)[0] <= 1e-15
    w = hold_weights('quadratic_hold', psi, one, one, dt)
    F = lambda s: 0.3 + 2.0 * s / dt - 1.5 * (s / dt) ** 2   # noqa: E731
    lam = -1j * psi[0]
    want = integrate.quad(lambda s: (np.exp(lam * (dt - s)) * F(s)).real, 0, dt,
                          epsabs=0, epsrel=1e-13)[0] + 1j * integrate.quad(
        lambda s: (np.exp(lam * (dt - s)) * F(s)).imag, 0, dt, epsabs=0, epsrel=1e-13)[0]
    got = (w.wm * F(-dt) + w.w0 * F(0.0) + w.w1 * F(dt))[0]
    assert abs(got - want) <= 1e-12 * abs(want)


@pytest.mark.parametrize('law', sorted(LAWS))
def test_implicit_step_solves_its_equation(law):
    model = build_model(LAWS[law])
    p, lid, V = model.friction.packed(), model.friction.law_id, model.crabbing_speed
    lo, hi = slope_range(lid, p)
    rng = np.random.default_rng(5)
    for beta in (2e-7, 1e-6):
        r = implicit.branch_factors(lid, p, beta)
        for v_pred in V + 2e-4 * rng.standard_normal(200):
            guess = v_pred + beta * friction_force(lid, 0.0, V, p)
            v, F = implicit.solve_step(lid, v_pred, beta, V, p, guess, *r)
            assert abs(v - v_pred - beta * F) <= 1e-12 * (abs(v) + abs(v_pred) + 1e-12)
            if law != 'stick_slip_printed':
                assert abs(F - friction_force(lid, v, V, p)) <= 1e-9 * (abs(F) + 1e-6)
            else:       # F lies within the jump when v sits on a band edge
                dv = p[3]
                if abs(abs(v - V) - dv) < 1e-15:
                    left, right = friction_force(lid, v - 1e-12, V, p), \
                        friction_force(lid, v + 1e-12, V, p)
                    assert min(left, right) - 1e-9 <= F <= max(left, right) + 1e-9
            if law != 'stick_slip_printed':
                s = friction_slope(lid, v, V, p)
                assert lo - 1e-9 * abs(lo) <= s <= hi + 1e-9 * abs(hi)


@pytest.mark.parametrize('fig', ['8a', '8b', '8c', '8d', '7a', '7b', '7c', '7d'])
def test_reported_growth_rate_agrees_with_the_eigenvalue(fig):
    model = build_model(_case(f'fig{fig}'))
    run = simulate(model, 0.3)
    summary = run_summary(run.t, run.velocity, run.friction_force, model)
    f = summary['frequency_hz']
    eig = min(mode_stability(model), key=lambda s: abs(s.frequency_hz - f)).growth_rate_per_s
    assert abs(summary['growth_rate_per_s'] / eig - 1) <= 0.01
    assert summary['growth_method'] == 'matrix_pencil'


@pytest.mark.parametrize('scheme', HOLDS)
@pytest.mark.parametrize('extra', [
    {'feedback.gain': 4000.0, 'feedback.delay': 30e-6, 'feedback.actuator_angle': 0.2,
     'feedback.sensor_radius': 0.03, 'feedback.sensor_angle': 0.1},
    {'feedback.gain': 4000.0, 'feedback.delay': 60e-6, 'feedback.band_center': 6450.0,
     'feedback.band_q': 2.0}], ids=['noncollocated', 'bandpass'])
def test_discrete_stability_with_feedback_matches_the_simulated_growth(scheme, extra):
    params = {'friction.law': 'linear', 'velocity_limit': 1e3, 'feedback.enabled': True,
              'integration': scheme, **extra}
    model = build_model(params)
    st = {(s.m, s.n): s for s in mode_stability(model)}
    plain = {(s.m, s.n): s for s in mode_stability(build_model(
        {**params, 'feedback.enabled': False}))}
    assert abs(st[3, 1].growth_rate_per_s - plain[3, 1].growth_rate_per_s) > 1.0
    run = simulate(model, 0.03)
    assert not run.divergences
    k = slice(int(0.01 / model.time_step), int(0.03 / model.time_step))
    sigma, _, _ = leading_growth_rate(run.velocity[k], model.time_step, st[3, 1].frequency_hz)
    assert abs(sigma / st[3, 1].growth_rate_per_s - 1) <= 0.01


def test_matrix_pencil_separates_a_growing_mode_from_ringing_ones():
    dt = 6e-6
    t = np.arange(600) * dt
    x = (1e-6 * np.exp(480.0 * t) * np.cos(2 * np.pi * 6460 * t + 0.3)
         + 3e-6 * np.exp(-900.0 * t) * np.cos(2 * np.pi * 2970 * t)
         + 2e-6 * np.exp(-700.0 * t) * np.sin(2 * np.pi * 6900 * t) + 1e-7)
    sigma, f, residual = leading_growth_rate(x, dt, 6460.0, tolerance=0.05)
    assert sigma == pytest.approx(480.0, rel=1e-7) and f == pytest.approx(6460.0, rel=1e-9)
    assert residual < 1e-9
    assert math.isnan(leading_growth_rate(x, dt, 12000.0, tolerance=0.05)[0])
