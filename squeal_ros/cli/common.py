"""What several ``squeal`` commands share: the params options, the model they build,
the summary they print, and the law-range warning."""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np


def add_param_args(p: argparse.ArgumentParser) -> None:
    """``--params-file``, ``-p`` and ``--json`` of a command that builds a model."""
    p.add_argument('--params-file', action='append', default=[], metavar='F',
                   help='ROS 2 params YAML file (repeatable; later files win)')
    p.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                   help='override one parameter (repeatable; wins over files)')
    p.add_argument('--json', action='store_true', help='print JSON instead of a table')


def params_of(args) -> dict:
    """The model parameters of ``args.params_file`` and ``args.param``, with what the
    wheel's ``vehicle.file`` there sets in place of their own (as the wheel node applies
    it at configure)."""
    from squeal_ros.params.paramfile import resolve
    from squeal_ros.params.vehicle import vehicle_values
    values = resolve(args.params_file, args.param)
    return {**values, **vehicle_values(wheel_params_of(args))}


def wheel_params_of(args) -> dict:
    """The wheel node's own parameters (group ``wheel``: the stream's settings, the
    vehicle file) of ``args.params_file`` and ``args.param``."""
    from squeal_ros.params.paramfile import resolve
    return resolve(args.params_file, args.param, group='wheel')


def model_of(args):
    """The validated model of ``args.params_file`` and ``args.param`` (:func:`params_of`)."""
    from squeal_ros.model.system import build_model
    return build_model(params_of(args))


def block_duration(args) -> float:
    """The wheel's block duration [s] in ``args``' params (a route's hold time)."""
    return float(wheel_params_of(args)['block_duration'])


def warn(text: str) -> None:
    """One line ``squeal: TEXT`` on stderr."""
    print(f'squeal: {text}', file=sys.stderr)


def warn_law_range(model, route=None, duration: float = 0.0) -> None:
    """One warning line when operation.* (or the route's largest V within ``duration``)
    give a V the chosen law is not meant for."""
    from squeal_ros.model.law_validity import law_validity_note
    note = None
    if route is not None:
        t, V = route.peak_crabbing_speed(duration)
        note = law_validity_note(model, V)
        if note:
            note = f'the route reaches V = {V:.3g} m/s at t = {t:.3g} s: {note}'
    elif model.params['operation.mode'] != 'none':
        note = law_validity_note(model, model.crabbing_speed)
    if note:
        warn(f'warning: {note}')


def jsonable(value):
    """``json.dumps`` default for numpy scalars, arrays and tuples."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, np.ndarray)):
        return list(value)
    raise TypeError(type(value))


def print_summary(summary: dict, as_json: bool) -> None:
    """A run's verdict: JSON, or one ``key: value`` line each (route intervals listed)."""
    if as_json:
        from squeal_ros.analysis.verdict import finite_or_none
        print(json.dumps(finite_or_none(summary), indent=2, default=jsonable))
        return
    for key, value in summary.items():
        if key in ('route_squeal', 'route_blow_ups'):
            print(f'{key:>24}: ' + ('none' if not value else f'{len(value)} interval(s)'))
            for iv in value:
                print(_interval_line(iv))
            continue
        if isinstance(value, float):
            value = f'{value:.6g}'
        elif value is None:
            value = 'none'
        elif isinstance(value, dict):
            value = ', '.join(f'{k} {v:.6g}' if isinstance(v, float) else f'{k} {v}'
                              for k, v in value.items())
        elif isinstance(value, (list, tuple)):
            value = ', '.join(f'{x:.6g}' if isinstance(x, float) else str(x) for x in value)
        print(f'{key:>24}: {value}')


def _interval_line(iv: dict) -> str:
    if 'min_radius_m' in iv:          # a track route
        radius = 'straight' if math.isinf(iv['min_radius_m']) else \
            f'R >= {iv["min_radius_m"]:.4g} m'
        where = (f'at {iv["start_position_m"]:.4g}-{iv["end_position_m"]:.4g} m, '
                 f'{radius}, ')
    else:                               # the rig
        where = f'psi <= {iv["max_angle_of_attack_rad"] * 1e3:.4g} mrad, '
    head = (f'{"":>26}{iv["start_s"]:.3f}-{iv["end_s"]:.3f} s {where}'
            f'V <= {iv["max_crabbing_speed_m_per_s"]:.3g} m/s: ')
    if iv.get('divergences'):
        return head + f'{iv["divergences"]} divergence(s), a blow-up: no squeal'
    mode = '({},{})'.format(*map(int, iv['mode'])) if iv['mode'] else 'no mode'
    return head + f'{mode} {iv["frequency_hz"]:.1f} Hz, {iv["level_db"]:.1f} dB'

