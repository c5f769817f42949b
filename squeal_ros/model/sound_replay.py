"""The modal histories of a run replayed: per-mode contact velocities and sound pressure.

The modal contact velocities q_mn are not an output of the iteration, which
sums them; :func:`modal_velocities` replays the iteration's own state update per
component, from the state before the block and through its divergence resets,
so Σ_mn q_mn equals the contact velocity to rounding.  The update is that of
the model's ``integration`` scheme (:mod:`squeal_ros.model.schemes`):

* ``paper`` (eq 4.5): J_{k+1} = a J_k + b F_k + b_act w_k;
* ``linear_hold``: J_{k+1} = a J_k + w0 F_k + w1 F_{k+1} + b_act w_k;
* ``quadratic_hold``: J_{k+1} = a J_k + wm F_{k-1} + w0 F_k + w1 F_{k+1} + b_act w_k,
  with the linear-hold weights (s0, s1) on its first step from rest, after a
  divergence reset or a model switch.

F_k is the block's ``friction_force``, w_k its ``feedback_force``; the hold
schemes' F_{k+1} and F_{k-1} (each with the held external force u_k of step k,
and F_{k+1} at V_k) are its ``end_force`` and ``prev_force``, rebuilt from the
block's ``hold_record`` of the kernel calls (:func:`squeal_ros.model.iteration.hold_forces`;
NaN in ``prev_force`` marks a step with the linear-hold weights).

:class:`PressureStream` gives p(t) of a running simulator block by block (the
wheel), :func:`run_pressures` of a run in memory, :class:`SoundSink` the final
window of a streamed one (``squeal simulate``).  The radiation itself (σ_mn, κ_mn)
is :mod:`squeal_ros.model.radiation`.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from .chunks import CHUNK
from .radiation import Radiator, radiator


@dataclass(frozen=True)
class ReplayWeights:
    """Per-component weights of one scheme's state update (complex, length C).

    Steady step: J_{k+1} = a J_k + x0 F_k + xm F_{k-1} + x1 F_{k+1} + b_act w_k;
    a step without history (``prev_force`` NaN):
    J_{k+1} = a J_k + s0 F_k + s1 F_{k+1} + b_act w_k.  For ``paper`` s0 = b of
    eq 4.5 and every other force weight is 0.
    """

    a: np.ndarray
    x0: np.ndarray
    xm: np.ndarray
    x1: np.ndarray
    s0: np.ndarray
    s1: np.ndarray
    b_act: np.ndarray
    hold: bool


def replay_weights(model) -> ReplayWeights:
    """:class:`ReplayWeights` of ``model`` (the same weights :class:`Simulator` uses)."""
    from .coupling import state_space
    from .schemes import hold_weights
    ss = state_space(model)
    if model.integration == 'paper':
        z = np.zeros_like(ss.b_contact)
        return ReplayWeights(ss.a, ss.b_contact, z, z, ss.b_contact, z, ss.b_actuator, False)
    idx = [j for j, _ in ss.components]
    w = hold_weights(model.integration, model.modes.psi[idx],
                     np.array([kind == 'cos' for _, kind in ss.components], float),
                     ss.c_contact, model.time_step)
    return ReplayWeights(ss.a, w.w0, w.wm, w.w1, w.s0, w.s1, ss.b_actuator, True)


def _block_forces(rw: ReplayWeights, block, forces=None) -> tuple[np.ndarray, ...]:
    """(F_k, F_{k+1}, F_{k-1}, w_k) of the block as the replay weighs them; F_{k-1} is NaN
    on steps with the first-step weights (always for ``paper``).  ``forces``: the hold
    schemes' (F_{k+1}, F_{k-1}) when given, else rebuilt from the block's record."""
    n = len(block.t)
    F = np.asarray(block.friction_force, dtype=float)
    w = np.zeros(n) if block.feedback_force is None else \
        np.asarray(block.feedback_force, dtype=float)
    if not rw.hold:
        return F, np.zeros(n), np.full(n, np.nan), w
    if forces is None:
        from .iteration import hold_forces
        forces = hold_forces(block)
    if forces is None:
        raise ValueError('the block carries no hold_record (from Simulator.advance): its '
                         'modal state cannot be replayed with the hold weights')
    return F, np.asarray(forces[0], dtype=float), np.asarray(forces[1], dtype=float), w


def _drive(rw: ReplayWeights, F, G, M, w) -> np.ndarray:
    """The forcing of every component at every sample, shape (C, n).

    Only the terms a step uses are formed: ``paper`` (every step with the first-step
    weights, s1 = 0) costs one product, a steady ``quadratic_hold`` block no first-step
    sum, and w only with a feedback force (the sums are those of all terms, in order).
    """
    has = np.isfinite(M)
    drive = None
    if not has.all():
        drive = rw.s0[:, None] * F
        if rw.hold:
            drive = drive + rw.s1[:, None] * G
    if has.any():
        Mz = np.where(has, M, 0.0)
        steady = (rw.x0[:, None] * F + rw.xm[:, None] * Mz + rw.x1[:, None] * G)
        drive = steady if drive is None else np.where(has, steady, drive)
    if np.any(w):
        drive = drive + rw.b_act[:, None] * w
    return drive


def modal_velocities(model, J0: np.ndarray, block, start_sample: int,
                     forces=None) -> np.ndarray:
    """Contact velocities q_c(t) of every state component during ``block``, shape (C, n).

    Replays the scheme's update (:func:`replay_weights`; eq 4.5 for ``paper``) from
    ``J0``, the state before the block's first sample ``start_sample``, restarting
    from rest at each divergence of the block.  Row c is Re(-iψ g J_c) (the
    component's velocity at the contact if its shape were 1 there), so for cos
    components Σ_c rows = contact velocity.  ``forces``: the hold schemes' (F_{k+1},
    F_{k-1}) of the block, when it carries no record (a chunk cut out of a run).
    """
    from scipy import signal     # deferred: scipy.signal costs ~2 s to import (wheel start-up)
    from .coupling import state_space
    ss = state_space(model)
    rw = replay_weights(model)
    n = len(block.t)
    comps = ss.components
    idx = np.array([j for j, _ in comps], dtype=int)
    c_unit = -1j * model.modes.psi[idx] * model.modes.g[idx]
    drive_all = _drive(rw, *_block_forces(rw, block, forces))
    rel = [d - start_sample for d in block.divergences]
    cuts = [0] + [d for d in rel if 0 < d < n] + [n]
    q = np.empty((len(comps), n))
    zero = np.zeros(len(comps), complex)
    J_first = zero if 0 in rel else np.asarray(J0, dtype=complex)
    for s0, s1 in zip(cuts[:-1], cuts[1:], strict=False):
        J_seg = J_first if s0 == 0 else zero      # a divergence restarts the disc from rest
        for i in range(len(comps)):
            drive = drive_all[i, s0:s1]
            a = rw.a[i]
            # y_k = a y_{k-1} + drive_k with y_{-1} = J_seg: y_k is the state after sample k
            y, _ = signal.lfilter([1.0], [1.0, -a], drive, zi=np.array([a * J_seg[i]]))
            J_hist = np.empty(s1 - s0, complex)
            J_hist[0] = J_seg[i]
            J_hist[1:] = y[:-1]
            q[i, s0:s1] = (c_unit[i] * J_hist).real
    return q


def component_pressure_factors(model, rad: Radiator) -> np.ndarray:
    """κ of every state component (cos and sin parts of a mode share their mode's κ)."""
    from .coupling import state_space
    ss = state_space(model)
    return np.array([rad.modes[j].pressure_factor for j, _ in ss.components])


class ReplayCoeffs(NamedTuple):
    """Per-component coefficients of the replay (:class:`ReplayWeights`, real and
    imaginary parts, (C,)): a, x0, xm, x1, s0, s1, b_act and c = -iψ g."""

    a_re: np.ndarray
    a_im: np.ndarray
    x0_re: np.ndarray
    x0_im: np.ndarray
    xm_re: np.ndarray
    xm_im: np.ndarray
    x1_re: np.ndarray
    x1_im: np.ndarray
    s0_re: np.ndarray
    s0_im: np.ndarray
    s1_re: np.ndarray
    s1_im: np.ndarray
    b_act_re: np.ndarray
    b_act_im: np.ndarray
    c_re: np.ndarray
    c_im: np.ndarray


def _replay_pressure_py(Jr, Ji, coef, kappa, F, G, M, w, reset, p_out):
    """p_k = Σ_c κ_c Re(c_c J_c,k) with the scheme's update of :class:`ReplayWeights`.

    ``coef``: :class:`ReplayCoeffs`;
    F, G, M, w: F_k, F_{k+1}, F_{k-1} (NaN: first-step weights s0, s1), w_k.
    ``reset[k]`` puts the state at rest before sample k (a divergence).  The sums
    are in the kernels' order, so the state (Jr, Ji, updated in place) is the
    iteration's own; compiled, so the wheel pays ~µs per block.
    """
    C = Jr.shape[0]
    ar, ai, x0r, x0i = coef.a_re, coef.a_im, coef.x0_re, coef.x0_im
    xmr, xmi, x1r, x1i = coef.xm_re, coef.xm_im, coef.x1_re, coef.x1_im
    s0r, s0i, s1r, s1i = coef.s0_re, coef.s0_im, coef.s1_re, coef.s1_im
    bar, bai, cr, ci = coef.b_act_re, coef.b_act_im, coef.c_re, coef.c_im
    for k in range(F.shape[0]):
        if reset[k]:
            for c in range(C):
                Jr[c] = 0.0
                Ji[c] = 0.0
        acc = 0.0
        f, g, m, wk = F[k], G[k], M[k], w[k]
        steady = m == m          # not NaN
        for c in range(C):
            acc += kappa[c] * (cr[c] * Jr[c] - ci[c] * Ji[c])
            if steady:
                xr = ar[c] * Jr[c] - ai[c] * Ji[c] + x0r[c] * f
                xi = ai[c] * Jr[c] + ar[c] * Ji[c] + x0i[c] * f
                xr += xmr[c] * m
                xi += xmi[c] * m
                xr += bar[c] * wk
                xi += bai[c] * wk
                xr += x1r[c] * g
                xi += x1i[c] * g
            else:
                xr = ar[c] * Jr[c] - ai[c] * Ji[c] + s0r[c] * f + bar[c] * wk
                xi = ai[c] * Jr[c] + ar[c] * Ji[c] + s0i[c] * f + bai[c] * wk
                xr += s1r[c] * g
                xi += s1i[c] * g
            Jr[c] = xr
            Ji[c] = xi
        p_out[k] = acc


_COMPILED = threading.Event()
_COMPILE_LOCK = threading.Lock()
_COMPILE_THREAD: list[threading.Thread] = []
#: the numba-compiled :func:`_replay_pressure_py` (numba imported only when needed)
_REPLAY: list = []


def _compile_replay() -> None:
    import numba
    fn = numba.njit(cache=True)(_replay_pressure_py)
    z = np.zeros(1)
    fn(z.copy(), z.copy(), ReplayCoeffs(*(z for _ in ReplayCoeffs._fields)), z, z, z, z, z,
       np.zeros(1, np.bool_), z.copy())
    _REPLAY.append(fn)
    _COMPILED.set()


def compile_replay(background: bool = False) -> None:
    """Compile :func:`_replay_pressure_py` (or load it from numba's cache), once.

    A fresh install compiles for ~2 s; with ``background`` that happens on a thread
    and :class:`PressureStream` uses the scipy replay (same numbers) meanwhile, so a
    node starts at once.
    """
    if _COMPILED.is_set():
        return
    with _COMPILE_LOCK:
        if _COMPILED.is_set():
            return
        if not background:
            _compile_replay()
            return
        if not _COMPILE_THREAD:
            th = threading.Thread(target=_compile_replay, name='squeal-replay-compile',
                                  daemon=True)
            _COMPILE_THREAD.append(th)
            th.start()


class PressureStream:
    """Equivalent sound pressure p(t) = Σ κ q(t) of a running :class:`Simulator`, block by block.

    Call :meth:`before` with the simulator before each ``advance`` and
    :meth:`pressure` with the block it returned.  Rebuilds its factors when the
    simulator's model changes (by identity: a parameter change, a rolling speed, a
    switch of ``integration``).  The replay is the compiled
    :func:`_replay_pressure_py`; :func:`modal_velocities` is its plain (scipy) oracle,
    also used while the compiled one is not ready (``background`` compilation).
    """

    def __init__(self, model=None, *, background: bool = True):
        self._model = None
        self._coeffs = None
        self._kappa = None
        self._J0 = None
        self._start = 0
        if model is not None:
            radiator(model)     # the σ_mn quadratures now, not in the first block
        compile_replay(background)

    def before(self, sim) -> None:
        """Remember the state and sample counter before the next ``advance``."""
        if sim.model is not self._model:
            from .coupling import state_space
            model = sim.model
            ss = state_space(model)
            rw = replay_weights(model)
            idx = np.array([j for j, _ in ss.components], dtype=int)
            c_unit = -1j * model.modes.psi[idx] * model.modes.g[idx]
            self._kappa = np.ascontiguousarray(
                component_pressure_factors(model, radiator(model)), dtype=float)
            rows = (rw.a, rw.x0, rw.xm, rw.x1, rw.s0, rw.s1, rw.b_act, c_unit)
            self._coeffs = ReplayCoeffs(*(np.ascontiguousarray(x, dtype=float)
                                          for r in rows for x in (r.real, r.imag)))
            self._rw = rw
            self._model = model
        self._J0 = sim.J
        self._start = sim.sample

    def pressure(self, block) -> np.ndarray:
        """p [Pa] at the block's samples."""
        n = len(block.t)
        if not n:
            return np.zeros(0)
        if not _COMPILED.is_set():
            return self._kappa @ modal_velocities(self._model, self._J0, block, self._start)
        reset = np.zeros(n, dtype=np.bool_)
        for d in block.divergences:
            if 0 <= d - self._start < n:
                reset[d - self._start] = True
        F, G, M, w = (np.ascontiguousarray(x, dtype=float)
                      for x in _block_forces(self._rw, block))
        Jr = np.ascontiguousarray(self._J0.real)
        Ji = np.ascontiguousarray(self._J0.imag)
        out = np.empty(n)
        _REPLAY[0](Jr, Ji, self._coeffs, self._kappa, F, G, M, w, reset, out)
        return out


def run_pressures(model, run, start: int = 0, chunk: int = CHUNK) -> np.ndarray:
    """Equivalent pressure of every state component [Pa], shape (C, n - start), for a run
    from rest (``simulate`` / :func:`squeal_ros.runs.pipeline.simulate_route` output)
    from sample ``start`` on.

    The modal histories are replayed chunk by chunk (memory O(C · chunk) beyond the
    kept part).  A run whose rolling speed changed (creep_curve on a route) has the
    same modes, so the model's state space holds throughout.
    """
    import dataclasses
    from .iteration import hold_forces
    kappa = component_pressure_factors(model, radiator(model))
    rw = replay_weights(model)
    n = len(run.t)
    out = np.empty((len(kappa), max(0, n - start)))
    J = np.zeros(len(kappa), complex)
    fb = run.feedback_force if run.feedback_force is not None else np.zeros(n)
    forces = hold_forces(run)     # once for the run: a chunk cut from it has no record
    for k0 in range(0, n, chunk):
        k1 = min(n, k0 + chunk)
        part = dataclasses.replace(
            run, t=run.t[k0:k1], velocity=run.velocity[k0:k1],
            friction_force=run.friction_force[k0:k1],
            observer_velocity=run.observer_velocity[:, k0:k1],
            divergences=[d for d in run.divergences if k0 <= d < k1], stopped=False,
            feedback_force=fb[k0:k1], state=None, hold_record=None)
        part_forces = None if forces is None else (forces[0][k0:k1], forces[1][k0:k1])
        if k1 > start:
            q = modal_velocities(model, J, part, k0, part_forces)
            lo = max(start, k0)
            out[:, lo - start:k1 - start] = kappa[:, None] * q[:, lo - k0:]
        J = _advance_state(rw, J, part, k0, part_forces)
    return out


def _advance_state(rw: ReplayWeights, J0: np.ndarray, block, start_sample: int,
                   forces=None) -> np.ndarray:
    """The state after ``block``: the iteration's own (``block.state``) when the block
    carries it, else replayed from J0 through its divergence resets in closed form,
    J_n = a^m J_s + Σ_k a^{m-1-k} drive_k over the m samples after the last reset s
    (drive_k: the scheme's forcing of step k, :class:`ReplayWeights`; ``forces`` as in
    :func:`_block_forces`)."""
    if getattr(block, 'state', None) is not None:
        return np.array(block.state, dtype=complex)
    n = len(block.t)
    if n == 0:
        return J0
    rel = [d - start_sample for d in block.divergences if 0 <= d - start_sample < n]
    s0 = max(rel) if rel else 0
    J = np.zeros_like(J0) if rel else np.asarray(J0, dtype=complex)
    F, G, M, w = (x[s0:] for x in _block_forces(rw, block, forces))
    m = len(F)
    # a^(m-1-k) as exp(k ln a): 30x faster than complex ** (phase error ~ m · 1e-16);
    # a = 0 (a mode damped to nothing within one step) keeps only k = m-1
    a = np.asarray(rw.a, complex)
    with np.errstate(divide='ignore'):
        P = np.exp(np.log(a)[:, None] * np.arange(m - 1, -1, -1)[None, :])
    P[a == 0, -1] = 1.0
    out = rw.a ** m * J
    has = np.isfinite(M)
    if has.any():       # steady steps of quadratic_hold
        out = out + rw.x0 * (P @ np.where(has, F, 0.0)) + rw.xm * (P @ np.where(has, M, 0.0)) \
            + rw.x1 * (P @ np.where(has, G, 0.0))
        F, G = np.where(has, 0.0, F), np.where(has, 0.0, G)
    out = out + rw.s0 * (P @ F)
    if rw.hold:
        out = out + rw.s1 * (P @ G)
    if block.feedback_force is not None:
        out = out + rw.b_act * (P @ w)
    return out


class SoundSink:
    """Per-mode pressures of a streamed run (a sink of ``stream_run``), last ``keep`` samples.

    :meth:`window` returns the (C, n) pressures of the last n samples for the
    levels of the final window, :meth:`pressure` the summed p of one block (for a
    WAV of the sound pressure; needs ``every_block``).

    With ``every_block`` (default) each block is replayed as it comes (as
    :func:`run_pressures` does).  Without it the sink only keeps the most recent
    blocks that cover ``keep`` samples, with the modal state before the first of
    them, and replays those when :meth:`window` is asked: the sound levels of a
    30 s run then cost 0.03 s instead of 1.3 s, and a run that stopped early
    (``divergence_policy: stop``, Ctrl-C) still has its last ``keep`` samples.
    """

    def __init__(self, model, keep: int, every_block: bool = True):
        self.model = model
        self.rw = replay_weights(model)
        self.kappa = component_pressure_factors(model, radiator(model))
        self.J = np.zeros(len(self.kappa), complex)
        self.start = 0
        self.keep = int(keep)
        self.every_block = every_block
        self._ring = np.zeros((len(self.kappa), 0))
        self._last = None
        self._recent: list[tuple[np.ndarray, int, Any]] = []   # (J before, start, block)

    def append(self, block) -> None:
        n = len(block.t)
        if not n:
            return
        if self.every_block:
            p = self.kappa[:, None] * modal_velocities(self.model, self.J, block, self.start)
            self._last = (self.start, p.sum(axis=0))
            self._ring = np.concatenate([self._ring, p], axis=1)[:, -self.keep:]
        else:
            self._recent.append((self.J, self.start, block))
            while sum(len(b.t) for _, _, b in self._recent[1:]) >= self.keep:
                self._recent.pop(0)
        self.J = _advance_state(self.rw, self.J, block, self.start)
        self.start += n

    def pressure(self, block) -> np.ndarray:
        """Summed p [Pa] of the block just appended (call after :meth:`append`)."""
        if not self.every_block:
            raise RuntimeError('SoundSink(every_block=False) keeps no pressure per block')
        return self._last[1] if self._last is not None else np.zeros(0)

    def window(self, n: int) -> np.ndarray | None:
        """Per-component pressures [Pa] of the last ``n`` samples (n <= keep); None when
        fewer than ``n`` samples were simulated."""
        n = int(n)
        if n > self.start:
            return None
        if not self.every_block and self._recent:
            parts = [self.kappa[:, None] * modal_velocities(self.model, J0, blk, k0)
                     for J0, k0, blk in self._recent]
            self._ring = np.concatenate(parts, axis=1)[:, -self.keep:]
        return self._ring[:, -n:] if n > 0 else self._ring[:, :0]
