"""Linear stability of the friction-coupled disc about the slip branch (Section 5.3).

Linearising F(v) about the steady state v = 0 (the disc at rest while the rail
slides under it at V) gives F ≈ F(0) + γ_eff v with γ_eff = dF/dv at v = 0 (γ
itself for the linear and stick/slip laws).  The constant part only shifts the
static deflection; stability is decided by

    J_{k+1} = a J_k + b γ_eff Re(c · J_k)          (discrete, the iteration itself)
    dJ/dt  = -iψ J + γ_eff Re(c · J)               (continuous, Δt → 0)

written as a real system in (Re J, Im J).  Its eigenvalues λ give, per mode,
the growth rate σ = ln|λ|/Δt (discrete) or Re λ (continuous) [1/s] and the
friction-coupled frequency [Hz].  Modes are matched to eigenvalues by
frequency.  ``../shared/paper/NOTES.md`` lists the values for Table 2.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import optimize

from .iteration import coefficients
from .model import Model, build_model


@dataclass(frozen=True)
class ModeStability:
    """Linear stability of one mode (m, n)."""

    m: int
    n: int
    frequency_hz: float
    growth_rate_per_s: float

    @property
    def unstable(self) -> bool:
        """True when small oscillations of this mode grow."""
        return self.growth_rate_per_s > 0


def effective_slope(model: Model, velocity: float = 0.0) -> float:
    """γ_eff = dF/dv [N·s/m] of the model's friction law at v = ``velocity``, V = model V."""
    return model.friction.slope(velocity, model.crabbing_speed)


def system_matrix(model: Model, slope: float | None = None, method: str = 'discrete'
                  ) -> np.ndarray:
    """Real 2N×2N matrix of the linearised iteration (discrete) or ODE (continuous)."""
    gamma = effective_slope(model) if slope is None else slope
    a, b, c, _ = coefficients(model)
    N = len(a)
    w = np.concatenate([c.real, -c.imag])            # Re(c·J) = w · [Re J; Im J]
    if method == 'discrete':
        base = np.block([[np.diag(a.real), -np.diag(a.imag)],
                         [np.diag(a.imag), np.diag(a.real)]])
        drive = np.concatenate([b.real, b.imag])
    elif method == 'continuous':
        rot = -1j * model.modes.psi
        base = np.block([[np.diag(rot.real), -np.diag(rot.imag)],
                         [np.diag(rot.imag), np.diag(rot.real)]])
        drive = np.concatenate([np.ones(N), np.zeros(N)])
    else:
        raise ValueError(f"method must be 'discrete' or 'continuous', got {method!r}")
    return base + gamma * np.outer(drive, w)


def mode_stability(model: Model, slope: float | None = None, method: str = 'discrete'
                   ) -> list[ModeStability]:
    """Per-mode frequency and growth rate of the linearised system, in the model's mode order.

    Parameters
    ----------
    model : the model (its friction law supplies γ_eff unless ``slope`` is given).
    slope : override γ_eff [N·s/m].
    method : 'discrete' (exactly what the iteration does at the model's Δt) or
        'continuous' (the Δt → 0 limit).
    """
    lam = np.linalg.eigvals(system_matrix(model, slope, method))
    dt = model.time_step
    if method == 'discrete':
        freq = np.angle(lam) / (2 * np.pi * dt)
        growth = np.log(np.abs(lam)) / dt
    else:
        freq = lam.imag / (2 * np.pi)
        growth = lam.real
    # ψ = ω(1 - iη) rotates J as e^{-iωt}: the physical roots have negative angle
    keep = freq < 0
    freq, growth = -freq[keep], growth[keep]
    free = model.modes.frequency_hz
    order_modes = np.argsort(free)
    order_roots = np.argsort(freq)
    if len(order_roots) != len(free):
        raise RuntimeError('eigenvalues do not pair with modes (a mode is overdamped)')
    out: list[ModeStability | None] = [None] * len(free)
    for i_mode, i_root in zip(order_modes, order_roots):
        out[i_mode] = ModeStability(int(model.modes.m[i_mode]), int(model.modes.n[i_mode]),
                                    float(freq[i_root]), float(growth[i_root]))
    return out  # type: ignore[return-value]


def _growth_of(mode: tuple[int, int], builder: Callable[[float], Model], x: float,
               method: str) -> float:
    model = builder(x)
    index = model.modes.labels.index(mode)
    return mode_stability(model, method=method)[index].growth_rate_per_s


def critical_value(model: Model, mode: tuple[int, int], parameter: str,
                   bracket: tuple[float, float], method: str = 'discrete') -> float:
    """Value of ``parameter`` at which ``mode`` becomes marginally stable (σ = 0).

    Parameters
    ----------
    model : base model; its params are varied.
    mode : (m, n).
    parameter : 'friction.gamma' (critical slip slope γ_c) or 'modes.loss_factor'
        (critical loss factor η_c of that mode; other modes keep theirs).
    bracket : (low, high) in which σ changes sign.

    Raises
    ------
    ValueError
        When σ has the same sign at both ends of ``bracket``.
    """
    labels = model.modes.labels
    if mode not in labels:
        raise ValueError(f'mode {mode} is not in the model')
    index = labels.index(mode)
    base = dict(model.params)

    def builder(x: float) -> Model:
        p = dict(base)
        if parameter == 'modes.loss_factor':
            eta = np.broadcast_to(np.asarray(base['modes.loss_factor'], float),
                                  (len(labels),)).copy()
            eta[index] = x
            p['modes.loss_factor'] = eta.tolist()
        elif parameter == 'friction.gamma':
            p['friction.gamma'] = x
        else:
            raise ValueError("parameter must be 'friction.gamma' or 'modes.loss_factor'")
        return build_model(p)

    lo, hi = bracket
    g_lo = _growth_of(mode, builder, lo, method)
    g_hi = _growth_of(mode, builder, hi, method)
    if np.sign(g_lo) == np.sign(g_hi):
        raise ValueError(f'growth rate of {mode} does not change sign in {bracket} '
                         f'({g_lo:.3g}, {g_hi:.3g} 1/s)')
    return float(optimize.brentq(lambda x: _growth_of(mode, builder, x, method), lo, hi,
                                 xtol=1e-12 * max(abs(lo), abs(hi), 1.0), rtol=1e-10))
