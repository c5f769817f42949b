"""A decaying tone is no squeal: the ring-down of a stable mode is judged against the
mode's own decay from the stability analysis (1 dB without one), in memory, streamed and
in the spectrum detector."""
import json
import math

import numpy as np
import pytest

from squeal_ros import analysis as A
from squeal_ros.analysis.stream import StreamAnalyzer

from helpers import config, run_cli

RING_DOWN = ('--params-file', config('fig8b.yaml'), '-p', 'friction.gamma:=2000.0')


def test_the_ring_down_of_a_stable_mode_is_no_squeal(capsys):
    """gamma 2000 N s/m: mode (3,1) decays at -75 1/s (squeal stability); its loud,
    tonal ring-down was called squeal."""
    code, out, _ = run_cli(capsys, 'stability', *RING_DOWN, '--json')
    rates = [m['growth_rate_per_s'] for m in json.loads(out)['modes']]
    assert code == 0 and max(rates) < 0                  # every mode stable
    code, out, _ = run_cli(capsys, 'simulate', *RING_DOWN, '--duration', '0.05', '--json')
    s = json.loads(out)
    assert code == 0
    assert s['level_db'] > 40 and s['prominence_db'] > 10     # loud and tonal ...
    assert s['squeal'] is False and s['status'] == 'quiet'    # ... and decaying
    assert s['decaying'] is True
    # 8.69 |delta| T/2 dB between the halves of the 25 ms final window, delta = -75 1/s
    assert s['tone_change_db'] == pytest.approx(-8.686 * 75.2 * 0.0125, rel=0.1)
    assert 'decays' in s['status_reason']


def test_a_limit_cycle_still_squeals_and_holds_its_level(capsys):
    code, out, _ = run_cli(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                           '--duration', '0.2', '--json')
    s = json.loads(out)
    assert code == 0 and s['status'] == 'squeal' and s['decaying'] is False
    assert abs(s['tone_change_db']) < 0.5


def test_a_slow_ring_down_is_judged_against_the_mode_s_own_decay_rate(capsys):
    """Mode (3,1) just above its critical loss factor (0.01592 for fig8b): it decays at
    about -1.4 1/s, by only 0.6 dB over the 0.1 s final window - less than the fixed
    1 dB - but by its own ring-down, which the stability analysis predicts: no squeal."""
    args = ('--params-file', config('fig8b.yaml'),
            '-p', 'modes.loss_factor:=[0.07, 0.07, 0.07, 0.01595, 0.02]')
    code, out, _ = run_cli(capsys, 'stability', *args, '--json')
    rate = json.loads(out)['modes'][3]['growth_rate_per_s']
    assert code == 0 and -3.0 < rate < 0
    code, out, _ = run_cli(capsys, 'simulate', *args, '--duration', '0.3', '--json')
    s = json.loads(out)
    assert code == 0 and s['level_db'] > 40 and s['prominence_db'] > 10
    assert -A.MAX_DECAY_DB < s['tone_change_db'] < 0          # within the fixed 1 dB
    assert s['ring_down_db'] == pytest.approx(4.343 * rate * 0.1, rel=0.02)
    assert s['tone_change_db'] == pytest.approx(s['ring_down_db'], abs=0.05)
    assert s['decaying'] is True and s['squeal'] is False and s['status'] == 'quiet'


def test_the_ring_down_criterion_needs_a_decaying_mode():
    assert A.decaying(-0.6, 1.0, A.ring_down_db(-1.4, 0.1))
    assert not A.decaying(-0.6, 1.0, A.ring_down_db(+480.0, 0.1))   # a growing mode
    assert not A.decaying(-0.6, 1.0)                                   # no analysis
    assert not A.decaying(-0.1, 1.0, A.ring_down_db(-1.4, 0.1))     # not half of -0.61


def _tone(delta, duration=0.5, dt=1e-5, f0=3000.0, amplitude=1e-6):
    t = np.arange(int(round(duration / dt))) * dt
    return t, amplitude * np.exp(delta * t) * np.sin(2 * np.pi * f0 * t)


@pytest.mark.parametrize('delta, squeal', [(-20.0, False), (0.0, True), (5.0, True)])
def test_in_memory_and_streamed_verdicts_judge_a_decaying_tone(delta, squeal):
    t, v = _tone(delta)
    whole = A.analyze_run(t, v)
    assert whole.squeal is squeal and whole.decaying is (not squeal)
    assert whole.tone_change_db == pytest.approx(8.686 * delta * 0.05, abs=0.1)
    sa = StreamAnalyzer(1e-5, head_duration=0.05)      # longer than the head: head + tail
    for k in range(0, t.size, 4096):
        sa.feed(v[k:k + 4096], np.zeros_like(v[k:k + 4096]))
    assert not sa.held_whole
    streamed = sa.verdict()
    assert streamed.squeal is squeal and streamed.decaying is (not squeal)
    assert streamed.tone_change_db == pytest.approx(whole.tone_change_db, abs=0.05)


def _detector_run(v, dt, window=0.1, hop=0.01):
    """The spectrum node's path: analyze_frame on sliding windows -> SquealDetector."""
    det = A.SquealDetector(on_hold_s=0.0, off_hold_s=0.1)     # the node's defaults
    n, h = int(round(window / dt)), int(round(hop / dt))
    on = []
    for end in range(n, v.size + 1, h):
        frame = A.analyze_frame(v[end - n:end], 1 / dt)
        on.append(det.update(end * dt, frame.prominence_db, frame.level_db,
                             frame.level_change_db))
    return on


def test_the_spectrum_detector_does_not_call_a_ring_down_squeal():
    from squeal_ros.model.iteration import Simulator
    from squeal_ros.model.system import build_model
    from squeal_ros.params.paramfile import resolve
    model = build_model(resolve([config('fig8b.yaml')], ['friction.gamma:=2000.0']))
    blk = Simulator(model).advance(int(0.3 / model.time_step))
    assert not any(_detector_run(blk.velocity, model.time_step))
    t, v = _tone(0.0, duration=0.3, dt=model.time_step)
    assert all(_detector_run(v, model.time_step))           # a steady tone: on


def test_half_change_of_a_steady_growing_and_silent_record():
    assert A.half_change_db(np.ones(100)) == 0.0
    assert A.half_change_db(np.r_[np.ones(50), np.full(50, 10.0)]) == pytest.approx(20.0)
    assert math.isnan(A.half_change_db(np.zeros(10)))
