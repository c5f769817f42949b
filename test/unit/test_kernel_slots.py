"""The hold kernel's coefficients packed by name: each named row and sum the compiled loop
reads is the field of the same name, and the bound kernel (packed once per model) gives
what the unbound call and the plain oracle give."""
import numpy as np
import pytest

from squeal_ros.model import build_model
from squeal_ros.model.iteration import Simulator
from squeal_ros.model.kernel import Outputs
from squeal_ros.model.kernel_hold import (
    HOLD_SUMS,
    HoldModal,
    HoldScalars,
    advance_hold_fast,
    bind_hold_fast,
    bind_hold_reference,
)


def _distinct_coefficients(M=3, P=2):
    """HoldModal and HoldScalars whose every field differs from every other."""
    rng = np.random.default_rng(1)
    c = HoldModal(*(0.1 * rng.standard_normal(M) for _ in HoldModal._fields[:-2]),
                  rng.standard_normal((P, M)), rng.standard_normal((P, M)))
    b = HoldScalars(*(1e-3 * (i + 1) for i in range(len(HoldScalars._fields))))
    return c, b


def test_packed_sums_are_the_named_fields():
    c, b = _distinct_coefficients()
    sim = Simulator(build_model({}))
    bound = bind_hold_fast((np.zeros(3), np.zeros(3)), c, b, sim._friction, sim._fb)
    fixed = bound.__closure__[0].cell_contents          # what each call hands numba
    rows, sums = fixed[1], fixed[2]
    assert HOLD_SUMS._fields == HoldScalars._fields
    for name in HOLD_SUMS._fields:
        assert sums[getattr(HOLD_SUMS, name)] == getattr(b, name), name
    named = HoldModal(*rows)                          # as the compiled loop names them
    for name in HoldModal._fields:
        assert getattr(named, name) is getattr(c, name), name


@pytest.mark.parametrize('scheme', ['linear_hold', 'quadratic_hold'])
def test_bound_unbound_and_reference_kernels_agree(scheme):
    model = build_model({'integration': scheme, 'observers.radius': [0.03],
                         'observers.angle': [0.5]})
    results = []
    for how in ('bound', 'unbound', 'reference'):
        sim = Simulator(model, 'reference' if how == 'reference' else 'fast')
        sim.advance(300)                        # into the growth: the history is steady
        J, fb, fr, h = sim._J, sim._fb, sim._friction, sim._history
        c, b = sim._hold_coefficients
        n = 400
        V, u = np.full(n, model.crabbing_speed), np.linspace(0, 0.02, n)
        out = Outputs(np.empty(n), np.empty(n), np.empty(n), np.empty((1, n)), np.empty(n))
        if how == 'bound':
            done, hist = bind_hold_fast(J, c, b, fr, fb)(h, V, u, out, model.velocity_limit)
        elif how == 'unbound':
            done, hist = advance_hold_fast(J, c, b, fr, fb, h, V, u, out, model.velocity_limit)
        else:
            done, hist = bind_hold_reference(J, c, b, fr, fb)(h, V, u, out,
                                                              model.velocity_limit)
        assert done == n
        results.append((out.v.copy(), out.F.copy(), out.v_obs.copy(), J.re.copy(), hist))
    bound, unbound, ref = results
    for x, y in zip(bound, unbound, strict=True):
        assert np.array_equal(x, y)                                 # the same loop
    scale = np.max(np.abs(ref[0]))
    assert scale > 1e-7                                              # the disc moves
    assert np.max(np.abs(bound[0] - ref[0])) <= 1e-9 * scale
    assert np.max(np.abs(bound[1] - ref[1])) <= 1e-9 * np.max(np.abs(ref[1]))
