"""Per-sample loops of the hold schemes (:mod:`squeal_ros.model.schemes`): numba and oracle.

The same state as the paper's kernel (:mod:`squeal_ros.model.kernel`): J per
modal component, real and imaginary parts.  One step, with φ = F(v; V) the
friction force alone and u_k, w_k the held control and feedback forces:

    φ_k     = F(v_k; V_k)        (= the previous step's end force while V stays)
    v_pred  = Re Σ c (a J_k) + βm (φ_{k-1} + u_k) + β0 (φ_k + u_k) + β1 u_k + βw w_k
    v_{k+1} = v_pred + β1 φ_{k+1},  φ_{k+1} = F(v_{k+1}; V_k)   (implicit, one scalar)
    J_{k+1} = a J_k + wm (φ_{k-1} + u_k) + w0 (φ_k + u_k) + w1 (φ_{k+1} + u_k) + b_act w_k

(the hold weights sum to eq 4.5's b, so u_k enters exactly as a held force).
The first step from rest uses the linear-hold weights (s0, s1) with wm = 0;
``linear_hold`` uses them throughout (it keeps no history).

The next step's Re Σ c a J_{k+1} is formed as Re Σ (c a²) J_k + γ0 (φ_k + u_k) +
γm (φ_{k-1} + u_k) + γw w_k + γ1 (φ_{k+1} + u_k) (γ = Re Σ c a w for each
weight), so only one multiply-add follows the solve and the sum over the
components overlaps with it: the per-sample dependency chain stays short.
v_{k+1} (the solved value) and that sum are kept between calls in the :class:`History`, so
chunked runs are bit-identical to unchunked ones.

Arguments, named tuples like the paper kernel's: ``J`` (:class:`~squeal_ros.model.kernel.State`,
in place); ``c`` (:class:`HoldModal`: a, b_act, c_sensor, c_contact·a² and the hold
weights wm, w0, w1, s0, s1 per component, the observers' c); ``b``
(:class:`HoldScalars`: the contact sums β, γ and the branch factors); ``fr``, ``fb``
(friction and built-in feedback, as in the paper kernel; every law up to ``polach``);
``h`` (:class:`History`, what a step hands to the next); V, u (per sample); ``out``
(:class:`~squeal_ros.model.kernel.Outputs`: v, F = φ_k + u_k, w, v_obs, and ``end``);
v_limit.  Returns (samples done, the :class:`History` after them); stops before
sample k when |v_k| exceeds ``v_limit`` or is not finite.  A simulator binds J, c, b,
fr and fb once per model (:data:`HOLD_KERNELS`, :func:`bind_hold_fast`) and passes the
rest per call.

``out.end[k]`` (G) receives the step's end force φ_{k+1} + u_k only where V changes after
the step (V[k+1] != V[k]); elsewhere φ_{k+1} is the next sample's φ
(F_out[k+1] - u[k+1]) and, after the last step, ``History.phi_next`` (which the
simulator adds to the record).  From these the modal
sound replay rebuilds every step's forces
(:func:`squeal_ros.model.iteration.hold_forces`) without a store per sample in
the kernel (two stores per sample cost it 8-18 %).
"""
from __future__ import annotations

import types
from typing import NamedTuple

import numba
import numpy as np

from . import implicit
from .friction import LINEAR, STICK_SLIP, STICK_SLIP_P, friction_force, friction_slope
from .implicit import solve_step
from .slots import pack, slots
from .kernel import (KERNEL_DIGEST, Feedback, Friction, Outputs, State, _feedback_force,
                     _feedback_jit, _friction_jit)
from .jit_cache import njit_cached


def _rebind(fn, **names):
    """``fn`` with some global names replaced (compiled callees for numba)."""
    glb = dict(fn.__globals__)
    glb.update(names)
    return types.FunctionType(fn.__code__, glb, fn.__name__, fn.__defaults__, fn.__closure__)


_njit = njit_cached(KERNEL_DIGEST)
_slope_jit = _njit(friction_slope)
_pick_jit = _njit(implicit._branch_pick)
_general_jit = _njit(_rebind(implicit.solve_general, friction_force=_friction_jit,
                             friction_slope=_slope_jit, _branch_pick=_pick_jit))
# the piecewise-linear path is short: inlined into the kernel (a call costs as much)
_piecewise_jit = numba.njit(inline='always')(implicit.solve_piecewise)


class HoldModal(NamedTuple):
    """Per-component coefficients of the hold schemes (real, imaginary parts, (M,)):
    a, b_actuator, c_sensor, c_contact·a², the weights wm, w0, w1 (steady) and s0, s1
    (first step, linear hold) of :func:`~squeal_ros.model.schemes.hold_weights`; the
    observers' c (P, M)."""

    a_re: np.ndarray
    a_im: np.ndarray
    b_actuator_re: np.ndarray
    b_actuator_im: np.ndarray
    c_sensor_re: np.ndarray
    c_sensor_im: np.ndarray
    ca2_re: np.ndarray
    ca2_im: np.ndarray
    wm_re: np.ndarray
    wm_im: np.ndarray
    w0_re: np.ndarray
    w0_im: np.ndarray
    w1_re: np.ndarray
    w1_im: np.ndarray
    s0_re: np.ndarray
    s0_im: np.ndarray
    s1_re: np.ndarray
    s1_im: np.ndarray
    c_observers_re: np.ndarray
    c_observers_im: np.ndarray


class HoldScalars(NamedTuple):
    """Contact sums of the hold schemes: β = Re Σ c x for the weights x (wm, w0, w1;
    σ0, σ1 for s0, s1; βw for b_actuator), the branch factors
    (:func:`~squeal_ros.model.implicit.branch_factors`) for β1 and for σ1, ``quadratic``
    (1 for quadratic_hold, else 0), and γ = Re Σ c a x (γ1, γ0, γm steady; γ1, γ0 first
    step; γw)."""

    beta_m: float
    beta_0: float
    beta_1: float
    sigma_0: float
    sigma_1: float
    beta_w: float
    r_slip: float
    r_stick: float
    r_slip_first: float
    r_stick_first: float
    quadratic: float
    gamma_1: float
    gamma_1_first: float
    gamma_0: float
    gamma_m: float
    gamma_0_first: float
    gamma_w: float


class History(NamedTuple):
    """What one step hands to the next (and one kernel call to the next).

    ``v``: v_k; ``phi_prev``: φ_{k-1}; ``steady``: 1 when φ_{k-1} is valid (the
    steady weights apply), 0 for a first step; ``phi_next``: φ_k as the previous step
    solved it; ``V_next``: the V it was solved at; ``known``: 1 when ``phi_next`` is
    valid; ``cav``: Re Σ c a J_k.
    """

    v: float
    phi_prev: float
    steady: float
    phi_next: float
    V_next: float
    known: float
    cav: float


def advance_hold_reference(J, c, b, fr, fb, h, V, u, out, v_limit):
    """Plain-Python oracle of :func:`advance_hold_fast` (same arguments, same results)."""
    N, P = len(J.re), c.c_observers_re.shape[0]
    jr, ji = J.re.tolist(), J.im.tolist()
    (ar, ai, bar, bai, csr, csi, car, cai, wmr, wmi, w0r, w0i, w1r, w1i,
     s0r, s0i, s1r, s1i) = (row.tolist() for row in c[:18])
    orr, oii = c.c_observers_re.tolist(), c.c_observers_im.tolist()
    law, pl = fr.law, [float(x) for x in fr.p]
    v_out, F_out, w_out, G_out, vobs_out = out.v, out.F, out.w, out.end, out.v_obs
    (bm_, b0_, b1_, sb0, sb1, bw, rs1, rs2, rf1, rf2, quad, gs, gf, c0s, cms, c0f,
     cw) = (float(x) for x in b)
    on = bool(fb.on)
    s, fprev, have, phin, Vn, known, pp = (float(x) for x in h)
    ys = 0.0
    for j in range(N):
        ys += csr[j] * jr[j] - csi[j] * ji[j]
    done = len(v_out)
    for k in range(len(v_out)):
        if not abs(s) <= v_limit:
            done = k
            break
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += orr[q][j] * jr[j] - oii[q][j] * ji[j]
            vobs_out[q, k] = so
        Vk = float(V[k])
        uk = float(u[k])
        phi = phin if (known != 0.0 and Vk == Vn) else friction_force(law, s, Vk, pl)
        f0 = phi + uk
        w = _feedback_force(fb, ys) if on else 0.0
        v_out[k] = s
        F_out[k] = f0
        w_out[k] = w
        if have != 0.0:
            fm = fprev + uk
            vp = pp + bm_ * fm + b0_ * f0 + b1_ * uk + bw * w
            b1, r1, r2, g1, c0, cm = b1_, rs1, rs2, gs, c0s, cms
            x0_r, x0_i, x1_r, x1_i = w0r, w0i, w1r, w1i
        else:
            fm = 0.0
            vp = pp + sb0 * f0 + sb1 * uk + bw * w
            b1, r1, r2, g1, c0, cm = sb1, rf1, rf2, gf, c0f, 0.0
            x0_r, x0_i, x1_r, x1_i = s0r, s0i, s1r, s1i
        vn, phin = solve_step(law, vp, b1, Vk, pl, vp + b1 * phi, r1, r2)
        g = phin + uk
        if k + 1 < len(v_out) and V[k + 1] != Vk:
            G_out[k] = g
        qx = 0.0
        ys = 0.0
        for j in range(N):
            qx += car[j] * jr[j] - cai[j] * ji[j]
            xr = ar[j] * jr[j] - ai[j] * ji[j] + x0_r[j] * f0
            xi = ai[j] * jr[j] + ar[j] * ji[j] + x0_i[j] * f0
            if have != 0.0:
                xr += wmr[j] * fm
                xi += wmi[j] * fm
            if on:
                xr += bar[j] * w
                xi += bai[j] * w
            xr += x1_r[j] * g
            xi += x1_i[j] * g
            jr[j] = xr
            ji[j] = xi
            if on:
                ys += csr[j] * xr - csi[j] * xi
        pp = qx + c0 * f0 + cm * fm + cw * w + g1 * g
        s = vn
        fprev = phi
        have = quad
        Vn = Vk
        known = 1.0
    J.re[:] = jr
    J.im[:] = ji
    return done, History(s, fprev, have, phin, Vn, known, pp)


#: the slots of the packed contact sums of the fast kernel: :class:`HoldScalars`' fields
HOLD_SUMS = slots('HoldSums', HoldScalars._fields)


def bind_hold_fast(J, c, b, fr, fb):
    """``advance(h, V, u, out, v_limit) -> (samples done, History)``: the compiled loop of
    the hold schemes on the state ``J`` (in place) with the coefficients ``c``, ``b``,
    ``fr``, ``fb`` fixed.

    The fixed arguments are prepared once: the named tuples as the plain tuples numba's
    dispatcher types in C (named ones it types in Python), the sums ``b`` packed into one
    array (:data:`HOLD_SUMS`; a float in a tuple costs ~0.05 µs a call to unbox).  The
    per-component coefficients stay separate arrays: as rows of one 2-D array they cost
    the 50-mode ``quadratic_hold`` loop 7-9 % (measured per sample, interleaved, under
    load).
    """
    fixed = (tuple(J), tuple(c), pack(HOLD_SUMS, b._asdict()), tuple(fr), tuple(fb))

    def advance(h, V, u, out, v_limit):
        done, hist = _advance_hold_jit(*fixed, tuple(h), V, u, tuple(out), v_limit)
        return done, History(*hist)
    return advance


def bind_hold_reference(J, c, b, fr, fb):
    """:func:`bind_hold_fast` for the plain-Python oracle :func:`advance_hold_reference`."""
    def advance(h, V, u, out, v_limit):
        return advance_hold_reference(J, c, b, fr, fb, h, V, u, out, v_limit)
    return advance


def advance_hold_fast(J, c, b, fr, fb, h, V, u, out, v_limit):
    """Compiled per-sample loop of the hold schemes; state in place; returns (samples done,
    the history after them).  Same arguments as :func:`advance_hold_reference`; packs the
    coefficients on every call (a simulator binds them once: :func:`bind_hold_fast`)."""
    return bind_hold_fast(J, c, b, fr, fb)(h, V, u, out, v_limit)


@_njit
def _advance_hold_jit(J_, c_, b, fr_, fb_, h_, V, u, out_, v_limit):  # noqa: C901 - one jitted time-step loop, kept in one piece
    J, c, fr, fb = State(*J_), HoldModal(*c_), Friction(*fr_), Feedback(*fb_)
    h, out = History(*h_), Outputs(*out_)
    S = HOLD_SUMS
    Jr, Ji = J.re, J.im
    cor, coi = c.c_observers_re, c.c_observers_im
    N, P = Jr.shape[0], cor.shape[0]
    ar, ai, bar, bai = c.a_re, c.a_im, c.b_actuator_re, c.b_actuator_im
    csr, csi, car, cai = c.c_sensor_re, c.c_sensor_im, c.ca2_re, c.ca2_im
    wmr, wmi, w0r, w0i, w1r, w1i = c.wm_re, c.wm_im, c.w0_re, c.w0_im, c.w1_re, c.w1_im
    s0r, s0i, s1r, s1i = c.s0_re, c.s0_im, c.s1_re, c.s1_im
    bm_, b0_, b1_, sb0, sb1, bw = (b[S.beta_m], b[S.beta_0], b[S.beta_1], b[S.sigma_0],
                                   b[S.sigma_1], b[S.beta_w])
    rs1, rs2, rf1, rf2, quad = (b[S.r_slip], b[S.r_stick], b[S.r_slip_first],
                                b[S.r_stick_first], b[S.quadratic])
    gs, gf, c0s, cms, c0f, cw = (b[S.gamma_1], b[S.gamma_1_first], b[S.gamma_0], b[S.gamma_m],
                                 b[S.gamma_0_first], b[S.gamma_w])
    law, p = fr.law, fr.p
    v_out, F_out, w_out, G_out, vobs_out = out.v, out.F, out.w, out.end, out.v_obs
    simple = law == LINEAR or (law == STICK_SLIP and p[STICK_SLIP_P.delta_v] < 0.0)
    on = fb.on
    s, fprev, have, phin, Vn, known, pp = h.v, h.phi_prev, h.steady, h.phi_next, h.V_next, \
        h.known, h.cav
    ys = 0.0
    for j in range(N):
        ys += csr[j] * Jr[j] - csi[j] * Ji[j]
    done = v_out.shape[0]
    for k in range(v_out.shape[0]):
        if not abs(s) <= v_limit:
            done = k
            break
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += cor[q, j] * Jr[j] - coi[q, j] * Ji[j]
            vobs_out[q, k] = so
        Vk = V[k]
        uk = u[k]
        if known != 0.0 and Vk == Vn:
            phi = phin
        else:
            phi = _friction_jit(law, s, Vk, p)
        f0 = phi + uk
        w = 0.0
        if on:
            w = _feedback_jit(fb, ys)
        v_out[k] = s
        F_out[k] = f0
        w_out[k] = w
        qx = 0.0
        ys = 0.0
        if have != 0.0:
            fm = fprev + uk
            vp = pp + bm_ * fm + b0_ * f0 + b1_ * uk + bw * w
            if simple:
                vn, phin = _piecewise_jit(law, vp, b1_, Vk, p, rs1, rs2)
            else:
                vn, phin = _general_jit(law, vp, b1_, Vk, p, vp + b1_ * phi, rs1, rs2)
            g = phin + uk
            if on:
                for j in range(N):
                    qx += car[j] * Jr[j] - cai[j] * Ji[j]
                    xr = ar[j] * Jr[j] - ai[j] * Ji[j] + w0r[j] * f0
                    xi = ai[j] * Jr[j] + ar[j] * Ji[j] + w0i[j] * f0
                    xr += wmr[j] * fm
                    xi += wmi[j] * fm
                    xr += bar[j] * w
                    xi += bai[j] * w
                    xr += w1r[j] * g
                    xi += w1i[j] * g
                    Jr[j] = xr
                    Ji[j] = xi
                    ys += csr[j] * xr - csi[j] * xi
            else:
                for j in range(N):
                    qx += car[j] * Jr[j] - cai[j] * Ji[j]
                    xr = ar[j] * Jr[j] - ai[j] * Ji[j] + w0r[j] * f0
                    xi = ai[j] * Jr[j] + ar[j] * Ji[j] + w0i[j] * f0
                    xr += wmr[j] * fm
                    xi += wmi[j] * fm
                    xr += w1r[j] * g
                    xi += w1i[j] * g
                    Jr[j] = xr
                    Ji[j] = xi
            pp = qx + c0s * f0 + cms * fm + cw * w + gs * g
        else:
            vp = pp + sb0 * f0 + sb1 * uk + bw * w
            if simple:
                vn, phin = _piecewise_jit(law, vp, sb1, Vk, p, rf1, rf2)
            else:
                vn, phin = _general_jit(law, vp, sb1, Vk, p, vp + sb1 * phi, rf1, rf2)
            g = phin + uk
            if on:
                for j in range(N):
                    qx += car[j] * Jr[j] - cai[j] * Ji[j]
                    xr = ar[j] * Jr[j] - ai[j] * Ji[j] + s0r[j] * f0
                    xi = ai[j] * Jr[j] + ar[j] * Ji[j] + s0i[j] * f0
                    xr += bar[j] * w
                    xi += bai[j] * w
                    xr += s1r[j] * g
                    xi += s1i[j] * g
                    Jr[j] = xr
                    Ji[j] = xi
                    ys += csr[j] * xr - csi[j] * xi
            else:
                for j in range(N):
                    qx += car[j] * Jr[j] - cai[j] * Ji[j]
                    xr = ar[j] * Jr[j] - ai[j] * Ji[j] + s0r[j] * f0
                    xi = ai[j] * Jr[j] + ar[j] * Ji[j] + s0i[j] * f0
                    xr += s1r[j] * g
                    xi += s1i[j] * g
                    Jr[j] = xr
                    Ji[j] = xi
            pp = qx + c0f * f0 + cw * w + gf * g
        if k + 1 < v_out.shape[0] and V[k + 1] != Vk:
            G_out[k] = g
        s = vn
        fprev = phi
        have = quad
        Vn = Vk
        known = 1.0
    return done, (s, fprev, have, phin, Vn, known, pp)


#: ``bind(J, c, b, fr, fb) -> advance(h, V, u, out, v_limit)`` by kernel name
HOLD_KERNELS = {'fast': bind_hold_fast, 'reference': bind_hold_reference}
