"""Where a run squeals: windows judged by the verdict's criterion, joined into intervals."""
from types import SimpleNamespace

import numpy as np
import pytest

from squeal_ros.analysis.timeline import SquealTimeline

DT = 1e-5


def _signal(duration=0.5, on=(0.1, 0.3), f=6000.0, amplitude=1e-4):
    t = np.arange(int(round(duration / DT))) * DT
    v = np.where((t >= on[0]) & (t < on[1]), amplitude * np.sin(2 * np.pi * f * t), 0.0)
    return t, v


def _feed(tl, v, sizes):
    k = 0
    for n in sizes:
        tl.append(SimpleNamespace(velocity=v[k:k + n]))
        k += n
    tl.append(SimpleNamespace(velocity=v[k:]))


def test_a_tone_burst_is_one_interval_where_it_sounds_whatever_the_blocks():
    _, v = _signal()
    modes = SimpleNamespace(frequency_hz=np.array([3000.0, 6010.0]), labels=[(2, 1), (3, 1)])
    one = SquealTimeline(DT, modes)
    _feed(one, v, [])
    rng = np.random.default_rng(1)
    many = SquealTimeline(DT, modes)
    _feed(many, v, rng.integers(1, 3000, size=20))
    assert [iv.as_dict() for iv in one.intervals] == [iv.as_dict() for iv in many.intervals]
    (iv,) = one.intervals
    assert iv.start_s == pytest.approx(0.1) and iv.end_s == pytest.approx(0.3)
    assert iv.windows == 4 and iv.mode == (3, 1)
    assert iv.frequency_hz == pytest.approx(6000.0, rel=2e-3)
    # 1e-4 m/s amplitude: rms 7.07e-5 m/s = 20 log10(7.07e-5 / 1e-9) = 97.0 dB
    assert iv.level_db == pytest.approx(97.0, abs=0.3)
    assert one.judged == 10


def test_quiet_or_broadband_windows_are_no_squeal_and_two_bursts_are_two_intervals():
    _, v = _signal(amplitude=1e-8)           # 37 dB: below the verdict's 40 dB
    tl = SquealTimeline(DT)
    _feed(tl, v, [])
    assert tl.intervals == []
    noise = np.random.default_rng(2).normal(0, 1e-4, v.size)   # loud but not tonal
    tl = SquealTimeline(DT)
    _feed(tl, noise, [])
    assert tl.intervals == []
    _, a = _signal(on=(0.05, 0.15))
    _, b = _signal(on=(0.3, 0.4), f=3000.0)
    tl = SquealTimeline(DT)
    _feed(tl, a + b, [777])
    assert [(round(i.start_s, 6), round(i.end_s, 6)) for i in tl.intervals] == \
        [(0.05, 0.15), (0.3, 0.4)]


def test_window_shorter_than_two_segments_is_refused():
    with pytest.raises(ValueError, match='window'):
        SquealTimeline(DT, window=0.02)


def test_the_level_screen_changes_no_verdict(monkeypatch):
    """Quiet windows skip the spectrum; tones near the 40 dB threshold, bursts at a
    segment's centre included, are judged exactly as with the full analysis."""
    import squeal_ros.analysis.timeline as tl
    t = np.arange(int(round(1.0 / DT))) * DT
    v = np.zeros_like(t)
    for start, amp in ((0.1, 1.6e-7), (0.3, 1.3e-7), (0.51, 3e-7), (0.7, 1e-4)):
        on = (t >= start) & (t < start + 0.01)          # 10 ms bursts around 40 dB
        v[on] = amp * np.sin(2 * np.pi * 6000.0 * t[on])
    v += np.where((t > 0.85) & (t < 0.95), 1.41e-7 * np.sin(2 * np.pi * 3000 * t), 0.0)
    screened = SquealTimeline(DT)
    _feed(screened, v, [])
    monkeypatch.setattr(tl, 'SCREEN_MARGIN_DB', 1e9)     # every window analysed
    full = SquealTimeline(DT)
    _feed(full, v, [])
    assert [i.as_dict() for i in screened.intervals] == [i.as_dict() for i in full.intervals]
    assert len(full.intervals) >= 2


def test_tonal_windows_with_a_divergence_are_a_blow_up_not_squeal():
    """A tonal episode in which the iteration diverged is a blow-up from its first window
    to its last; a squeal interval apart from it (a quiet window between) stays one."""
    _, a = _signal(duration=1.0, on=(0.1, 0.3))
    _, b = _signal(duration=1.0, on=(0.5, 0.8), f=3000.0)
    k_div = [int(round(0.62 / DT)), int(round(0.63 / DT)), int(round(0.71 / DT))]
    tl = SquealTimeline(DT)
    k = 0
    for n in (3000, 50000, 7000, 40000):      # the divergences arrive with their blocks
        tl.append(SimpleNamespace(velocity=(a + b)[k:k + n],
                                  divergences=[d for d in k_div if k <= d < k + n]))
        k += n
    assert [(round(i.start_s, 6), round(i.end_s, 6)) for i in tl.intervals] == [(0.1, 0.3)]
    (blow_up,) = tl.blow_ups
    assert (round(blow_up.start_s, 6), round(blow_up.end_s, 6)) == (0.5, 0.8)
    assert blow_up.divergences == 3 and blow_up.windows == 6
    assert blow_up.mode is None and np.isnan(blow_up.level_db)
    assert tl.intervals[0].divergences == 0
