"""The spectrum node's window and PSD without ROS: the ring buffer keeps the newest
samples, and the Welch PSD is scipy's."""
import numpy as np
import pytest
from scipy import signal as sps

from squeal_ros import analysis as A
from squeal_ros.live.spectrum_stream import Window

DT = 6e-6


def test_window_ring_buffer_keeps_the_newest_samples():
    w = Window(duration=100 * 1e-3, hop=0.05)
    t = np.arange(2000) * 1e-3
    x = np.sin(t * 7)
    assert w.push(t[:1], x[:1]) == [] and w.filled == 0     # a lone sample: no Δt yet
    pos = 1
    for size in [1, 3, 50, 99, 100, 101, 7, 250, 1, 385]:
        assert w.push(t[pos:pos + size], x[pos:pos + size]) == []
        pos += size
        n = min(pos, 100)
        assert w.filled == n
        assert np.array_equal(w.data(), x[pos - n:pos])
        assert w.t_start == pytest.approx(t[pos - n])
    events = w.push(t[pos + 5:pos + 10], x[pos + 5:pos + 10])
    assert [k for k, _ in events] == ['gap'] and 'gap of 5 samples' in events[0][1]
    assert w.filled == 5
    assert [k for k, _ in w.push(t[:3], x[:3])] == ['time_jump_back']


def test_welch_psd_is_scipy_welch():
    """analysis.welch_psd computes scipy.signal.welch's numbers (changed for speed)."""
    rng = np.random.default_rng(5)
    for n, fs, seg, ov, win in [(16667, 1 / DT, 0.02, 0.5, 'hann'), (5000, 1e4, 0.0101, 0.75,
                                ('kaiser', 8.0)), (1000, 8000.0, 0.02, 0.0, 'hamming'),
                                (9, 100.0, 0.5, 0.9, 'boxcar'), (20000, 2e5, 0.02, 0.5,
                                                                 'flattop')]:
        x = rng.standard_normal(n) + 3.0
        f, p = A.welch_psd(x, fs, segment_duration=seg, overlap=ov, window=win)
        nper = min(n, max(8, round(seg * fs)))
        f2, p2 = sps.welch(x, fs, window=win, nperseg=nper,
                           noverlap=min(nper - 1, round(ov * nper)),
                           detrend='constant', scaling='density', average='mean')
        assert np.allclose(f, f2, rtol=1e-14, atol=0)
        assert np.allclose(p, p2, rtol=1e-10, atol=1e-14 * p2.max())
