"""Friction characteristics F(v) at the contact (Section 2.1, eqs 5.1-5.2).

F is the lateral force [N] on the disc at the contact point as a function of the
disc velocity v [m/s] there and the crabbing speed V [m/s].  Sign convention of
the paper: for v < V (the rail slides under the disc in the crabbing direction)
the force is positive.

Laws, chosen by name (``friction.law``):

``linear`` (eq 5.1)
    F = F0 + γ v.  γ > 0 is negative damping; the response grows without bound.
``stick_slip`` (eq 5.2, continuous reading of Fig. 3b)
    F = F0 + γ v            for v < V - ΔV   (slip, disc slower than the rail)
    F = Γ (v - V)           for |v - V| ≤ ΔV (stick)
    F = -F0 + γ (v - 2V)    for v > V + ΔV   (slip, opposite direction)
    antisymmetric about (V, 0); ΔV = (F0 + γ V)/(γ - Γ) makes it continuous
    (used when ``friction.delta_v`` is 0).  An explicit ΔV gives eq 5.2 as printed,
    with jumps at the band edges.
``coulomb`` (regularised, Fig. 3b dotted)
    F = F0 tanh((V - v)/v_reg).
``bowed_string`` (McIntyre & Woodhouse; hyperbolic friction curve)
    slip: F = sgn(V - v) N [μ_d + (μ_s - μ_d) v0/(v0 + |v - V|)];
    stick: F = Γ (v - V) while |Γ (v - V)| is below the slip force, which makes the
    curve single valued and continuous (the explicit iteration needs F(v)).
``creep_curve`` (Fig. 3c, falling friction beyond saturation)
    creepage ξ = (V - v)/U with rolling speed U, x = |ξ|/ξ_sat;
    μ(ξ) = μ_s x (2 - x) for x < 1 (rising creep), μ_k + (μ_s - μ_k) exp(-(|ξ| - ξ_sat)/ξ_f)
    for x ≥ 1 (falling); F = sgn(ξ) N μ(ξ).
``polach`` (Polach, Wear 258, 2005, 992-1000; a wheel on a rail: :mod:`squeal_ros.model.creep`)
    lateral creepage s_y = (V - v)/U, longitudinal creepage s_x (fixed by the curve,
    :mod:`squeal_ros.model.curving`), resultant s = √(s_x² + s_y²), slip velocity w = U s;
    μ = μ0 [(1 - A) e^(-B w) + A]  (falling friction);
    ε = G π a b c_jj s/(4 Q μ) with c_jj s = √((c11 s_x)² + (c22 s_y)²)  (Kalker's c_ij);
    F = (2 Q μ/π) [k_A ε/(1 + (k_A ε)²) + arctan(k_S ε)],  F_y = F s_y/s.

:func:`friction_force` holds every formula; it reads each law's packed coefficients
through the law's slot table (:data:`COEFF_SLOTS`, :mod:`squeal_ros.model.slots`),
and :meth:`FrictionLaw.named` packs them through the same table.  It is plain Python on purpose: the
reference iteration calls it as is and the fast kernel compiles the same function
with numba, so both use one source of truth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from squeal_ros.params import ParameterError

from .creep import polach_coefficients
from .slots import pack, slots

LINEAR, STICK_SLIP, COULOMB, BOWED_STRING, CREEP_CURVE, POLACH = 0, 1, 2, 3, 4, 5
LAW_IDS = {'linear': LINEAR, 'stick_slip': STICK_SLIP, 'coulomb': COULOMB,
           'bowed_string': BOWED_STRING, 'creep_curve': CREEP_CURVE, 'polach': POLACH}

# The named slots of each law's packed coefficients (:mod:`squeal_ros.model.slots`):
# F0 [N], γ [N s/m] (eq 5.1)
LINEAR_P = slots('LinearCoeffs', ('f0', 'gamma'))
# F0, γ, Γ [N s/m], ΔV [m/s] (eq 5.2); ΔV < 0: from continuity at the current V
STICK_SLIP_P = slots('StickSlipCoeffs', ('f0', 'gamma', 'stick_slope', 'delta_v'))
# F0 [N], v_reg [m/s]
COULOMB_P = slots('CoulombCoeffs', ('f0', 'v_reg'))
# N [N], μ_s, μ_d, v0 [m/s], Γ [N s/m]
BOWED_STRING_P = slots('BowedStringCoeffs', ('normal_load', 'mu_s', 'mu_d', 'v0', 'stick_slope'))
# N [N], U [m/s], μ_s, μ_k, ξ_sat, ξ_f
CREEP_CURVE_P = slots('CreepCurveCoeffs', ('normal_load', 'U', 'mu_s', 'mu_k', 'xi_sat', 'xi_f'))
# Q [N], U [m/s], μ0, A, B [s/m], k_A, k_S, K = G π a b/4 [N], c11, c22, s_x
POLACH_P = slots('PolachCoeffs', ('Q', 'U', 'mu0', 'A', 'B', 'k_A', 'k_S', 'K', 'c11', 'c22',
                                  's_x'))
#: the slot table of each law, by name
COEFF_SLOTS = {'linear': LINEAR_P, 'stick_slip': STICK_SLIP_P, 'coulomb': COULOMB_P,
               'bowed_string': BOWED_STRING_P, 'creep_curve': CREEP_CURVE_P,
               'polach': POLACH_P}
#: length of the packed coefficient array (the longest law's)
N_COEFFS = max(len(t) for t in COEFF_SLOTS.values())
#: the parameter each coefficient is read from (``polach``: :func:`polach_coefficients`;
#: stick_slip's ΔV: ``friction.delta_v``, its 0 meaning continuity)
COEFF_PARAMS = {
    'linear': {'f0': 'friction.f0', 'gamma': 'friction.gamma'},
    'stick_slip': {'f0': 'friction.f0', 'gamma': 'friction.gamma',
                   'stick_slope': 'friction.stick_slope', 'delta_v': 'friction.delta_v'},
    'coulomb': {'f0': 'friction.f0', 'v_reg': 'friction.regularisation_speed'},
    'bowed_string': {'normal_load': 'friction.normal_load', 'mu_s': 'friction.mu_static',
                     'mu_d': 'friction.mu_dynamic', 'v0': 'friction.reference_speed',
                     'stick_slope': 'friction.stick_slope'},
    'creep_curve': {'normal_load': 'friction.normal_load', 'U': 'friction.rolling_speed',
                    'mu_s': 'friction.mu_static', 'mu_k': 'friction.mu_dynamic',
                    'xi_sat': 'friction.saturation_creepage',
                    'xi_f': 'friction.falling_creepage'},
}
_L, _S, _C, _B, _K, _P = LINEAR_P, STICK_SLIP_P, COULOMB_P, BOWED_STRING_P, CREEP_CURVE_P, POLACH_P


def friction_force(law: int, v: float, V: float, p) -> float:
    """F(v) [N] for law id ``law``, contact velocity v, crabbing speed V, coefficients p.

    ``p`` is the packed coefficient array of :class:`FrictionLaw` (length
    :data:`N_COEFFS`), read through the law's slot table (:data:`COEFF_SLOTS`):
    linear (F0, γ); stick_slip (F0, γ, Γ, ΔV), ΔV < 0 meaning "from continuity at
    this V" so that the band stays continuous when V changes; coulomb (F0, v_reg);
    bowed_string (N, μ_s, μ_d, v0, Γ); creep_curve (N, U, μ_s, μ_k, ξ_sat, ξ_f);
    polach (Q, U, μ0, A, B, k_A, k_S, K = G π a b/4, c11, c22, s_x).
    """
    if law == LINEAR:
        return p[_L.f0] + p[_L.gamma] * v
    if law == STICK_SLIP:
        f0, gamma, stick = p[_S.f0], p[_S.gamma], p[_S.stick_slope]
        dV = p[_S.delta_v] if p[_S.delta_v] >= 0.0 else (f0 + gamma * V) / (gamma - stick)
        if v < V - dV:
            return f0 + gamma * v
        if v > V + dV:
            return -f0 + gamma * (v - 2.0 * V)
        return stick * (v - V)
    if law == COULOMB:
        return p[_C.f0] * math.tanh((V - v) / p[_C.v_reg])
    if law == BOWED_STRING:
        dv = v - V
        mu_s, mu_d, v0 = p[_B.mu_s], p[_B.mu_d], p[_B.v0]
        slip = p[_B.normal_load] * (mu_d + (mu_s - mu_d) * v0 / (v0 + abs(dv)))
        stick = p[_B.stick_slope] * dv
        if abs(stick) < slip:
            return stick
        return slip if dv < 0.0 else -slip
    if law == POLACH:
        Q, sx, A = p[_P.Q], p[_P.s_x], p[_P.A]
        q = (V - v) / p[_P.U]
        s = math.sqrt(sx * sx + q * q)
        if s == 0.0:
            return 0.0
        mu = p[_P.mu0] * ((1.0 - A) * math.exp(-p[_P.B] * p[_P.U] * s) + A)
        eps = p[_P.K] * math.sqrt((p[_P.c11] * sx) ** 2 + (p[_P.c22] * q) ** 2) / (Q * mu)
        ka = p[_P.k_A] * eps
        phi = ka / (1.0 + ka * ka) + math.atan(p[_P.k_S] * eps)
        return 2.0 * Q * mu * phi / math.pi * (q / s)
    mu_s, mu_k, xs = p[_K.mu_s], p[_K.mu_k], p[_K.xi_sat]
    xi = (V - v) / p[_K.U]
    axi = abs(xi)
    x = axi / xs
    if x < 1.0:
        mu = mu_s * x * (2.0 - x)
    else:
        mu = mu_k + (mu_s - mu_k) * math.exp(-(axi - xs) / p[_K.xi_f])
    return p[_K.normal_load] * mu if xi >= 0.0 else -p[_K.normal_load] * mu


def friction_slope(law: int, v: float, V: float, p) -> float:
    """dF/dv [N·s/m] of :func:`friction_force` at (v, V), analytic, branch by branch.

    At a kink it returns the slope of the branch :func:`friction_force` itself
    uses there.  Used by the Newton step of the implicit schemes
    (:mod:`squeal_ros.model.implicit`); plain Python like :func:`friction_force`.
    """
    if law == LINEAR:
        return p[_L.gamma]
    if law == STICK_SLIP:
        f0, gamma, stick = p[_S.f0], p[_S.gamma], p[_S.stick_slope]
        dV = p[_S.delta_v] if p[_S.delta_v] >= 0.0 else (f0 + gamma * V) / (gamma - stick)
        if v < V - dV or v > V + dV:
            return gamma
        return stick
    if law == COULOMB:
        th = math.tanh((V - v) / p[_C.v_reg])
        return -p[_C.f0] / p[_C.v_reg] * (1.0 - th * th)
    if law == BOWED_STRING:
        dv = v - V
        N, mu_s, mu_d, v0 = p[_B.normal_load], p[_B.mu_s], p[_B.mu_d], p[_B.v0]
        slip = N * (mu_d + (mu_s - mu_d) * v0 / (v0 + abs(dv)))
        if abs(p[_B.stick_slope] * dv) < slip:
            return p[_B.stick_slope]
        q = v0 + abs(dv)
        return N * (mu_s - mu_d) * v0 / (q * q)
    if law == POLACH:
        Q, U, mu0, A, B = p[_P.Q], p[_P.U], p[_P.mu0], p[_P.A], p[_P.B]
        kA, kS, K, c11, c22, sx = p[_P.k_A], p[_P.k_S], p[_P.K], p[_P.c11], p[_P.c22], p[_P.s_x]
        q = (V - v) / U
        s = math.sqrt(sx * sx + q * q)
        if s == 0.0:       # s_x = 0 at zero creepage: the linear (Kalker) slope
            return -2.0 / math.pi * (kA + kS) * K * c22 / U
        e_b = math.exp(-B * U * s)
        mu = mu0 * ((1.0 - A) * e_b + A)
        dmu = -mu0 * (1.0 - A) * B * e_b * U * q / s          # dμ/ds_y
        h = math.sqrt((c11 * sx) ** 2 + (c22 * q) ** 2)
        eps = K * h / (Q * mu)
        deps = K / Q * (c22 * c22 * q / h / mu - h * dmu / (mu * mu))
        ka = kA * eps
        ks = kS * eps
        phi = ka / (1.0 + ka * ka) + math.atan(ks)
        dphi = kA * (1.0 - ka * ka) / (1.0 + ka * ka) ** 2 + kS / (1.0 + ks * ks)
        r = q / s
        dr = sx * sx / (s * s * s)
        dF = 2.0 * Q / math.pi * (dmu * phi * r + mu * dphi * deps * r + mu * phi * dr)
        return -dF / U
    N, U, mu_s, mu_k = p[_K.normal_load], p[_K.U], p[_K.mu_s], p[_K.mu_k]
    xs, xf = p[_K.xi_sat], p[_K.xi_f]
    xi = (V - v) / U
    axi = abs(xi)
    x = axi / xs
    if x < 1.0:
        return -N * mu_s * (2.0 - 2.0 * x) / (U * xs)
    return N * (mu_s - mu_k) / (U * xf) * math.exp(-(axi - xs) / xf)


def slope_range(law: int, p) -> tuple[float, float]:
    """(min, max) of dF/dv [N·s/m] over all v and V for law id ``law`` (closed form).

    Bounds the implicit step of the hold schemes: v = v_pred + β F(v) has exactly
    one solution when 1 - β dF/dv > 0 everywhere.
    """
    if law == LINEAR:
        return p[_L.gamma], p[_L.gamma]
    if law == STICK_SLIP:
        return min(p[_S.gamma], p[_S.stick_slope]), max(p[_S.gamma], p[_S.stick_slope])
    if law == COULOMB:
        k = -p[_C.f0] / p[_C.v_reg]
        return min(0.0, k), max(0.0, k)
    if law == BOWED_STRING:
        k = p[_B.normal_load] * (p[_B.mu_s] - p[_B.mu_d]) / p[_B.v0]
        return min(0.0, k, p[_B.stick_slope]), max(0.0, k, p[_B.stick_slope])
    if law == POLACH:
        return _polach_slope_range(p)
    N, U, mu_s = p[_K.normal_load], p[_K.U], p[_K.mu_s]
    k = N * (mu_s - p[_K.mu_k]) / (U * p[_K.xi_f])
    rise = -2.0 * N * mu_s / (U * p[_K.xi_sat])
    return min(0.0, k, rise), max(0.0, k, rise)


def _polach_slope_range(p) -> tuple[float, float]:
    """(min, max) of dF/dv of ``polach`` over all creepages, sampled (no closed form).

    dF/dv depends on v and V only through s_y = (V - v)/U; it is sampled at s_y = 0
    and ±10^k for k from -9 to 1 in 20 steps a decade (a ratio of 1.12; the law's
    scales: the saturation creepage Q μ/(K c22), the fall 1/(B U)): a bound good to
    the few per cent by which a smooth peak can fall between samples, enough for the
    uniqueness check 1 - β dF/dv > 0 of the hold schemes, where β dF/dv is far from 1.
    """
    U = p[_P.U]
    q = np.concatenate([[0.0], np.geomspace(1e-9, 10.0, 201)])
    q = np.concatenate([-q[::-1], q])
    slopes = [friction_slope(POLACH, -x * U, 0.0, p) for x in q]
    return min(0.0, min(slopes)), max(0.0, max(slopes))


@dataclass(frozen=True)
class FrictionLaw:
    """A friction characteristic chosen by name, with its packed coefficients.

    ``coeffs`` are in the order of the law's slot table (:data:`COEFF_SLOTS`); build
    a law from named coefficients with :meth:`named`.
    """

    name: str
    coeffs: tuple[float, ...]

    @classmethod
    def named(cls, name: str, coeffs: dict[str, float]) -> FrictionLaw:
        """The law ``name`` with one coefficient per slot name of :data:`COEFF_SLOTS`."""
        table = COEFF_SLOTS[name]
        return cls(name, tuple(float(x) for x in pack(table, coeffs)))

    @property
    def law_id(self) -> int:
        """Integer id used by the kernels."""
        return LAW_IDS[self.name]

    @property
    def slots(self) -> Any:
        """The slot table of this law (:data:`COEFF_SLOTS`)."""
        return COEFF_SLOTS[self.name]

    def coefficient(self, slot: str) -> float:
        """The coefficient in the slot named ``slot``."""
        return self.coeffs[getattr(self.slots, slot)]

    def packed(self) -> np.ndarray:
        """Coefficients as a float64 array of length N_COEFFS, each at its named slot."""
        return pack(self.slots, dict(zip(self.slots._fields, self.coeffs, strict=True)),
                    N_COEFFS)

    def __call__(self, v, V: float) -> np.ndarray:
        """F(v) [N] for an array (or scalar) of contact velocities v [m/s]."""
        p = self.packed()
        vals = [friction_force(self.law_id, float(x), float(V), p) for x in np.ravel(v)]
        return np.reshape(np.array(vals), np.shape(v))

    def slope(self, v: float, V: float) -> float:
        """dF/dv [N·s/m] at (v, V): analytic for ``polach`` (:func:`friction_slope`), else by
        a central difference small against every scale."""
        p = self.packed()
        if self.law_id == POLACH:
            return friction_slope(POLACH, v, V, p)
        h = max(1e-12, 1e-7 * max(abs(V), abs(v), 1e-9))
        return (friction_force(self.law_id, v + h, V, p)
                - friction_force(self.law_id, v - h, V, p)) / (2 * h)

    def delta_v(self, V: float) -> float:
        """Half-width ΔV of the stick band of ``stick_slip`` at crabbing speed V [m/s]."""
        if self.name != 'stick_slip':
            raise ValueError('delta_v is defined for the stick_slip law only')
        dv = self.coefficient('delta_v')
        if dv >= 0:
            return dv
        return continuous_delta_v(self.coefficient('f0'), self.coefficient('gamma'),
                                  self.coefficient('stick_slope'), V)


def continuous_delta_v(f0: float, gamma: float, stick_slope: float, V: float) -> float:
    """ΔV = (F0 + γ V)/(γ - Γ) that makes eq 5.2 continuous at both band edges [m/s]."""
    return (f0 + gamma * V) / (gamma - stick_slope)


def law_from_params(values: dict[str, Any]) -> FrictionLaw:
    """The friction law described by the ``friction.*`` parameters and ``crabbing_speed``.

    Each coefficient comes from the parameter :data:`COEFF_PARAMS` names for its slot
    (``polach``: :func:`~squeal_ros.model.creep.polach_coefficients`).  For
    ``stick_slip`` with ``friction.delta_v`` = 0, ΔV follows from continuity at
    whatever crabbing speed is current (it follows V when V changes).
    """
    name = values['friction.law']
    if name == 'polach':
        return FrictionLaw.named(name, polach_coefficients(values))
    if name not in COEFF_PARAMS:
        raise ParameterError('friction.law',
                             f'unknown law {name!r}; allowed: ' + ', '.join(LAW_IDS))
    coeffs = {slot: values[param] for slot, param in COEFF_PARAMS[name].items()}
    if name == 'stick_slip' and coeffs['delta_v'] == 0.0:
        f0, gamma, stick = coeffs['f0'], coeffs['gamma'], coeffs['stick_slope']
        if gamma <= stick:
            raise ParameterError('friction.gamma',
                                 f'{gamma:g} N s/m must exceed friction.stick_slope for a '
                                 f'continuous stick band; allowed: ({stick:g}, inf) N s/m')
        V = values['crabbing_speed']
        if continuous_delta_v(f0, gamma, stick, V) < 0:
            raise ParameterError('friction.f0', f'F0 + gamma V must be >= 0 for the continuous '
                                 f'stick/slip law; allowed: [{-gamma * V:g}, inf) N')
        coeffs['delta_v'] = -1.0
    return FrictionLaw.named(name, coeffs)
