"""Study specs of the sweep tests and ``squeal sweep`` run in this process."""
import json

from squeal_ros.cli import main

from helpers import ROOT

GRID = """axes:
  friction.gamma: {linspace: [0.0, 20000.0, 5]}
  modes.loss_factor(3,1): [0.002, 0.01, 0.02, 0.03]
compute:
  stability: {critical: [{parameter: friction.gamma, mode: [3, 1], bracket: [0.0, 50000.0]}]}
"""


def write_spec(tmp_path, text: str, name: str = 'study.yaml'):
    """A study spec over the fig8b case: ``base`` plus ``text``."""
    path = tmp_path / name
    path.write_text(f'base: [{ROOT}/config/fig8b.yaml]\n' + text)
    return path


def sweep(capsys, *args):
    """``squeal sweep ARGS --json``: (status, the JSON summary or None, stderr)."""
    code = main(['sweep', *map(str, args), '--json'])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else None), err
