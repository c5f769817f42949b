"""``squeal curving``: operating conditions -> angle of attack ψ, crabbing speed V, creepage."""
from __future__ import annotations

import json
import sys

import numpy as np

from squeal_ros.params import ParameterError

from .common import add_param_args, params_of


def add_parser(subparsers) -> None:
    """The ``curving`` subcommand and its options."""
    p = subparsers.add_parser('curving', help='operating conditions -> angle of attack, crabbing '
                       'speed V, creepage (operation.* parameters)')
    add_param_args(p)


def run(args) -> int:
    from squeal_ros.model.curving import operating_point
    from squeal_ros.model.system import build_model
    from squeal_ros.params import defaults, validate
    values = {**defaults('model'), **validate(params_of(args))}
    op = operating_point(values)
    if op is None:
        raise ParameterError('operation.mode', "is 'none' (V given directly); allowed: curve "
                             "or rig, with their operation.* inputs")
    model = build_model(values)
    out = op.to_dict()
    law = model.friction.name
    from squeal_ros.model.law_validity import law_validity_note
    note = law_validity_note(model, op.crabbing_speed)
    out['friction_law'] = law
    out['warning'] = note
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        radius = 'straight' if op.radius == float('inf') else f'{op.radius:g} m'
        print(f'{op.source}: radius {radius}, rolling speed U = {op.rolling_speed:.6g} m/s')
        print(f'  angle of attack psi = {op.angle_of_attack * 1e3:.6g} mrad '
              f'({np.degrees(op.angle_of_attack):.4g} deg)')
        print(f'  crabbing speed   V = {op.crabbing_speed:.6g} m/s')
        print(f'  lateral creepage V/U = {op.creepage:.6g}')
    if note:
        print(f'squeal: warning: {note}', file=sys.stderr)
    return 0
