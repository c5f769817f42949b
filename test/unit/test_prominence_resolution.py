"""The prominence of a low tone is read from segments that keep it inside its band."""
import numpy as np
import pytest

from squeal_ros.analysis import analyze_frame
from squeal_ros.analysis.spectra import welch_psd
from squeal_ros.analysis.tonal import resolving_segment_s, tonal_prominence

DT = 6e-6


def _tone(f, duration=0.1):
    t = np.arange(int(round(duration / DT))) * DT
    return np.sin(2 * np.pi * f * t)


def test_a_147_hz_tone_is_prominent_although_20_ms_segments_smear_it():
    x = _tone(147.4)                       # the tram wheel's (1,1) limit cycle frequency
    f, psd = welch_psd(x, 1 / DT, segment_duration=0.02)
    smeared = tonal_prominence(f, psd, 147.4)
    frame = analyze_frame(x, 1 / DT)
    assert smeared < 10.0 <= frame.prominence_db
    assert frame.prominence_db > smeared + 15.0
    assert frame.f[1] == pytest.approx(50.0, rel=1e-3)    # the spectrum keeps 20 ms segments
    assert frame.frequency_hz == pytest.approx(147.4, abs=1.0)


def test_a_tone_the_segment_resolves_is_judged_from_that_segment():
    x = _tone(6459.9)
    f, psd = welch_psd(x, 1 / DT, segment_duration=0.02)
    assert resolving_segment_s(6459.9) < 0.02
    assert analyze_frame(x, 1 / DT).prominence_db == tonal_prominence(
        f, psd, analyze_frame(x, 1 / DT).frequency_hz)


def test_the_resolving_segment_keeps_the_hann_main_lobe_inside_the_band():
    f = 147.4
    T = resolving_segment_s(f)
    assert 2.0 / T == pytest.approx(f * (1 - 10 ** -0.05))     # lobe edge = lower band half
    with pytest.raises(ValueError, match='frequency_hz'):
        resolving_segment_s(0.0)
