"""The implicit scalar of the hold schemes: v = v_pred + β F(v; V), solved per step.

With the friction force held linearly or quadratically across a step
(:mod:`squeal_ros.model.schemes`), the end-of-step force F_{k+1} = F(v_{k+1})
enters v_{k+1} through one scalar weight β = Re Σ c_mn w1_mn, so each step solves

    h(v) = v - v_pred - β F(v; V) = 0.

The model refuses schemes for which 1 - β dF/dv ≤ 0 anywhere
(:func:`squeal_ros.model.scheme_check.check_scheme`), so h is strictly increasing and the
root is unique.

* ``linear`` and ``stick_slip`` (piecewise linear, eqs 5.1-5.2) are solved exactly,
  branch by branch: each branch's linear equation is solved and the solution kept
  if it lies on that branch (the comparisons of :func:`friction_force`); for the
  continuous reading of eq 5.2 the stick line's root decides the branch.  With the
  printed, discontinuous reading of eq 5.2 the root can fall into a jump of F; the
  velocity then sits on the band edge and F takes the value inside the jump that
  satisfies the equation (set-valued friction).
* the smooth laws (coulomb, bowed_string, creep_curve, polach) use Newton's method on h
  with the analytic slope
  (:func:`friction_slope`), started at the explicit predictor and safeguarded by
  the bracket of the root that every evaluation narrows (a Newton step leaving it
  is replaced by bisection).

Plain Python on purpose, like :func:`friction_force`: the reference kernel calls
it as is, the fast kernel compiles the same source with numba
(:mod:`squeal_ros.model.kernel_hold`; numba's disk cache follows the kernel's
own file, so touch it after editing this one).
"""
from __future__ import annotations

from .friction import LINEAR, STICK_SLIP, friction_force, friction_slope
from .friction import LINEAR_P as _L
from .friction import STICK_SLIP_P as _S


def _branch_pick(best: float, dist: float, v: float, guess: float) -> tuple[float, float]:
    d = abs(v - guess)
    if dist < 0.0 or d < dist:
        return v, d
    return best, dist


def solve_step(law: int, v_pred: float, beta: float, V: float, p, guess: float,
               r_slip: float, r_stick: float) -> tuple[float, float]:
    """(v, F): the root v of v = v_pred + β F(v; V) and the force F [N] there.

    ``guess`` (the explicit predictor v_pred + β F(v_k)) starts Newton's method and
    picks among several branch solutions, which only rounding at a band edge can
    produce.  ``r_slip`` = 1/(1 - β γ) and ``r_stick`` = 1/(1 - β Γ) are the
    precomputed branch factors of ``linear`` and ``stick_slip`` (:func:`branch_factors`).
    """
    if law == LINEAR or (law == STICK_SLIP and p[_S.delta_v] < 0.0):
        return solve_piecewise(law, v_pred, beta, V, p, r_slip, r_stick)
    return solve_general(law, v_pred, beta, V, p, guess, r_slip, r_stick)


def solve_piecewise(law: int, v_pred: float, beta: float, V: float, p, r_slip: float,
                    r_stick: float) -> tuple[float, float]:
    """:func:`solve_step` for ``linear`` and the continuous ``stick_slip`` (no calls: the
    fast kernel inlines it)."""
    if law == LINEAR:
        v = (v_pred + beta * p[_L.f0]) * r_slip
        return v, p[_L.f0] + p[_L.gamma] * v
    # h is continuous and increasing, so the root is on the stick branch unless the
    # stick line's own root leaves the band
    f0, gamma, stick = p[_S.f0], p[_S.gamma], p[_S.stick_slope]
    dV = (f0 + gamma * V) / (gamma - stick)
    v = (v_pred - beta * stick * V) * r_stick
    if v < V - dV:
        v = (v_pred + beta * f0) * r_slip
        return v, f0 + gamma * v
    if v > V + dV:
        v = (v_pred - beta * (f0 + 2.0 * gamma * V)) * r_slip
        return v, -f0 + gamma * (v - 2.0 * V)
    return v, stick * (v - V)


def solve_general(law: int, v_pred: float, beta: float, V: float, p, guess: float,
                  r_slip: float, r_stick: float) -> tuple[float, float]:
    """:func:`solve_step` for eq 5.2 as printed and the smooth laws (same arguments)."""
    if law == STICK_SLIP:
        f0, gamma, stick = p[_S.f0], p[_S.gamma], p[_S.stick_slope]
        # eq 5.2 as printed (explicit ΔV): jumps at the band edges
        lo_edge, hi_edge = V - p[_S.delta_v], V + p[_S.delta_v]
        best, dist = 0.0, -1.0
        v = (v_pred + beta * f0) * r_slip                                   # lower slip
        if v < lo_edge:
            best, dist = _branch_pick(best, dist, v, guess)
        v = (v_pred - beta * stick * V) * r_stick                           # stick
        if lo_edge <= v <= hi_edge:
            best, dist = _branch_pick(best, dist, v, guess)
        v = (v_pred - beta * (f0 + 2.0 * gamma * V)) * r_slip               # upper slip
        if v > hi_edge:
            best, dist = _branch_pick(best, dist, v, guess)
        if dist >= 0.0:
            return best, friction_force(law, best, V, p)
        # no branch holds the root: it sits in a jump of F at a band edge
        edge = lo_edge if abs(lo_edge - guess) <= abs(hi_edge - guess) else hi_edge
        if beta == 0.0:
            return edge, friction_force(law, edge, V, p)
        return edge, (edge - v_pred) / beta
    # smooth laws: Newton on the increasing h(v) from the explicit predictor, with the
    # bracket [lo, hi] of the root updated from every h evaluated; a step that leaves it
    # (or a non-positive h') bisects, or doubles outwards while one side is unknown
    inf = 1e308
    lo, hi = -inf, inf
    x = guess
    f = friction_force(law, x, V, p)
    hx = x - v_pred - beta * f
    for _ in range(200):
        tol = 8e-16 * (abs(x) + abs(v_pred) + abs(beta * f))
        if abs(hx) <= tol:
            break
        if hx > 0.0:
            hi = x
        else:
            lo = x
        d = 1.0 - beta * friction_slope(law, x, V, p)
        nx = x - hx / d if d > 0.0 else x
        if not lo < nx < hi:
            if lo > -inf and hi < inf:
                nx = 0.5 * (lo + hi)
            else:
                nx = x - 2.0 * hx - (tol if hx > 0.0 else -tol)
        if abs(nx - x) <= tol:
            x = nx
            f = friction_force(law, x, V, p)
            break
        x = nx
        f = friction_force(law, x, V, p)
        hx = x - v_pred - beta * f
    return x, f


def branch_factors(law: int, p, beta: float) -> tuple[float, float]:
    """(1/(1 - β γ), 1/(1 - β Γ)) for ``linear`` and ``stick_slip``; (0, 0) otherwise."""
    if law == LINEAR:
        return 1.0 / (1.0 - beta * p[_L.gamma]), 0.0
    if law == STICK_SLIP:
        return 1.0 / (1.0 - beta * p[_S.gamma]), 1.0 / (1.0 - beta * p[_S.stick_slope])
    return 0.0, 0.0
