"""Radiated sound: σ from the Rayleigh integral, sound power, pressure at a receiver."""
import math

import numpy as np
import pytest

from squeal_ros.model import build_model
from squeal_ros.model.disc import Disc, disc_modes
from squeal_ros.model.iteration import Simulator
from squeal_ros.model.radiation import (
    piston_efficiency,
    radiation_efficiency,
    radiation_efficiency_direct,
    radiator,
)
from squeal_ros.model.sound_replay import PressureStream, modal_velocities

A = 0.038


def _piston(r):
    return np.ones_like(r)


@pytest.mark.parametrize('ka', [0.05, 0.1, 0.3, 1.0, 2.0, 5.0, 10.0, 20.0])
def test_piston_against_the_analytic_formula(ka):
    expected = 1 - 2 * __import__('scipy').special.j1(2 * ka) / (2 * ka)
    assert piston_efficiency(ka) == pytest.approx(expected, rel=1e-14)
    sigma = radiation_efficiency(_piston, 0, 0.0, A, ka / A)
    direct = radiation_efficiency_direct(_piston, 0, 0.0, A, ka / A)
    tol = 0.01 if ka >= 0.1 else 0.05
    assert sigma == pytest.approx(expected, rel=tol)
    assert direct == pytest.approx(expected, rel=tol)
    # in fact both quadratures are exact to rounding
    assert sigma == pytest.approx(expected, rel=1e-9)


def test_disc_modes_both_forms_of_the_rayleigh_integral_agree():
    disc = Disc()
    for md in disc_modes(disc, [(0, 1), (1, 1), (2, 1), (3, 1), (4, 1), (0, 2)]):
        for f in (300.0, md.frequency_hz, 20000.0):
            k = 2 * math.pi * f / 343.23
            s1 = radiation_efficiency(md.radial, md.m, disc.inner_radius, disc.outer_radius, k)
            s2 = radiation_efficiency_direct(md.radial, md.m, disc.inner_radius,
                                             disc.outer_radius, k)
            assert s1 == pytest.approx(s2, rel=1e-6), (md.m, md.n, f)


def test_higher_order_modes_radiate_less_at_low_frequency():
    """Below coincidence σ falls with the number of nodal diameters (cancellation)."""
    disc = Disc()
    k = 2 * math.pi * 1000.0 / 343.23
    sig = [radiation_efficiency(md.radial, md.m, disc.inner_radius, disc.outer_radius, k)
           for md in disc_modes(disc, [(0, 1), (1, 1), (2, 1), (3, 1)])]
    assert sig[0] > sig[1] > sig[2] > sig[3] > 0
    # low-ka asymptotes: monopole ~ (ka)^2, dipole ~ (ka)^4
    k1, k2 = k / 10, k / 20          # ka 0.07 and 0.035
    md0, md1 = disc_modes(disc, [(0, 1), (1, 1)])

    def ratio(md):
        return (radiation_efficiency(md.radial, md.m, disc.inner_radius, disc.outer_radius, k2)
                / radiation_efficiency(md.radial, md.m, disc.inner_radius, disc.outer_radius, k1))
    r0, r1 = ratio(md0), ratio(md1)
    assert r0 == pytest.approx(0.25, rel=0.05)
    assert r1 == pytest.approx(1 / 16, rel=0.05)


SCHEMES = ('paper', 'linear_hold', 'quadratic_hold')


@pytest.mark.parametrize('scheme', SCHEMES)
def test_modal_velocities_sum_to_the_contact_velocity(scheme):
    model = build_model({'modes.loss_factor': [0.07, 0.07, 0.07, 0.004, 0.02],
                         'integration': scheme})
    sim = Simulator(model)
    sim.advance(3000)
    J0, s0 = sim.J, sim.sample
    blk = sim.advance(5000)
    q = modal_velocities(model, J0, blk, s0)
    assert q.shape == (5, 5000)
    np.testing.assert_allclose(q.sum(axis=0), blk.velocity, rtol=0,
                               atol=1e-9 * np.max(np.abs(blk.velocity)))


@pytest.mark.parametrize('scheme', SCHEMES)
def test_modal_velocities_follow_divergence_resets(scheme):
    model = build_model({'friction.law': 'linear', 'velocity_limit': 1e-4,
                         'modes.loss_factor': [0.07, 0.07, 0.007, 0.07, 0.07],
                         'integration': scheme})
    sim = Simulator(model)
    blk = sim.advance(60000)
    assert blk.divergences
    q = modal_velocities(model, np.zeros(5, complex), blk, 0)
    np.testing.assert_allclose(q.sum(axis=0), blk.velocity, rtol=0, atol=1e-12)


def _busy_run(scheme, n=24000, chunks=(1, 2999, 5000, 16000)):
    """A run that exercises every term of the state update: built-in feedback with an
    off-diameter actuator (sin components), excitation noise, a control force per sample,
    steps in V within a block (F_{k+1} at V_k differs from F_k at V_{k+1}), a switch of
    the friction law between blocks (quadratic_hold restarts with the linear-hold
    weights) and divergence resets."""
    params = {'integration': scheme, 'feedback.enabled': True, 'feedback.gain': 2000.0,
              'feedback.delay': 3e-5, 'feedback.actuator_angle': 0.7,
              'feedback.band_center': 6400.0, 'excitation.noise_psd': 1e-8,
              'velocity_limit': 3e-5}
    model = build_model(params)
    rng = np.random.default_rng(5)
    sim = Simulator(model)
    V = 20e-6 * (1 + 0.3 * (np.arange(n) // 700 % 2))     # stick at |v| < velocity_limit
    u = 0.05 * rng.standard_normal(n)
    out = []
    for i, k in enumerate(chunks):
        if i == 2:
            sim.set_model(build_model({**params, 'friction.law': 'linear'}), keep_state=True)
        J0, s0, current = sim.J, sim.sample, sim.model
        out.append((current, J0, s0, sim.advance(k, V[s0:s0 + k], u[s0:s0 + k])))
    return out


@pytest.mark.parametrize('scheme', SCHEMES)
def test_replay_is_the_schemes_own_state_update(scheme):
    """Σ_c q_c is the contact velocity and the closed-form replay ends in the simulator's
    state, through every input of the update (fails if a hold scheme's F_{k+1}, F_{k-1}
    were taken from the neighbouring samples' friction_force, or with eq 4.5's b)."""
    import dataclasses

    from squeal_ros.model.sound_replay import _advance_state, replay_weights
    out = _busy_run(scheme)
    assert sum(len(b.divergences) for *_, b in out) >= 5
    assert out[2][0] is not out[0][0]            # the law switched
    if scheme != 'paper':     # V steps in stick: F(v_k+1; V_k) is not the next sample's F
        from squeal_ros.model.iteration import hold_forces
        jumps = []
        for *_, blk in out:
            rec, G = blk.hold_record, hold_forces(blk)[0]
            k = np.flatnonzero(np.diff(rec.crabbing_speed) != 0)
            k = k[np.isin(k + 1, [c[1] for c in rec.calls], invert=True)]
            nxt = blk.friction_force[k + 1] - rec.external_force[k + 1] + rec.external_force[k]
            jumps.extend(np.abs(G[k] - nxt))
        assert max(jumps) > 0.1                      # N
    rw = replay_weights(out[0][0])
    J = np.zeros(len(rw.a), complex)
    for model, _, s0, blk in out:
        q = modal_velocities(model, J, blk, s0)
        np.testing.assert_allclose(q[:5].sum(axis=0), blk.velocity, rtol=0,
                                   atol=1e-12 * np.max(np.abs(blk.velocity)))
        J = _advance_state(rw, J, dataclasses.replace(blk, state=None), s0)
        np.testing.assert_allclose(J, blk.state, rtol=0, atol=1e-12 * np.max(np.abs(J)))
    # the compiled stream and its scipy oracle give the same pressure
    from types import SimpleNamespace

    from squeal_ros.model.sound_replay import compile_replay, component_pressure_factors
    compile_replay()
    ps = PressureStream()
    for model, J0, s0, blk in out:
        ps.before(SimpleNamespace(model=model, J=J0, sample=s0))
        kappa = component_pressure_factors(model, radiator(model))
        ref = kappa @ modal_velocities(model, J0, blk, s0)
        np.testing.assert_allclose(ps.pressure(blk), ref, rtol=0,
                                   atol=1e-12 * np.max(np.abs(ref)))


def test_sound_pressure_halves_with_distance_and_hemisphere_is_3db_louder():
    base = build_model({})
    rad = radiator(base)
    far = radiator(base, {**base.params, 'radiation.distance': 15.0})
    free = radiator(base, {**base.params, 'radiation.field': 'free'})
    W = rad.power(np.full(5, 1e-10))
    ratio_db = 10 * np.log10(rad.pressure_squared(W) / far.pressure_squared(W))
    assert ratio_db == pytest.approx(20 * np.log10(2), abs=1e-12)      # 6.02 dB
    assert 10 * np.log10(rad.pressure_squared(W) / free.pressure_squared(W)) == \
        pytest.approx(10 * np.log10(2), abs=1e-12)
    for md in rad.modes:     # p^2 = rho c W / (2 pi r^2) per mode
        assert md.pressure_factor ** 2 == pytest.approx(
            rad.rho * rad.c * md.power_per_square_velocity / (2 * np.pi * 7.5 ** 2))


def test_pressure_stream_is_continuous_across_blocks():
    model = build_model({})
    one = Simulator(model)
    ps1 = PressureStream()
    ps1.before(one)
    whole = ps1.pressure(one.advance(20000))
    two = Simulator(model)
    ps2 = PressureStream()
    parts = []
    for n in (1234, 5000, 13766):
        ps2.before(two)
        parts.append(ps2.pressure(two.advance(n)))
    np.testing.assert_allclose(np.concatenate(parts), whole, rtol=0,
                               atol=1e-9 * np.max(np.abs(whole)))
    assert np.max(np.abs(whole)) > 0


@pytest.mark.parametrize('scheme', SCHEMES)
@pytest.mark.parametrize('params', [
    {'modes.loss_factor': [0.07, 0.07, 0.07, 0.004, 0.02]},
    {'friction.law': 'linear', 'velocity_limit': 1e-4,               # with resets
     'modes.loss_factor': [0.07, 0.07, 0.007, 0.07, 0.07]}])
def test_sound_sink_that_skips_early_blocks_keeps_the_same_final_window(params, scheme):
    import dataclasses

    from squeal_ros.model.sound_replay import SoundSink
    model = build_model({**params, 'integration': scheme})
    total, keep, chunk = 150_000, 16_669, 20_000
    resets = Simulator(model).advance(total).divergences
    # with resets: one block ends just before a divergence (the next starts with it),
    # inside the kept window
    cut = next((d for d in resets if total - keep + 2000 < d < total - 2000), None)
    assert (cut is not None) == ('velocity_limit' in params)
    full = SoundSink(model, keep)
    lean = SoundSink(model, keep, every_block=False)                 # takes Block.state
    replayed = SoundSink(model, keep, every_block=False)             # closed-form replay
    sim = Simulator(model)
    while sim.sample < total:
        n = min(chunk, total - sim.sample)
        if cut is not None and sim.sample < cut < sim.sample + n:
            n = cut - sim.sample
        blk = sim.advance(n)
        full.append(blk)
        lean.append(blk)
        replayed.append(dataclasses.replace(blk, state=None))
    ref = full.window(keep)
    scale = np.max(np.abs(ref))
    assert scale > 0 and ref.shape == (5, keep)
    for sink in (lean, replayed):
        np.testing.assert_allclose(sink.window(keep), ref, rtol=0, atol=1e-12 * scale)
    # the closed-form replay of the scheme's update (through the resets) is the
    # iteration's own state
    np.testing.assert_allclose(replayed.J, sim.J, rtol=0, atol=1e-12 * np.max(np.abs(sim.J)))
    # a run stopped early still has its last samples; fewer than asked: None
    short, ref_short = SoundSink(model, keep, every_block=False), SoundSink(model, keep)
    sim = Simulator(model)
    for _ in range(3):
        blk = sim.advance(7000)
        short.append(blk)
        ref_short.append(blk)
    np.testing.assert_allclose(short.window(keep), ref_short.window(keep), rtol=0,
                               atol=1e-12 * np.max(np.abs(ref_short.window(keep))))
    assert short.window(21_001) is None
