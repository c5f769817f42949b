"""A vehicle file: the wheel, its load, the bogie, the friction set, the receiver.

One YAML file describes what ``squeal assess`` (and a node, through
:func:`vehicle_params`) needs to put a wheel of a real vehicle in a curve::

    vehicle:
      name: tram example
      note: example inputs, not measurements
      wheel:
        file: ../wheels/tram_680.yaml   # relative to this file
        load: 40kN                          # wheel load Q (friction.normal_load)
        rolling_radius: 0.33m               # optional when the wheel file gives it
        transverse_radius: 0                # profile radius; 0 = straight, < 0 concave
        axle: leading                       # leading | trailing   (default leading)
        side: inner                         # inner | outer        (default inner)
      rail: {head_radius: 300mm}
      bogie: {type: rigid, wheelbase: 1.8m, position: trailing_radial, half_gauge: 0.75m}
      friction:
        set: dry                            # dry | wet | one of `sets`
        sets: {}                            # own sets: {name: {mu0, A, B, k_A, k_S, source}}
      contact: {kalker_c11: ..., kalker_c22: ...}
      receiver: {distance: 7.5m}
      parameters: {time_step: 2.0e-5}       # any further flat parameters

Quantities are numbers in SI units or text with a unit (:mod:`squeal_ros.params.units`).
The wheel file is either a params file (``/**: ros__parameters:``, e.g. a modes.source
'table' modal set, whose parameters are applied first) or a wheel cross-section file
of the FE wheel (``wheel: {profile, contact: {radius, z}, …}``; it becomes ``modes.source: fe`` and
``wheel.file``, with the rolling radius from ``contact.radius``).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import Any

import yaml

from .friction_sets import FRICTION_SETS, SET_KEYS, friction_set, set_params
from .paramfile import _Loader, load_params_file, yaml_reason
from .schema import ParameterError, defaults, validate
from .units import parse_quantity

SIDES = {'inner': 'inner', 'outer': 'outer'}
AXLES = ('leading', 'trailing')
#: numerical settings of a vehicle (a file's ``parameters`` may change them): the linear
#: hold, because the paper's explicit scheme is unstable on the law's steep Kalker slope
#: at small creepage (about -1e6 N s/m: a tram at R = 310 m "grew" at +2278 1/s with it,
#: and decays at -2.3 1/s with linear_hold); a velocity limit far above the crabbing
#: speeds of a curve (V = U sin psi, about 1.2 m/s at 60 km/h and R = 25 m)
VEHICLE_DEFAULTS = {'integration': 'linear_hold', 'velocity_limit': 20.0}
_TOP = ('name', 'note', 'wheel', 'rail', 'bogie', 'friction', 'contact', 'receiver',
        'parameters')


@dataclass(frozen=True)
class Vehicle:
    """A vehicle file, read and checked (:func:`load_vehicle`)."""

    path: str
    name: str
    note: str
    params: dict[str, Any]          #: flat parameters without operating conditions
    friction_set: str
    friction_sets: dict[str, dict[str, Any]] = field(default_factory=dict)
    axle: str = 'leading'
    side: str = 'inner'
    own: tuple[str, ...] = ()       #: the parameters the file sets (the rest are defaults)

    def at(self, radius: float, speed: float, **overrides) -> dict[str, Any]:
        """The flat parameters in a curve of ``radius`` [m] (inf: straight) at ``speed`` [m/s].

        On straight track there is no crabbing and no longitudinal creepage (V = 0,
        s_x = 0, U = ``speed``), given directly (``operation.mode`` none).
        """
        out = dict(self.params)
        if math.isinf(radius):
            out.update({'operation.mode': 'none', 'crabbing_speed': 0.0,
                        'friction.rolling_speed': speed, 'friction.longitudinal_creepage': 0.0,
                        'operation.speed': speed})
        else:
            out.update({'operation.mode': 'curve', 'operation.curve_radius': radius,
                        'operation.speed': speed})
        out.update(overrides)
        return validate(out)

    def with_params(self, extra: dict[str, Any], where: str) -> Vehicle:
        """This vehicle with the flat parameters ``extra`` applied (checked; ``where``
        names their origin in a refusal)."""
        try:
            checked = validate({**self.params, **extra})
        except ParameterError as err:
            raise ParameterError(where, f'{err.name}: {err.reason}') from None
        return replace(self, params=checked)

    def with_friction(self, name: str) -> dict[str, Any]:
        """The ``friction.polach_*`` parameters of the set ``name``."""
        return set_params(friction_set(name, self.friction_sets))

    def flange_note(self, radius: float) -> str | None:
        """One line when the chosen wheel runs in flange contact, else None."""
        if self.axle == 'leading' and self.side == 'outer' and math.isfinite(radius) \
                and self.params.get('operation.bogie') in ('rigid', 'independent'):
            return ('the leading outer wheel of an unsteered bogie in a curve runs in flange '
                    'contact: its contact angle is large and the tread Hertz contact and '
                    'creep law do not hold there (allowed: side inner, or axle trailing)')
        return None


def _section(doc: dict, key: str, where: str) -> dict:
    value = doc.get(key, {})
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ParameterError(where, f'{key}: is not a mapping; allowed: {key}: {{...}}')
    return value


def _wheel_file(path: str, where: str) -> dict[str, Any]:
    """Flat parameters from the wheel file (a params overlay or an FE cross-section)."""
    try:
        with open(path, encoding='utf-8') as fh:
            doc = yaml.load(fh, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except OSError as err:
        raise ParameterError(where, f'cannot read the wheel file {path}: {err.strerror}') \
            from None
    except UnicodeDecodeError:
        raise ParameterError(where, f'the wheel file {path} is not UTF-8 text') from None
    except yaml.YAMLError as err:
        raise ParameterError(where, f'{path} is not valid YAML: {yaml_reason(err)}') from None
    if isinstance(doc, dict) and any(isinstance(v, dict) and 'ros__parameters' in v
                                     for v in doc.values()):
        return load_params_file(path)
    section = doc.get('wheel') if isinstance(doc, dict) else None
    if isinstance(section, dict) and isinstance(section.get('contact'), dict):
        contact = section['contact']
        out: dict[str, Any] = {'modes.source': 'fe', 'wheel.file': os.path.abspath(path),
                               'modes.normalisation': 'point_mobility'}
        if 'radius' in contact:
            out['contact.rolling_radius'] = parse_quantity(contact['radius'], 'length',
                                                           f'{path}: contact.radius',
                                                           bare_si=True)
        return out
    raise ParameterError(where, f'{path} is neither a params file (/**: ros__parameters:) '
                         'nor a wheel cross-section (wheel: {profile, contact: {radius, z}, ...})')


def _axle_side(wheel: dict, where: str) -> tuple[str, str]:
    """The checked ``wheel.axle`` and ``wheel.side`` of a vehicle file."""
    axle = wheel.get('axle', 'leading')
    side = wheel.get('side', 'inner')
    if axle not in AXLES:
        raise ParameterError(where, f'wheel.axle {axle!r}; allowed: ' + ', '.join(AXLES))
    if side not in SIDES:
        raise ParameterError(where, f'wheel.side {side!r}; allowed: inner, outer')
    return axle, side


def _own_sets(own: Any, where: str) -> dict:
    """The vehicle file's own ``friction.sets``, each with every coefficient and a source."""
    if not isinstance(own, dict):
        raise ParameterError(where, 'friction.sets is not a mapping; allowed: {name: {mu0, A, '
                             'B, k_A, k_S, source}}')
    for name, fset in own.items():
        missing = [k for k in (*SET_KEYS, 'source') if not isinstance(fset, dict) or k not in fset]
        if missing:
            raise ParameterError(where, f'friction.sets.{name} lacks {missing[0]}; allowed: '
                                 'mu0, A, B, k_A, k_S and source (where the values come from)')
    return own


def load_vehicle(path: str) -> Vehicle:
    """Read and check a vehicle file.

    Raises
    ------
    ParameterError
        One line naming the file, the entry and what is allowed.
    """
    where = str(path)
    try:
        with open(path, encoding='utf-8') as fh:
            doc = yaml.load(fh, Loader=_Loader)  # noqa: S506
    except OSError as err:
        raise ParameterError(where, f'cannot read: {err.strerror}') from None
    except UnicodeDecodeError:
        raise ParameterError(where, 'is not UTF-8 text') from None
    except yaml.YAMLError as err:
        raise ParameterError(where, f'is not valid YAML: {yaml_reason(err)}') from None
    if not isinstance(doc, dict) or not isinstance(doc.get('vehicle'), dict):
        raise ParameterError(where, 'has no top-level vehicle: mapping')
    doc = doc['vehicle']
    unknown = sorted(set(doc) - set(_TOP))
    if unknown:
        raise ParameterError(where, f'unknown entry vehicle.{unknown[0]}; allowed: '
                             + ', '.join(_TOP))
    base = os.path.dirname(os.path.abspath(path))
    wheel = _section(doc, 'wheel', where)
    rail = _section(doc, 'rail', where)
    bogie = _section(doc, 'bogie', where)
    fric = _section(doc, 'friction', where)
    contact = _section(doc, 'contact', where)
    receiver = _section(doc, 'receiver', where)

    def need(section: dict, key: str, name: str):
        if key not in section:
            raise ParameterError(where, f'{name} is missing; allowed: see docs/railway.md')
        return section[key]

    def length(section, key, name, **kw):
        return parse_quantity(need(section, key, name), 'length', f'{where}: {name}',
                              bare_si=True, **kw)

    params: dict[str, Any] = dict(VEHICLE_DEFAULTS)
    if 'file' in wheel:
        params.update(_wheel_file(os.path.join(base, str(wheel['file'])), f'{where}: wheel.file'))
    else:
        raise ParameterError(where, 'wheel.file is missing; allowed: the wheel file, relative '
                             'to the vehicle file')
    params['friction.law'] = 'polach'
    params['friction.normal_load'] = parse_quantity(need(wheel, 'load', 'wheel.load'), 'force',
                                                    f'{where}: wheel.load', bare_si=True)
    if 'rolling_radius' in wheel:
        params['contact.rolling_radius'] = length(wheel, 'rolling_radius', 'wheel.rolling_radius')
    params['contact.wheel_transverse_radius'] = length(wheel, 'transverse_radius',
                                                       'wheel.transverse_radius')
    params['contact.rail_head_radius'] = length(rail, 'head_radius', 'rail.head_radius')
    axle, side = _axle_side(wheel, where)
    params['operation.axle'], params['operation.wheel'] = axle, SIDES[side]
    params['operation.bogie'] = need(bogie, 'type', 'bogie.type')
    params['operation.wheelbase'] = length(bogie, 'wheelbase', 'bogie.wheelbase')
    params['operation.half_gauge'] = length(bogie, 'half_gauge', 'bogie.half_gauge')
    if 'position' in bogie:
        params['operation.position'] = bogie['position']
    for key in ('kalker_c11', 'kalker_c22'):
        params[f'contact.{key}'] = need(contact, key, f'contact.{key}')
    if 'distance' in receiver:
        params['radiation.distance'] = length(receiver, 'distance', 'receiver.distance')
    own = _own_sets(fric.get('sets') or {}, where)
    set_name = str(need(fric, 'set', 'friction.set'))
    params.update(set_params(friction_set(set_name, own)))
    extra = _section(doc, 'parameters', where)
    params.update(extra)
    try:
        checked = validate(params)
    except ParameterError as err:
        raise ParameterError(err.name, f'{err.reason} (in {where})') from None
    return Vehicle(os.path.abspath(path), str(doc.get('name', os.path.basename(path))),
                   str(doc.get('note', '')), {**defaults('model'), **checked}, set_name,
                   {**FRICTION_SETS, **own}, axle, side, tuple(checked))


def vehicle_params(path: str, *, radius: float | None = None, speed: float | None = None
                   ) -> dict[str, Any]:
    """The flat parameter dict (``friction.*``, ``contact.*``, ``operation.*``, …) of a
    vehicle file, in a curve when ``radius`` and ``speed`` are given: what a node loads."""
    vehicle = load_vehicle(path)
    if radius is None or speed is None:
        return dict(vehicle.params)
    return vehicle.at(radius, speed)


def vehicle_file_params(path: str) -> dict[str, Any]:
    """Only the flat parameters the vehicle file ``path`` sets (its wheel, load, contact,
    law, bogie, receiver and ``parameters``; no defaults, no operating point): what the
    wheel node's ``vehicle.file`` applies at configure."""
    vehicle = load_vehicle(path)
    return {k: vehicle.params[k] for k in vehicle.own}


def vehicle_values(values: dict[str, Any]) -> dict[str, Any]:
    """The parameters the ``vehicle.file`` of ``values`` sets ({} when it is '').

    Raises
    ------
    ParameterError
        Naming ``vehicle.file`` and the bad entry of the file (one line).
    """
    path = values.get('vehicle.file', '')
    if not path:
        return {}
    try:
        return vehicle_file_params(path)
    except ParameterError as err:
        raise ParameterError('vehicle.file', f'{err.name}: {err.reason}') from None
