"""``squeal demo`` as a user runs it, for every controller strategy: the squeal is
suppressed while control is on and returns when it is switched off (levels from
``--json``).  ``make run``'s own demo is checked against the README in
test_docs_examples.py."""
import json
import subprocess

import pytest

from helpers import ROOT
from processes import PY, squeal_env


def demo_levels(strategy, duration, on, off):
    """``squeal demo --json`` without noise: (tone level of each phase [dB], summary)."""
    res = subprocess.run([PY, '-m', 'squeal_ros.cli', 'demo', '--strategy', strategy,
                          '--duration', str(duration), '--control-on', str(on),
                          '--control-off', str(off), '--noise-psd', '0', '--json'], cwd=ROOT,
                         env=squeal_env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    out = res.stdout
    summary = json.loads(out[out.index('{'):out.rindex('}') + 1])
    return {p['phase']: p['tone_level_db'] for p in summary['phases']}, summary


@pytest.mark.parametrize('strategy', ['friction_modifier', 'crabbing_speed', 'dither'])
def test_operational_and_dither_strategies_suppress_and_release(strategy):
    lv, summary = demo_levels(strategy, duration=3.0, on=1.0, off=2.0)
    assert lv['before'] > 80                               # fig8b squeals, ~91 dB
    assert lv['before'] - lv['control on'] >= 20           # suppressed by >= 20 dB
    assert lv['after'] == pytest.approx(lv['before'], abs=3)   # returns when disabled
    assert summary['simulated_s'] >= 3.0


def test_active_feedback_in_lockstep_suppresses_and_releases():
    """The wheel in lockstep with 0.15 ms blocks and the controller's velocity feedback:
    5000 round trips in 0.75 s of simulated time."""
    lv, _ = demo_levels('active', duration=0.75, on=0.25, off=0.5)
    assert lv['before'] > 80
    assert lv['before'] - lv['control on'] >= 20
    assert lv['after'] == pytest.approx(lv['before'], abs=3)
