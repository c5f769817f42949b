"""Per-sample loops of the iteration (eqs 4.5-4.6): a numba kernel and its plain oracle.

Both loops run the same recurrence, in the same operation order, on the state
J = e^{-iψt} I(t) (eq 4.5 multiplied by e^{-iψt}, which keeps the numbers
bounded for long runs), one entry per modal component (see
:mod:`squeal_ros.model.coupling`), held as real and imaginary parts:

    v_k     = Σ Re(c_contact J_k)                                   (4.6)
    F_k     = F(v_k; V_k) + u_k                 friction + external control force
    y_k     = h(Σ Re(c_sensor J_k)),  w_k = -K y_{k-d}              built-in feedback
    J_{k+1} = a J_k + b_contact F_k + b_actuator w_k                (4.5)

h is an optional biquad band-pass, d a delay in samples (ring buffer), and w is
clipped to ±limit when a limit is set.  The velocity sums of the next sample are
accumulated while the components are updated (one pass per sample).  Each loop
returns the number of samples done; it stops early, before sample k, when |v_k|
exceeds ``v_limit`` or is not finite (the caller applies the divergence policy).

Arguments, each a named tuple (numba compiles them as such): ``J`` (:class:`State`,
the state, in place); ``c`` (:class:`Modal`, the per-component coefficients a,
b_contact, b_actuator, c_contact, c_sensor and the observers' c, (P, M)); ``fr``
(:class:`Friction`: the law id and its packed coefficients,
:data:`~squeal_ros.model.friction.N_COEFFS` of them, as
:func:`~squeal_ros.model.friction.friction_force` reads them for every law up to
``polach``); ``fb`` (:class:`Feedback`: the settings, and the biquad state, the delay
line of length d + 1 and its write index, in place); V, u (per sample); ``out``
(:class:`Outputs`); v_limit.  A simulator binds J, c, fr and fb once per model
(:data:`KERNELS`, :func:`bind_fast`) and passes the rest per call.
"""
from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from .friction import friction_force
from .jit_cache import njit_cached, source_digest

#: every source compiled into this module's and kernel_hold's jitted functions
KERNEL_SOURCES = ('kernel.py', 'kernel_hold.py', 'friction.py', 'implicit.py', 'slots.py')
#: their digest, after which the kernels' numba cache entries are named
KERNEL_DIGEST = source_digest(Path(__file__).with_name(name) for name in KERNEL_SOURCES)
_njit = njit_cached(KERNEL_DIGEST)

_friction_jit = _njit(friction_force)


class State(NamedTuple):
    """The modal state J, one entry per modal component (advanced in place)."""

    re: np.ndarray
    im: np.ndarray


class Modal(NamedTuple):
    """Per-component coefficients of eqs 4.5-4.6, real and imaginary parts (M,);
    the observers' (P, M)."""

    a_re: np.ndarray
    a_im: np.ndarray
    b_contact_re: np.ndarray
    b_contact_im: np.ndarray
    b_actuator_re: np.ndarray
    b_actuator_im: np.ndarray
    c_contact_re: np.ndarray
    c_contact_im: np.ndarray
    c_sensor_re: np.ndarray
    c_sensor_im: np.ndarray
    c_observers_re: np.ndarray
    c_observers_im: np.ndarray


class Friction(NamedTuple):
    """The friction law: its id and packed coefficients (:meth:`FrictionLaw.packed`)."""

    law: int
    p: np.ndarray


class Feedback(NamedTuple):
    """Built-in feedback w = -K h(y)_{k-d}: settings, and its state (arrays, in place).

    ``on``: feedback present; ``gain`` K; ``b0, b1, b2, a1, a2``: the biquad h;
    ``band``: h applied; ``limit``: |w| clip (0: none); ``z``: biquad state (z1, z2);
    ``ring``: the delay line (length d + 1); ``pos``: its write index (int64, (1,)).
    """

    on: bool
    gain: float
    b0: float
    b1: float
    b2: float
    a1: float
    a2: float
    band: bool
    limit: float
    z: np.ndarray
    ring: np.ndarray
    pos: np.ndarray


class Outputs(NamedTuple):
    """Per-sample outputs, written by the kernels: v, F (the force during the step), the
    feedback force w, the observers' velocity (P, n); ``end``: the hold schemes' end
    force where V changes after the step (:mod:`~squeal_ros.model.kernel_hold`; unused
    by the paper kernel)."""

    v: np.ndarray
    F: np.ndarray
    w: np.ndarray
    v_obs: np.ndarray
    end: np.ndarray


def _feedback_force(fb, y):
    """Filter y, push it into the delay line, return w = -K y_{k-d} (clipped)."""
    z = fb.z
    if fb.band:
        yf = fb.b0 * y + z[0]
        z[0] = fb.b1 * y - fb.a1 * yf + z[1]
        z[1] = fb.b2 * y - fb.a2 * yf
    else:
        yf = y
    ring, pos = fb.ring, fb.pos
    L = ring.shape[0]
    p = pos[0]
    ring[p] = yf
    w = -fb.gain * ring[(p + 1) % L]
    pos[0] = (p + 1) % L
    if fb.limit > 0.0:
        w = max(-fb.limit, min(fb.limit, w))
    return w


_feedback_jit = _njit(_feedback_force)


def advance_reference(J, c, fr, fb, V, u, out, v_limit):
    """Plain-Python oracle of :func:`advance_fast` (same arguments, same results)."""
    N, P = len(J.re), c.c_observers_re.shape[0]
    jr, ji = J.re.tolist(), J.im.tolist()
    ar, ai, bcr, bci, bar, bai = (x.tolist() for x in (c.a_re, c.a_im, c.b_contact_re,
                                                       c.b_contact_im, c.b_actuator_re,
                                                       c.b_actuator_im))
    ccr, cci, csr, csi = (x.tolist() for x in (c.c_contact_re, c.c_contact_im,
                                               c.c_sensor_re, c.c_sensor_im))
    orr, oii = c.c_observers_re.tolist(), c.c_observers_im.tolist()
    law, pl = fr.law, [float(x) for x in fr.p]
    v_out, F_out, w_out, vobs_out = out.v, out.F, out.w, out.v_obs
    on = bool(fb.on)
    s = 0.0
    ys = 0.0
    for j in range(N):
        s += ccr[j] * jr[j] - cci[j] * ji[j]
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
        f = friction_force(law, s, float(V[k]), pl) + float(u[k])
        w = _feedback_force(fb, ys) if on else 0.0
        v_out[k] = s
        F_out[k] = f
        w_out[k] = w
        s = 0.0
        ys = 0.0
        for j in range(N):
            xr = ar[j] * jr[j] - ai[j] * ji[j] + bcr[j] * f + bar[j] * w
            xi = ai[j] * jr[j] + ar[j] * ji[j] + bci[j] * f + bai[j] * w
            jr[j] = xr
            ji[j] = xi
            s += ccr[j] * xr - cci[j] * xi
            ys += csr[j] * xr - csi[j] * xi
    J.re[:] = jr
    J.im[:] = ji
    return done


def advance_fast(J, c, fr, fb, V, u, out, v_limit):
    """Compiled per-sample loop; updates the state in place; returns samples done.

    The named tuples cross into numba as plain tuples (numba's dispatcher types those
    in C, named ones in Python: ~25 µs a call) and are named again inside."""
    return _advance_jit(tuple(J), tuple(c), tuple(fr), tuple(fb), V, u, tuple(out), v_limit)


def bind_fast(J, c, fr, fb):
    """``advance(V, u, out, v_limit) -> samples done``: :func:`advance_fast` on the state
    ``J`` (in place) with ``c``, ``fr``, ``fb`` fixed, flattened to plain tuples once."""
    fixed = (tuple(J), tuple(c), tuple(fr), tuple(fb))

    def advance(V, u, out, v_limit):
        return _advance_jit(*fixed, V, u, tuple(out), v_limit)
    return advance


def bind_reference(J, c, fr, fb):
    """:func:`bind_fast` for the plain-Python oracle :func:`advance_reference`."""
    def advance(V, u, out, v_limit):
        return advance_reference(J, c, fr, fb, V, u, out, v_limit)
    return advance


@_njit
def _advance_jit(J_, c_, fr_, fb_, V, u, out_, v_limit):
    J, c, fr, fb, out = State(*J_), Modal(*c_), Friction(*fr_), Feedback(*fb_), Outputs(*out_)
    Jr, Ji = J.re, J.im
    ar, ai, bcr, bci = c.a_re, c.a_im, c.b_contact_re, c.b_contact_im
    bar, bai, ccr, cci = c.b_actuator_re, c.b_actuator_im, c.c_contact_re, c.c_contact_im
    csr, csi, cor, coi = c.c_sensor_re, c.c_sensor_im, c.c_observers_re, c.c_observers_im
    law, p = fr.law, fr.p
    v_out, F_out, w_out, vobs_out = out.v, out.F, out.w, out.v_obs
    N, P = Jr.shape[0], cor.shape[0]
    on = fb.on
    s = 0.0
    ys = 0.0
    for j in range(N):
        s += ccr[j] * Jr[j] - cci[j] * Ji[j]
        ys += csr[j] * Jr[j] - csi[j] * Ji[j]
    for k in range(v_out.shape[0]):
        if not abs(s) <= v_limit:
            return k
        for q in range(P):
            so = 0.0
            for j in range(N):
                so += cor[q, j] * Jr[j] - coi[q, j] * Ji[j]
            vobs_out[q, k] = so
        f = _friction_jit(law, s, V[k], p) + u[k]
        v_out[k] = s
        F_out[k] = f
        s = 0.0
        if on:
            w = _feedback_jit(fb, ys)
            w_out[k] = w
            ys = 0.0
            for j in range(N):
                xr = ar[j] * Jr[j] - ai[j] * Ji[j] + bcr[j] * f + bar[j] * w
                xi = ai[j] * Jr[j] + ar[j] * Ji[j] + bci[j] * f + bai[j] * w
                Jr[j] = xr
                Ji[j] = xi
                s += ccr[j] * xr - cci[j] * xi
                ys += csr[j] * xr - csi[j] * xi
        else:
            w_out[k] = 0.0
            for j in range(N):
                xr = ar[j] * Jr[j] - ai[j] * Ji[j] + bcr[j] * f
                xi = ai[j] * Jr[j] + ar[j] * Ji[j] + bci[j] * f
                Jr[j] = xr
                Ji[j] = xi
                s += ccr[j] * xr - cci[j] * xi
    return v_out.shape[0]


#: ``bind(J, c, fr, fb) -> advance(V, u, out, v_limit)`` by kernel name
KERNELS = {'fast': bind_fast, 'reference': bind_reference}
