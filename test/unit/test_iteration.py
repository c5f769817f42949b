"""The iteration of Section 4 (eqs 4.5-4.6): state, chunking, oracle, impulse response."""
import numpy as np
import pytest

from squeal_ros.model.iteration import Simulator, simulate
from squeal_ros.model.system import build_model
from squeal_ros.params import ParameterError

from helpers import LAWS


def _inputs(n, seed=1):
    rng = np.random.default_rng(seed)
    V = 50e-6 * (1 + 0.2 * np.sin(np.arange(n) / 700.0))
    u = 0.05 * rng.standard_normal(n)
    return V, u


def test_chunked_run_is_bit_identical_to_one_run():
    model = build_model({'observers.radius': [0.03], 'observers.angle': [0.5]})
    n = 30000
    V, u = _inputs(n)
    one = Simulator(model).advance(n, V, u)
    sim = Simulator(model)
    rng = np.random.default_rng(7)
    parts = []
    while sim.sample < n:
        k = min(int(rng.integers(1, 3000)), n - sim.sample)
        s = sim.sample
        parts.append(sim.advance(k, V[s:s + k], u[s:s + k]))
    for field in ('t', 'velocity', 'friction_force'):
        joined = np.concatenate([getattr(p, field) for p in parts])
        assert np.array_equal(joined, getattr(one, field)), field
    assert np.array_equal(np.concatenate([p.observer_velocity for p in parts], axis=1),
                          one.observer_velocity)


@pytest.mark.parametrize('law', sorted(LAWS))
def test_fast_kernel_agrees_with_reference_to_1e9(law):
    params = dict(LAWS[law], **{'observers.radius': [0.025], 'observers.angle': [1.0]})
    model = build_model(params)
    n = 8000
    V, u = _inputs(n)
    fast = Simulator(model, 'fast').advance(n, V, u)
    ref = Simulator(model, 'reference').advance(n, V, u)
    scale = np.max(np.abs(ref.velocity))
    assert scale > 0
    assert np.max(np.abs(fast.velocity - ref.velocity)) <= 1e-9 * scale
    assert np.max(np.abs(fast.friction_force - ref.friction_force)) <= \
        1e-9 * np.max(np.abs(ref.friction_force))
    assert np.max(np.abs(fast.observer_velocity - ref.observer_velocity)) <= \
        1e-9 * np.max(np.abs(ref.observer_velocity))


def test_impulse_response_is_the_greens_function_derivative():
    """A force impulse F Delta t gives v(t) = Re sum -i psi g e^{-i psi t} F Delta t (eq 2.3)."""
    model = build_model({'friction.law': 'linear', 'friction.f0': 0.0, 'friction.gamma': 0.0,
                         'time_step': 1e-7})
    n = 20000
    u = np.zeros(n)
    u[0] = 1.0
    blk = Simulator(model).advance(n, control_force=u)
    psi, g = model.modes.psi, model.modes.g
    t = blk.t[1:] - model.time_step / 2              # the impulse acts over [0, dt)
    expected = (-1j * psi[None, :] * g[None, :] * np.exp(-1j * psi[None, :] * t[:, None])
                ).real.sum(axis=1) * model.time_step
    assert blk.velocity[0] == 0.0
    err = np.max(np.abs(blk.velocity[1:] - expected)) / np.max(np.abs(expected))
    assert err < 1e-3


def test_observer_at_the_contact_sees_the_contact_velocity():
    model = build_model({'observers.radius': [0.038, 0.038], 'observers.angle': [0.0, np.pi]})
    blk = Simulator(model).advance(20000)
    assert np.allclose(blk.observer_velocity[0], blk.velocity, rtol=1e-12, atol=1e-18)
    # opposite rim point: odd-m modes change sign, even-m keep it -> a different signal
    assert not np.allclose(blk.observer_velocity[1], blk.velocity, atol=1e-7)


def test_crabbing_speed_and_control_per_chunk_change_the_run():
    model = build_model({})
    a = Simulator(model).advance(20000)
    b = Simulator(model).advance(20000, crabbing_speed=25e-6)
    u = 0.1 * np.sin(np.arange(20000) / 50.0)
    c = Simulator(model).advance(20000, control_force=u)
    assert not np.array_equal(a.velocity, b.velocity)
    assert not np.array_equal(a.velocity, c.velocity)
    # the published force is the friction law at the sample's velocity plus the control
    assert np.allclose(c.friction_force, model.friction(c.velocity, 50e-6) + u,
                       rtol=1e-12, atol=1e-12)
    assert np.allclose(b.friction_force, model.friction(b.velocity, 25e-6), rtol=1e-12,
                       atol=1e-12)


def test_time_step_too_large_is_refused_with_a_clear_message():
    with pytest.raises(ParameterError, match=r'time_step.*highest mode.*10982 Hz'):
        build_model({'time_step': 5e-5})


def test_linear_growth_diverges_and_resets_without_nan():
    model = build_model({'friction.law': 'linear', 'velocity_limit': 1e-3})
    sim = Simulator(model)
    blk = sim.advance(int(0.2 / model.time_step))
    assert blk.divergences, 'the linear law must grow past the limit'
    assert np.all(np.isfinite(blk.velocity)) and np.max(np.abs(blk.velocity)) <= 1e-3
    assert len(blk.velocity) == int(0.2 / model.time_step)
    k = blk.divergences[0]
    assert blk.velocity[k] == 0.0                     # restarted from rest
    assert sim.divergence_count == len(blk.divergences)


def test_stop_policy_ends_the_run_at_the_divergence():
    model = build_model({'friction.law': 'linear', 'velocity_limit': 1e-3,
                         'divergence_policy': 'stop'})
    run = simulate(model, 0.2)
    assert run.stopped and len(run.t) == run.divergences[0]


def test_set_model_keeps_modal_state_of_common_modes():
    model = build_model({})
    sim = Simulator(model)
    sim.advance(5000)
    J = sim.J.copy()
    sim.set_model(build_model({'modes.m': [3, 2, 5], 'modes.n': [1, 1, 1],
                               'modes.loss_factor': [0.004, 0.07, 0.02]}))
    assert sim.J[0] == J[3] and sim.J[1] == J[2] and sim.J[2] == 0
    assert sim.sample == 5000


def test_excitation_noise_is_chunk_invariant_and_seeded():
    model = build_model({'excitation.noise_psd': 1e-9, 'excitation.noise_seed': 7})
    one = Simulator(model).advance(20000)
    sim = Simulator(model)
    parts = [sim.advance(k) for k in (1, 4999, 15000)]
    assert np.array_equal(np.concatenate([p.velocity for p in parts]), one.velocity)
    other = Simulator(build_model({'excitation.noise_psd': 1e-9,
                                   'excitation.noise_seed': 8})).advance(20000)
    assert not np.array_equal(other.velocity, one.velocity)
