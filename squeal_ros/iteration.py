"""Time stepping of the friction-driven disc (Section 4) with persistent state.

:class:`Simulator` advances a :class:`~squeal_ros.model.Model` by any number of
samples per call.  The state (the modal integrals and the sample counter)
persists, so advancing in chunks gives bit-identical results to one long run.
Crabbing speed V and an external control force u (added to the friction force
at the contact) may be given per chunk (scalar) or per sample (array).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernel import KERNELS
from .model import Model


@dataclass
class Block:
    """Output of one :meth:`Simulator.advance` call.

    Attributes
    ----------
    t : sample times t_k = k Δt [s].
    velocity : contact velocity v(t_k) [m/s] (eq 4.6).
    friction_force : force at the contact during [t_k, t_k + Δt) [N]: F(v_k) + u_k.
    observer_velocity : velocity at the extra observer points, shape (P, n) [m/s].
    divergences : sample indices (absolute k) at which the iteration diverged.
    stopped : True when the run ended early under the 'stop' policy.
    """

    t: np.ndarray
    velocity: np.ndarray
    friction_force: np.ndarray
    observer_velocity: np.ndarray
    divergences: list[int]
    stopped: bool = False


def coefficients(model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(a, b, c, c_obs) of the recurrence (see :mod:`squeal_ros.kernel`).

    a = e^{-iψΔt}, b = (1 - e^{-iψΔt})/(iψ) from eq 4.5; c = -iψ g from eq 4.6.
    """
    psi = model.modes.psi
    dt = model.time_step
    a = np.exp(-1j * psi * dt)
    b = (1 - a) / (1j * psi)
    c = -1j * psi * model.modes.g
    c_obs = np.ascontiguousarray(-1j * psi[None, :] * model.modes.g_observers)
    return a, b, c, c_obs


class Simulator:
    """Stateful iteration of eqs (4.5)-(4.6).

    Parameters
    ----------
    model : the validated model.
    kernel : 'fast' (numba) or 'reference' (plain Python oracle).
    """

    def __init__(self, model: Model, kernel: str = 'fast'):
        if kernel not in KERNELS:
            raise ValueError(f"kernel must be one of {sorted(KERNELS)}, got {kernel!r}")
        self._kernel = KERNELS[kernel]
        self.sample = 0
        self.divergence_count = 0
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
        J = np.zeros(len(model.modes), complex)
        if keep_state and old is not None:
            old_J = self.J
            index = {mn: i for i, mn in enumerate(old.modes.labels)}
            for i, mn in enumerate(model.modes.labels):
                if mn in index:
                    J[i] = old_J[index[mn]]
        self.model = model
        self._Jr, self._Ji = J.real.copy(), J.imag.copy()
        a, b, c, c_obs = coefficients(model)
        self._coeffs = tuple(np.ascontiguousarray(x) for x in (
            a.real, a.imag, b.real, b.imag, c.real, c.imag, c_obs.real, c_obs.imag))
        self._c = c
        self._law_id = model.friction.law_id
        self._p = model.friction.packed()

    @property
    def J(self) -> np.ndarray:
        """Modal state J_mn = e^{-iψ_mn t} I_mn(t) (a copy)."""
        return self._Jr + 1j * self._Ji

    def reset(self) -> None:
        """Put the disc back at rest (J = 0), keeping the sample counter."""
        self._Jr[:] = 0
        self._Ji[:] = 0

    def modal_velocity(self) -> np.ndarray:
        """Per-mode contribution Re(c_mn J_mn) to the current contact velocity [m/s]."""
        return (self._c * self.J).real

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
        V = np.broadcast_to(np.asarray(self.model.crabbing_speed if crabbing_speed is None
                                       else crabbing_speed, dtype=float), (n,))
        u = np.broadcast_to(np.asarray(control_force, dtype=float), (n,))
        V = np.ascontiguousarray(V)
        u = np.ascontiguousarray(u)
        v = np.empty(n)
        F = np.empty(n)
        vobs = np.empty((self._coeffs[6].shape[0], n))
        k0 = self.sample
        divergences: list[int] = []
        start = 0
        stopped = False
        while start < n:
            done = self._kernel(self._Jr, self._Ji, *self._coeffs, self._law_id, self._p,
                                V[start:], u[start:], v[start:], F[start:], vobs[:, start:],
                                self.model.velocity_limit)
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
        t = (k0 + np.arange(start)) * self.model.time_step
        return Block(t, v[:start], F[:start], vobs[:, :start], divergences, stopped)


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
    if not parts:
        return Block(np.empty(0), np.empty(0), np.empty(0),
                     np.empty((len(model.modes.g_observers), 0)), [])
    return Block(np.concatenate([p.t for p in parts]),
                 np.concatenate([p.velocity for p in parts]),
                 np.concatenate([p.friction_force for p in parts]),
                 np.concatenate([p.observer_velocity for p in parts], axis=1),
                 [d for p in parts for d in p.divergences], parts[-1].stopped)
