"""The one parameter schema of squeal_ros.

Every parameter that the core, the CLI and the nodes understand is declared here
once, with its type, default, unit, allowed range and description.  The ROS nodes
turn these specs into parameter descriptors; the CLI and the params-file loader
use them to validate ``--params-file`` and ``-p NAME:=VALUE`` input.  Names are
dotted (``disc.thickness``), which is how nested keys of a ROS 2 params YAML file
appear as parameter names.

Symbols follow Heckl & Abrahams (2000): a, b, d, E, ρ, ν (Section 5.1), η_mn
(Section 5.2), γ, Γ, F0, V, ΔV (eqs 5.1-5.2), Δt (Section 4).
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any
from collections.abc import Sequence


class ParameterError(ValueError):
    """A parameter value is outside its allowed range or inconsistent with others.

    ``str(err)`` is one line naming the parameter and the allowed range.
    """

    def __init__(self, name: str, reason: str):
        self.name = name
        self.reason = reason
        super().__init__(f'{name}: {reason}')


#: Allowed parameter kinds (mirroring the ROS 2 parameter types used).
BOOL, INT, DOUBLE, STRING, INT_ARRAY, DOUBLE_ARRAY = (
    'bool', 'int', 'double', 'string', 'int_array', 'double_array')


@dataclass(frozen=True)
class Spec:
    """Declaration of one parameter.

    Attributes
    ----------
    name : dotted parameter name.
    kind : one of ``bool, int, double, string, int_array, double_array``.
    default : default value (lists for arrays).
    unit : SI unit, '' when dimensionless.
    description : one sentence, shown in the ROS descriptor and the parameter reference
        (docs/parameters.md).
    low, high : inclusive bounds for numbers (each element for arrays), or None.
    low_open, high_open : make the corresponding bound exclusive.
    choices : allowed strings for ``string`` parameters.
    read_only : a change while a node runs makes no sense (nodes refuse it).
    group : 'model' (core), 'wheel', 'spectrum', 'controller' - who reads it.
    """

    name: str
    kind: str
    default: Any
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    read_only: bool = False
    group: str = 'model'

    def range_text(self) -> str:
        """Human-readable allowed range, e.g. ``(0, inf) m``."""
        if self.choices:
            return 'one of ' + ', '.join(self.choices)
        if self.kind == BOOL:
            return 'true or false'
        if self.kind == STRING:
            return 'any text'
        lo = '-inf' if self.low is None else _fmt(self.low)
        hi = 'inf' if self.high is None else _fmt(self.high)
        left = '(' if (self.low is None or self.low_open) else '['
        right = ')' if (self.high is None or self.high_open) else ']'
        text = f'{left}{lo}, {hi}{right}'
        if self.kind in (INT_ARRAY, DOUBLE_ARRAY):
            text = 'list of values in ' + text
        if self.unit:
            text += f' {self.unit}'
        return text

    def coerce(self, value: Any) -> Any:
        """Return ``value`` converted to this kind and checked against the range.

        Raises
        ------
        ParameterError
            With a one-line reason naming the parameter and the allowed range.
        """
        try:
            out = self._convert(value)
        except (TypeError, ValueError):
            kind = self.kind.replace('_', ' ')
            article = 'an' if kind[0] in 'aeiou' else 'a'
            raise ParameterError(
                self.name, f'{value!r} is not {article} {kind}; '
                f'allowed: {self.range_text()}') from None
        for x in (out if isinstance(out, list) else [out]):
            self._check_scalar(x)
        return out

    def _convert(self, value: Any) -> Any:
        if self.kind == BOOL:
            if isinstance(value, bool):
                return value
            raise TypeError
        if self.kind == INT:
            return _to_int(value)
        if self.kind == DOUBLE:
            return _to_float(value)
        if self.kind == STRING:
            if not isinstance(value, str):
                raise TypeError
            return value
        conv = _to_int if self.kind == INT_ARRAY else _to_float
        if _is_number(value):       # one number: a one-element list, as the nodes read it
            return [conv(value)]    # (nodes/ros_params.py conform)
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) \
                and not hasattr(value, '__iter__'):
            raise TypeError
        return [conv(x) for x in value]

    def _check_scalar(self, x: Any) -> None:
        if self.kind == STRING:
            if self.choices and x not in self.choices:
                raise ParameterError(
                    self.name, f'{x!r} is not allowed; allowed: {self.range_text()}')
            return
        if self.kind == BOOL:
            return
        if isinstance(x, float) and not math.isfinite(x):
            raise ParameterError(
                self.name, f'{x} is not a finite number; allowed: {self.range_text()}')
        bad = False
        if self.low is not None:
            bad |= x <= self.low if self.low_open else x < self.low
        if self.high is not None:
            bad |= x >= self.high if self.high_open else x > self.high
        if bad:
            raise ParameterError(
                self.name, f'{_fmt(x)} is out of range; allowed: {self.range_text()}')


def _fmt(x: float) -> str:
    return f'{x:g}'


def _is_number(value: Any) -> bool:
    """An int or float (numpy's too), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _to_int(value: Any) -> int:
    if isinstance(value, bool):
        raise TypeError
    if isinstance(value, float):
        if not value.is_integer():
            raise ValueError
        return int(value)
    return int(value)


def _to_float(value: Any) -> float:
    if isinstance(value, bool) or isinstance(value, str):
        raise TypeError
    return float(value)


FRICTION_LAWS = ('linear', 'stick_slip', 'coulomb', 'bowed_string', 'creep_curve', 'polach')
MODE_SOURCES = ('disc', 'table', 'fe')
NORMALISATIONS = ('paper', 'point_mobility')
DIVERGENCE_POLICIES = ('reset', 'stop')
INTEGRATION_SCHEMES = ('paper', 'linear_hold', 'quadratic_hold')   # model/schemes.py

_F0_PAPER = 0.109 * 9.81  # M_d g, Section 5.2

SPECS: tuple[Spec, ...] = (
    # --- disc geometry and material (Section 5.1) ---
    Spec('disc.outer_radius', DOUBLE, 0.038, 'm', 'Outer (free) radius a of the annular disc.',
         low=0.0, low_open=True, read_only=False),
    Spec('disc.inner_radius', DOUBLE, 0.010, 'm', 'Inner (clamped hub) radius b; must be < a.',
         low=0.0, low_open=True),
    Spec('disc.thickness', DOUBLE, 0.003, 'm', 'Disc thickness d.', low=0.0, low_open=True),
    Spec('disc.youngs_modulus', DOUBLE, 2.0e11, 'Pa', "Young's modulus E.",
         low=0.0, low_open=True),
    Spec('disc.density', DOUBLE, 8000.0, 'kg/m^3', 'Mass density rho.', low=0.0, low_open=True),
    Spec('disc.poisson_ratio', DOUBLE, 0.3, '', 'Poisson ratio nu.', low=0.0, high=0.5,
         high_open=True),
    # --- modal set (Sections 2.2, 3, 5.2) ---
    Spec('modes.source', STRING, 'disc', '',
         "Where omega_mn and g_mn come from: 'disc' computes them from the disc (Section 3, "
         "Appendix A); 'table' takes modes.frequency_hz/g_real/g_imag as given (measured "
         "Green's function, Section 2.2, or Table 1); 'fe' computes every mode below "
         "wheel.f_max of the wheel cross-section wheel.file by axisymmetric finite elements "
         "(docs/wheels.md).", choices=MODE_SOURCES),
    Spec('modes.m', INT_ARRAY, [0, 1, 2, 3, 4], '',
         'Nodal-diameter number m of each mode (same length as modes.n).', low=0, high=60),
    Spec('modes.n', INT_ARRAY, [1, 1, 1, 1, 1], '',
         'Nodal-circle number n (1 = fundamental) of each mode.', low=1, high=20),
    Spec('modes.loss_factor', DOUBLE_ARRAY, [0.07, 0.07, 0.07, 0.004, 0.02], '',
         "Modal loss factor eta_mn of each mode (the paper's name), psi_mn = 2 pi f_mn "
         '(1 - i eta_mn): eta_mn is the damping ratio, half the loss factor of structural '
         'dynamics; one value applies to all modes.', low=0.0, high=1.0, high_open=True),
    Spec('modes.normalisation', STRING, 'paper', '',
         "Scale of g_mn for modes.source 'disc': 'paper' = Table 1's scale (point-force residue "
         "times a^2, see docs/model.md); 'point_mobility' = physical point-force residue in "
         "m/(N s).",
         choices=NORMALISATIONS),
    Spec('modes.frequency_hz', DOUBLE_ARRAY, [], 'Hz',
         "Natural frequencies f_mn for modes.source 'table'.", low=0.0, low_open=True),
    Spec('modes.g_real', DOUBLE_ARRAY, [], 'm/(N s)',
         "Real part of g_mn at the contact for modes.source 'table' (empty = zeros)."),
    Spec('modes.g_imag', DOUBLE_ARRAY, [], 'm/(N s)',
         "Imaginary part of g_mn at the contact for modes.source 'table'."),
    # --- a wheel's cross-section by axisymmetric FE (modes.source 'fe', docs/wheels.md) ---
    Spec('wheel.file', STRING, '', '',
         "Wheel cross-section file (YAML: profile, support, material, contact) for "
         "modes.source 'fe', e.g. config/wheels/paper_disc.yaml."),
    Spec('wheel.m_max', INT, 8, '', "Highest nodal-diameter number m of the FE modes.",
         low=0, high=40),
    Spec('wheel.m_min', INT, 0, '',
         'Lowest nodal-diameter number m of the FE modes used in the model (the solve still '
         'covers m = 0...wheel.m_max). 2 leaves out the m = 0, 1 modes of a clamped bore, '
         'which couple with the axle and are not reliable (docs/railway.md).',
         low=0, high=40),
    Spec('wheel.f_max', DOUBLE, 6000.0, 'Hz', 'Every FE mode below this frequency is used.',
         low=0.0, low_open=True, high=1.0e5),
    Spec('wheel.loss_factor', DOUBLE, -1.0, '',
         "eta of every FE mode not listed per family below (psi = omega (1 - i eta), eta = "
         "damping ratio); -1 = not set, which modes.source 'fe' refuses (no typical value "
         "can be cited here, docs/wheels.md).", low=-1.0, high=1.0, high_open=True),
    Spec('wheel.loss_axial', DOUBLE_ARRAY, [], '',
         'eta of the axial FE modes by m: entry i for m = i (all orders); m beyond the list '
         'take wheel.loss_factor.', low=0.0, high=1.0, high_open=True),
    Spec('wheel.loss_radial', DOUBLE_ARRAY, [], '',
         'eta of the radial FE modes by m (entry i for m = i).', low=0.0, high=1.0,
         high_open=True),
    Spec('wheel.loss_circumferential', DOUBLE_ARRAY, [], '',
         'eta of the circumferential FE modes by m (entry i for m = i).', low=0.0, high=1.0,
         high_open=True),
    Spec('wheel.loss_torsional', DOUBLE_ARRAY, [], '',
         'eta of the torsional (m = 0) FE modes: entry 0.', low=0.0, high=1.0,
         high_open=True),
    # --- contact and observers (Section 2) ---
    Spec('contact.radius', DOUBLE, 0.0, 'm',
         "Radius r' of the contact point; 0 means the rim (r' = a).", low=0.0),
    Spec('contact.angle', DOUBLE, 0.0, 'rad', "Angle phi' of the contact point.",
         low=-2 * math.pi, high=2 * math.pi),
    Spec('observers.radius', DOUBLE_ARRAY, [], 'm',
         "Radii r of extra observer points (needs modes.source 'disc').", low=0.0),
    Spec('observers.angle', DOUBLE_ARRAY, [], 'rad',
         'Angles phi of the extra observer points (same length as observers.radius).',
         low=-2 * math.pi, high=2 * math.pi),
    # --- friction characteristic (Section 2.1, eqs 5.1-5.2) ---
    Spec('friction.law', STRING, 'stick_slip', '',
         'Friction characteristic F(v): linear (eq 5.1), stick_slip (eq 5.2, continuous '
         'reading), coulomb (regularised), bowed_string (McIntyre-Woodhouse hyperbolic), '
         'creep_curve (traction vs creepage with falling friction, Fig. 3c), polach (Polach '
         '2005: a wheel on a rail, contact.* and friction.polach_*).',
         choices=FRICTION_LAWS),
    Spec('friction.f0', DOUBLE, _F0_PAPER, 'N',
         'Constant force F0 of the linear and stick/slip laws, and the Coulomb force level.'),
    Spec('friction.gamma', DOUBLE, 15000.0, 'N s/m',
         'Slip-branch slope gamma of the linear and stick/slip laws (> 0 is negative damping).'),
    Spec('friction.stick_slope', DOUBLE, -100000.0, 'N s/m',
         'Stick-branch slope Gamma (stick_slip and bowed_string laws).', high=0.0,
         high_open=True),
    Spec('friction.delta_v', DOUBLE, 0.0, 'm/s',
         'Half-width Delta V of the stick band of eq 5.2; 0 = from continuity, '
         '(F0 + gamma V)/(gamma - Gamma).', low=0.0),
    Spec('friction.regularisation_speed', DOUBLE, 1.0e-6, 'm/s',
         'Velocity scale v_reg of the regularised Coulomb law F0 tanh((V - v)/v_reg).',
         low=0.0, low_open=True),
    Spec('friction.normal_load', DOUBLE, _F0_PAPER, 'N',
         'Normal load N of the bowed_string and creep_curve laws; the wheel load Q of the '
         'polach law.', low=0.0),
    Spec('friction.mu_static', DOUBLE, 0.8, '',
         'Bowed string: friction coefficient at zero sliding speed; creep curve: peak traction '
         'coefficient (saturation).', low=0.0),
    Spec('friction.mu_dynamic', DOUBLE, 0.3, '',
         'Bowed string: friction coefficient at high sliding speed; creep curve: traction '
         'coefficient at high creepage.', low=0.0),
    Spec('friction.reference_speed', DOUBLE, 20.0e-6, 'm/s',
         'Bowed string: sliding speed v0 of the hyperbolic fall '
         'mu_d + (mu_s - mu_d) v0/(v0 + |v - V|).',
         low=0.0, low_open=True),
    Spec('friction.rolling_speed', DOUBLE, 0.05, 'm/s',
         'Creep curve and polach: rolling speed U; creepage xi = (V - v)/U.', low=0.0,
         low_open=True),
    Spec('friction.saturation_creepage', DOUBLE, 2.0e-4, '',
         'Creep curve: creepage xi_sat at which traction saturates at mu_static.',
         low=0.0, low_open=True),
    Spec('friction.falling_creepage', DOUBLE, 1.0e-3, '',
         'Creep curve: creepage scale xi_f of the fall from mu_static to mu_dynamic.',
         low=0.0, low_open=True),
    # --- built-in velocity feedback (active control inside the iteration) ---
    Spec('feedback.enabled', BOOL, False, '',
         'Apply u = -K h(v_sensor(t - tau)) at the actuator point every sample (no message '
         'latency); h is the optional band-pass.'),
    Spec('feedback.gain', DOUBLE, 0.0, 'N s/m',
         'Feedback gain K (> 0 adds damping for a collocated sensor and actuator).',
         low=-1e9, high=1e9),
    Spec('feedback.delay', DOUBLE, 0.0, 's',
         'Loop delay tau (rounded to whole samples).', low=0.0, high=0.1),
    Spec('feedback.sensor_radius', DOUBLE, 0.0, 'm',
         'Radius of the velocity sensor; 0 = rim.', low=0.0),
    Spec('feedback.sensor_angle', DOUBLE, 0.0, 'rad', 'Angle of the velocity sensor.',
         low=-2 * math.pi, high=2 * math.pi),
    Spec('feedback.actuator_radius', DOUBLE, 0.0, 'm',
         'Radius of the force actuator; 0 = rim.', low=0.0),
    Spec('feedback.actuator_angle', DOUBLE, 0.0, 'rad', 'Angle of the force actuator.',
         low=-2 * math.pi, high=2 * math.pi),
    Spec('feedback.band_center', DOUBLE, 0.0, 'Hz',
         'Centre frequency of a 2nd-order band-pass on the sensor signal; 0 = no filter.',
         low=0.0),
    Spec('feedback.band_q', DOUBLE, 2.0, '', 'Quality factor Q of the band-pass.',
         low=0.05, high=1000.0),
    Spec('feedback.force_limit', DOUBLE, 0.0, 'N',
         'Actuator saturation |u| <= limit; 0 = unlimited.', low=0.0),
    # --- broadband excitation (not in the paper) ---
    Spec('excitation.noise_psd', DOUBLE, 0.0, 'N^2/Hz',
         'One-sided power spectral density S of a white force added at the contact (rail '
         'roughness, rolling noise), white up to 1/(2 Delta t): per-sample rms sqrt(S/(2 '
         'Delta t)), so the noise floor does not depend on Delta t; 0 = none, as in the paper.',
         low=0.0, high=1.0),
    Spec('excitation.noise_seed', INT, 1, '', 'Seed of the excitation noise (reproducible).',
         low=0, high=2 ** 31 - 1),
    # --- operating point and iteration (Section 4) ---
    Spec('crabbing_speed', DOUBLE, 50.0e-6, 'm/s',
         'Crabbing speed V. The laws hold for different parts of this range: stick_slip '
         'for small V (tens of um/s on the paper disc; a V where a probe run diverges is '
         'warned about), linear does not depend on V, coulomb/bowed_string/creep_curve '
         'are bounded (any V).', low=0.0, high=10.0),
    Spec('time_step', DOUBLE, 6.0e-6, 's',
         'Time step Delta t of the iteration (eqs 4.5-4.6); must resolve the highest mode '
         '(Delta t < 1/(2 f_max)).', low=0.0, low_open=True, high=1e-2, read_only=True),
    Spec('integration', STRING, 'paper', '',
         "Scheme of the iteration: 'paper' = eq 4.5 as printed (force held over the step; "
         "first order in Delta t); 'linear_hold' = exact modal integration with the force "
         "linear across the step (second order); 'quadratic_hold' = force quadratic through "
         "three samples (third order for smooth laws, second across kinks). Both holds "
         "solve for F(v_k+1) per step. See docs/accuracy.md.", choices=INTEGRATION_SCHEMES),
    Spec('velocity_limit', DOUBLE, 1.0, 'm/s',
         'Contact velocity above which the iteration counts as diverged (linear law growth).',
         low=0.0, low_open=True),
    Spec('divergence_policy', STRING, 'reset', '',
         "What follows a divergence: 'reset' restarts the disc from rest at that sample, "
         "'stop' ends the run (CLI).", choices=DIVERGENCE_POLICIES),
)

SPEC_BY_NAME: dict[str, Spec] = {s.name: s for s in SPECS}


def register(*specs: Spec) -> None:
    """Add node-specific specs (called by node modules; the names must be new)."""
    global SPECS
    for s in specs:
        old = SPEC_BY_NAME.get(s.name)
        if old is not None:
            # two nodes may share a parameter (e.g. wheel_node) if it means the same value
            same = ('kind', 'default', 'unit', 'low', 'high', 'low_open', 'high_open', 'choices')
            if any(getattr(old, a) != getattr(s, a) for a in same):
                raise ValueError(f'parameter {s.name} registered twice with different '
                                 'type, default, unit or range')
            continue
        SPEC_BY_NAME[s.name] = s
    SPECS = tuple(SPEC_BY_NAME.values())


def model_specs() -> list[Spec]:
    """The specs read by the core model (group 'model')."""
    return [s for s in SPEC_BY_NAME.values() if s.group == 'model']


def defaults(group: str | None = 'model') -> dict[str, Any]:
    """Default values, by name, of one group (all groups for None)."""
    return {s.name: (list(s.default) if isinstance(s.default, list) else s.default)
            for s in SPEC_BY_NAME.values() if group is None or s.group == group}


def validate(values: dict[str, Any], *, strict: bool = True) -> dict[str, Any]:
    """Coerce and range-check every entry of ``values``.

    Unknown names raise ParameterError when ``strict``; otherwise they are dropped.
    Cross-parameter checks (b < a, lengths, time step) happen when a model is built
    (:func:`squeal_ros.model.build_model`).
    """
    out = {}
    for name, value in values.items():
        spec = SPEC_BY_NAME.get(name)
        if spec is None:
            if strict:
                raise ParameterError(name, 'unknown parameter')
            continue
        out[name] = spec.coerce(value)
    return out
