"""A Block holds each quantity once: the hold schemes' end and previous forces are derived
from its HoldRecord, which joins with the blocks."""
import dataclasses

import numpy as np
import pytest

from squeal_ros.model import build_model
from squeal_ros.model.iteration import HoldCall, Simulator, hold_forces, join_blocks
from squeal_ros.model.sound_replay import (
    _advance_state,
    component_pressure_factors,
    modal_velocities,
    radiator,
    replay_weights,
    run_pressures,
)
from squeal_ros.params import defaults


def _model(scheme):
    return build_model({**defaults(), 'integration': scheme, 'velocity_limit': 3e-5,
                        'divergence_policy': 'reset'})


def _chunked(model, n=20000, seed=4):
    """A run in uneven chunks with V steps, noise-like u and divergence resets."""
    rng = np.random.default_rng(seed)
    V = 50e-6 * (1 + 0.3 * (np.arange(n) // 700 % 2))
    u = 0.05 * rng.standard_normal(n)
    sim, parts = Simulator(model), []
    while sim.sample < n:
        s = sim.sample
        k = min(int(rng.integers(1, 900)), n - s)
        parts.append(sim.advance(k, V[s:s + k], u[s:s + k]))
    return parts


def test_block_stores_no_force_twice():
    names = {f.name for f in dataclasses.fields(Simulator(_model('paper')).advance(3))}
    assert not names & {'end_force', 'prev_force'}
    blk = Simulator(_model('quadratic_hold')).advance(50)
    with pytest.raises(AttributeError):
        blk.end_force = np.zeros(50)
    G, M = hold_forces(blk)
    assert np.array_equal(blk.end_force, G) and np.array_equal(blk.prev_force, M, equal_nan=True)
    paper = Simulator(_model('paper')).advance(50)
    assert paper.hold_record is None and paper.end_force is None and paper.prev_force is None


@pytest.mark.parametrize('scheme', ['linear_hold', 'quadratic_hold'])
def test_joined_record_gives_the_parts_forces(scheme):
    parts = _chunked(_model(scheme))
    assert sum(len(p.divergences) for p in parts) >= 3
    joined = join_blocks(parts)
    rec = joined.hold_record
    assert sum(len(p.hold_record.calls) for p in parts) == len(rec.calls)
    assert all(isinstance(c, HoldCall) and c.quadratic == (scheme == 'quadratic_hold')
               for c in rec.calls)
    assert [c.first for c in rec.calls][0] == 0 and rec.calls[-1].stop == len(joined.t)
    for name in ('end_force', 'prev_force'):
        whole = getattr(joined, name)
        assert np.array_equal(whole, np.concatenate([getattr(p, name) for p in parts]),
                              equal_nan=True), name
    # the end force of each call's last step is the kernel's, not the next sample's
    ends = [c.stop - 1 for c in rec.calls if c.stop > c.first]
    assert np.array_equal(joined.end_force[ends], rec.kernel_end_force[ends])


def test_sound_replay_of_a_joined_run_equals_block_by_block():
    """run_pressures cuts the joined run in chunks that split kernel calls; the forces it
    replays are the blocks' own."""
    model = _model('quadratic_hold')
    parts = _chunked(model, n=4000, seed=9)
    whole = run_pressures(model, join_blocks(parts), chunk=1500)
    rw, kappa = replay_weights(model), component_pressure_factors(model, radiator(model))
    J, start, got = np.zeros(len(kappa), complex), 0, []
    for p in parts:
        got.append(kappa[:, None] * modal_velocities(model, J, p, start))
        J = _advance_state(rw, J, dataclasses.replace(p, state=None), start)
        start += len(p.t)
    np.testing.assert_allclose(np.concatenate(got, axis=1), whole, rtol=0,
                               atol=1e-9 * np.max(np.abs(whole)))
