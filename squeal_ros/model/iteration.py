"""Time stepping of the friction-driven disc (Section 4) with persistent state.

:class:`Simulator` advances a :class:`~squeal_ros.model.system.Model` by any number of
samples per call.  The state (the modal integrals and the sample counter)
persists, so advancing in chunks gives bit-identical results to one long run.
Crabbing speed V and an external control force u (added to the friction force
at the contact) may be given per chunk (scalar) or per sample (array).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .coupling import state_space
from .kernel import KERNELS, Feedback, Friction, Modal, Outputs, State
from .implicit import branch_factors
from .kernel_hold import HOLD_KERNELS, History, HoldModal, HoldScalars
from .schemes import hold_weights
from .types import Model


class HoldCall(NamedTuple):
    """One kernel call of a hold scheme within a block.

    ``first``, ``stop``: the block-relative samples it did; ``first_linear``: its first
    step used the linear-hold weights (from rest, after a reset or a model switch);
    ``phi_prev``: φ_{first-1}, the friction force of the sample before it;
    ``quadratic``: the call weighed F_{k-1} (``quadratic_hold``).
    """

    first: int
    stop: int
    first_linear: bool
    phi_prev: float
    quadratic: bool


@dataclass(frozen=True)
class HoldRecord:
    """What a hold scheme's block needs beyond its samples to rebuild each step's forces.

    Attributes
    ----------
    external_force : u_k [N], the held control force plus noise of each sample.
    crabbing_speed : V_k [m/s] of each sample.
    kernel_end_force : φ_{k+1} + u_k where the kernel gave it: where V_{k+1} != V_k and
        at the last step of each kernel call (other entries undefined).
    calls : the :class:`HoldCall` of each kernel call, in order.
    """

    external_force: np.ndarray
    crabbing_speed: np.ndarray
    kernel_end_force: np.ndarray
    calls: tuple[HoldCall, ...]


@dataclass
class Block:
    """Output of one :meth:`Simulator.advance` call.

    Attributes
    ----------
    t : sample times t_k = k Δt [s].
    velocity : contact velocity v(t_k) [m/s] (eq 4.6).
    friction_force : force at the contact during [t_k, t_k + Δt) [N]: F(v_k) + u_k
        (u: control force plus the excitation noise, if any).
    observer_velocity : velocity at the extra observer points, shape (P, n) [m/s].
    feedback_force : built-in feedback force at the actuator [N] (zeros when off).
    divergences : sample indices (absolute k) at which the iteration diverged.
    stopped : True when the run ended early under the 'stop' policy.
    state : the modal state J after the last sample (:attr:`Simulator.J`); None for a
        block cut out of a longer one.
    hold_record : :class:`HoldRecord` of a hold scheme's block (None for ``paper``); the
        forces :attr:`end_force` and :attr:`prev_force` are derived from it.
    """

    t: np.ndarray
    velocity: np.ndarray
    friction_force: np.ndarray
    observer_velocity: np.ndarray
    divergences: list[int]
    stopped: bool = False
    feedback_force: np.ndarray | None = None
    state: np.ndarray | None = None
    hold_record: HoldRecord | None = None

    @property
    def end_force(self) -> np.ndarray | None:
        """Hold schemes: the force at the end of step k, F(v_{k+1}; V_k) + u_k [N]
        (:func:`hold_forces`); None for ``paper``."""
        forces = hold_forces(self)
        return None if forces is None else forces[0]

    @property
    def prev_force(self) -> np.ndarray | None:
        """Hold schemes: the F(v_{k-1}) + u_k that ``quadratic_hold`` weighs [N], NaN on a
        step with the linear-hold weights (:func:`hold_forces`); None for ``paper``."""
        forces = hold_forces(self)
        return None if forces is None else forces[1]


def hold_forces(block: Block) -> tuple[np.ndarray, np.ndarray] | None:
    """(end_force, prev_force) of a hold scheme's block, rebuilt from its
    :class:`HoldRecord`; None for ``paper``.

    With ``friction_force`` and ``feedback_force`` they give the state update
    J_{k+1} = a J_k + wm F_{k-1} + w0 F_k + w1 F_{k+1} + b_act w_k
    (:mod:`squeal_ros.model.schemes`) that the sound replay repeats
    (:mod:`squeal_ros.model.sound_replay`).  Within a kernel call the end force of
    step k is the next sample's friction force, F_{k+1} - u_{k+1} + u_k (to rounding),
    unless V changed after it or it is the call's last step (then the kernel gave it).
    F_{k-1} + u_k is F_{k-1} - u_{k-1} + u_k (``quadratic_hold``), NaN on linear-hold
    steps.
    """
    rec = block.hold_record
    if rec is None:
        return None
    n = len(block.t)
    u = rec.external_force
    phi = np.asarray(block.friction_force, dtype=float) - u
    G = np.empty(n)
    M = np.full(n, np.nan)
    for a, b, first_linear, phi_prev, quadratic in rec.calls:
        if b <= a:
            continue
        G[a:b - 1] = phi[a + 1:b] + u[a:b - 1]
        changed = a + np.flatnonzero(rec.crabbing_speed[a + 1:b] != rec.crabbing_speed[a:b - 1])
        G[changed] = rec.kernel_end_force[changed]
        G[b - 1] = rec.kernel_end_force[b - 1]
        if quadratic:
            M[a + 1:b] = phi[a:b - 1] + u[a + 1:b]
            if not first_linear:
                M[a] = phi_prev + u[a]
    return G, M


def join_records(parts: list[Block]) -> HoldRecord | None:
    """One :class:`HoldRecord` of consecutive blocks' records (their calls shifted to the
    joined block's samples); None unless every block has one."""
    records = [p.hold_record for p in parts]
    if not records or any(r is None for r in records):
        return None
    calls, offset = [], 0
    for p, r in zip(parts, records, strict=True):
        calls.extend(c._replace(first=c.first + offset, stop=c.stop + offset) for c in r.calls)
        offset += len(p.t)
    return HoldRecord(*(np.concatenate([getattr(r, f) for r in records])
                        for f in ('external_force', 'crabbing_speed', 'kernel_end_force')),
                      tuple(calls))


class Simulator:
    """Stateful iteration of eqs (4.5)-(4.6).

    Parameters
    ----------
    model : the validated model; ``model.integration`` picks the scheme (eq 4.5 or a
        hold scheme of :mod:`squeal_ros.model.schemes`).
    kernel : 'fast' (numba) or 'reference' (plain Python oracle).
    """

    def __init__(self, model: Model, kernel: str = 'fast'):
        if kernel not in KERNELS:
            raise ValueError(f"kernel must be one of {sorted(KERNELS)}, got {kernel!r}")
        self._kernel_name = kernel
        self._kernel = KERNELS[kernel]
        self.sample = 0
        self.divergence_count = 0
        self._noise_rng = np.random.default_rng(model.params['excitation.noise_seed'])
        self.set_model(model, keep_state=False)

    @property
    def time(self) -> float:
        """Simulation time of the next sample [s]."""
        return self.sample * self.model.time_step

    def set_model(self, model: Model, keep_state: bool = True) -> None:
        """Switch to a new model between samples.

        With ``keep_state`` the modal state J_mn of every mode (m, n) present in
        both models is kept (new modes start at rest).  The sample counter and
        Δt stay (a Δt change is refused by the nodes).
        """
        old = getattr(self, 'model', None)
        ss = state_space(model)
        J = np.zeros(len(ss.components), complex)
        if keep_state and old is not None:
            old_J = self.J
            index = {(old.modes.labels[j], kind): i
                     for i, (j, kind) in enumerate(self.state.components)}
            for i, (j, kind) in enumerate(ss.components):
                key = (model.modes.labels[j], kind)
                if key in index:
                    J[i] = old_J[index[key]]
        self.model = model
        self.state = ss
        self._J = State(J.real.copy(), J.imag.copy())
        self._modal = Modal(*(np.ascontiguousarray(x) for x in (
            ss.a.real, ss.a.imag, ss.b_contact.real, ss.b_contact.imag,
            ss.b_actuator.real, ss.b_actuator.imag, ss.c_contact.real, ss.c_contact.imag,
            ss.c_sensor.real, ss.c_sensor.imag, ss.c_observers.real, ss.c_observers.imag)))
        if old is not None and old.params['excitation.noise_seed'] != \
                model.params['excitation.noise_seed']:
            self._noise_rng = np.random.default_rng(model.params['excitation.noise_seed'])
        self._friction = Friction(int(model.friction.law_id), model.friction.packed())
        fb = model.feedback
        old_fb = getattr(self, '_fb', None)
        ring = np.zeros((fb.delay_samples if fb else 0) + 1)
        pos = np.zeros(1, dtype=np.int64)
        if keep_state and old_fb is not None and len(old_fb.ring) == len(ring):
            ring[:] = old_fb.ring
            pos = old_fb.pos
        z = old_fb.z if keep_state and old_fb is not None else np.zeros(2)
        if fb is None:
            self._fb = Feedback(False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False, 0.0, z, ring, pos)
        else:
            band = fb.band or (1.0, 0.0, 0.0, 0.0, 0.0)
            self._fb = Feedback(True, float(fb.gain), *(float(x) for x in band),
                                bool(fb.band), float(fb.force_limit), z, ring, pos)
        self._paper = self._kernel(self._J, self._modal, self._friction, self._fb)
        self._set_scheme(model, ss)

    def _set_scheme(self, model: Model, ss) -> None:
        """Coefficients of the hold schemes; their history restarts (first step linear)."""
        self._hold = None
        if model.integration == 'paper':
            return
        idx = [j for j, _ in ss.components]
        w = hold_weights(model.integration, model.modes.psi[idx],
                         np.array([kind == 'cos' for _, kind in ss.components], float),
                         ss.c_contact, model.time_step)
        ca = ss.c_contact * ss.a
        rows = [ss.a, ss.b_actuator, ss.c_sensor, ca * ss.a, w.wm, w.w0, w.w1, w.s0, w.s1]
        coef = HoldModal(*(np.ascontiguousarray(part) for r in rows
                           for part in (r.real, r.imag)),
                         self._modal.c_observers_re, self._modal.c_observers_im)
        law, packed = model.friction.law_id, model.friction.packed()
        bm, b0, b1, s0, s1 = w.beta
        r_slip, r_stick = branch_factors(law, packed, b1)
        r_slip_first, r_stick_first = branch_factors(law, packed, s1)
        g1, g1f, g0, gm, g0f, gw = (np.sum(ca * x).real
                                    for x in (w.w1, w.s1, w.w0, w.wm, w.s0, ss.b_actuator))
        sums = HoldScalars(**{k: float(x) for k, x in dict(
            beta_m=bm, beta_0=b0, beta_1=b1, sigma_0=s0, sigma_1=s1,
            beta_w=np.sum(ss.c_contact * ss.b_actuator).real, r_slip=r_slip, r_stick=r_stick,
            r_slip_first=r_slip_first, r_stick_first=r_stick_first,
            quadratic=1.0 if model.integration == 'quadratic_hold' else 0.0, gamma_1=g1,
            gamma_1_first=g1f, gamma_0=g0, gamma_m=gm, gamma_0_first=g0f,
            gamma_w=gw).items()})
        Jc = self._J.re + 1j * self._J.im
        self._history = History(float(np.sum(ss.c_contact * Jc).real), 0.0, 0.0, 0.0, 0.0, 0.0,
                                float(np.sum(ca * Jc).real))
        self._hold_coefficients = (coef, sums)
        self._hold = HOLD_KERNELS[self._kernel_name](self._J, coef, sums, self._friction,
                                                     self._fb)
        self._quadratic = model.integration == 'quadratic_hold'

    @property
    def J(self) -> np.ndarray:
        """Modal state J_mn = e^{-iψ_mn t} I_mn(t) (a copy)."""
        J = np.empty(len(self._J.re), complex)
        J.real = self._J.re
        J.imag = self._J.im
        return J

    def reset(self) -> None:
        """Put the disc (and the feedback loop) back at rest, keeping the sample counter."""
        self._J.re[:] = 0
        self._J.im[:] = 0
        self._fb.ring[:] = 0
        self._fb.z[:] = 0
        if self._hold is not None:
            self._history = History(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def advance(self, n: int, crabbing_speed=None, control_force=0.0) -> Block:
        """Advance ``n`` samples.

        Parameters
        ----------
        n : number of samples (≥ 0).
        crabbing_speed : V [m/s], scalar or array of length n; default the model's V.
        control_force : u [N] added to the friction force, scalar or array of length n.
        """
        n = int(n)
        if n < 0:
            raise ValueError('n must be >= 0')
        V_in = self.model.crabbing_speed if crabbing_speed is None else crabbing_speed
        V, own_V = _per_sample(V_in, n)
        u, own_u = _per_sample(control_force, n)
        psd = self.model.params['excitation.noise_psd']
        if psd > 0:   # one draw per sample, so chunking does not change the sequence
            rms = np.sqrt(psd / (2 * self.model.time_step))
            u, own_u = u + rms * self._noise_rng.standard_normal(n), True
        v = np.empty(n)
        F = np.empty(n)
        vobs = np.empty((self._modal.c_observers_re.shape[0], n))
        w = np.empty(n)
        G = np.empty(n) if self._hold is not None else None
        calls = []
        k0 = self.sample
        divergences: list[int] = []
        start = 0
        stopped = False
        while start < n:
            out = Outputs(v[start:], F[start:], w[start:], vobs[:, start:],
                          F[start:] if G is None else G[start:])
            if self._hold is None:
                done = self._paper(V[start:], u[start:], out, self.model.velocity_limit)
            else:
                first_linear = self._history.steady == 0.0
                phi_prev = self._history.phi_prev
                done, self._history = self._hold(self._history, V[start:], u[start:], out,
                                                 self.model.velocity_limit)
                if done:
                    G[start + done - 1] = self._history.phi_next + u[start + done - 1]
                calls.append(HoldCall(start, start + done, bool(first_linear), phi_prev,
                                      self._quadratic))
            start += done
            if start >= n:
                break
            divergences.append(k0 + start)
            self.divergence_count += 1
            self.reset()
            if self.model.divergence_policy == 'stop':
                stopped = True
                break
        self.sample = k0 + start
        t = np.arange(k0, k0 + start) * self.model.time_step
        record = None
        if self._hold is not None:
            # the record keeps u and V: copies when they are the caller's arrays
            record = HoldRecord(u[:start] if own_u else u[:start].copy(),
                                V[:start] if own_V else V[:start].copy(), G[:start],
                                tuple(calls))
        return Block(t, v[:start], F[:start], vobs[:, :start], divergences, stopped, w[:start],
                     self.J, hold_record=record)


def _per_sample(x, n: int) -> tuple[np.ndarray, bool]:
    """(x as a contiguous float array of length n, whether it is a new array): a scalar is
    repeated, an array of length n is used as given when it is contiguous float64."""
    if isinstance(x, (float, int)):
        out = np.empty(n)
        out.fill(x)
        return out, True
    arr = np.asarray(x, dtype=float)
    out = np.ascontiguousarray(np.broadcast_to(arr, (n,)))
    return out, not np.may_share_memory(out, x)


def simulate(model: Model, duration: float, kernel: str = 'fast', chunk: int = 1 << 16,
             progress=None) -> Block:
    """Run ``model`` from rest for ``duration`` seconds; one Block with all samples.

    ``progress(fraction)`` is called after each chunk when given.
    """
    sim = Simulator(model, kernel)
    total = int(round(duration / model.time_step))
    parts = []
    while sim.sample < total:
        blk = sim.advance(min(chunk, total - sim.sample))
        parts.append(blk)
        if progress is not None:
            progress(sim.sample / total)
        if blk.stopped:
            break
    return join_blocks(parts or [sim.advance(0)])


def join_blocks(parts: list[Block]) -> Block:
    """One Block of consecutive Blocks (samples, observers, divergences in order; the hold
    schemes' records joined, :func:`join_records`)."""
    return Block(np.concatenate([p.t for p in parts]),
                 np.concatenate([p.velocity for p in parts]),
                 np.concatenate([p.friction_force for p in parts]),
                 np.concatenate([p.observer_velocity for p in parts], axis=1),
                 [d for p in parts for d in p.divergences], parts[-1].stopped,
                 np.concatenate([p.feedback_force for p in parts]), parts[-1].state,
                 join_records(parts))
