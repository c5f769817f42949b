"""A-weighting (IEC 61672-1 Annex E) and sound levels."""
import numpy as np
import pytest

from squeal_ros.analysis.spectra import welch_psd
from squeal_ros.analysis.weighting import (
    A_1000_DB,
    A_POLES_HZ,
    a_weighted_level_db,
    a_weighting_db,
    power_level_db,
    pressure_level_db,
)

#: IEC 61672-1:2013 Table 3, A-weighting [dB] at the nominal one-third-octave
#: frequencies 10 Hz ... 20 kHz (computed at the exact base-10 frequencies
#: 1000 * 10^(x/10), x = -20 ... 13, rounded to 0.1 dB)
TABLE3_A = [-70.4, -63.4, -56.7, -50.5, -44.7, -39.4, -34.6, -30.2, -26.2, -22.5, -19.1,
            -16.1, -13.4, -10.9, -8.6, -6.6, -4.8, -3.2, -1.9, -0.8, 0.0, 0.6, 1.0, 1.2, 1.3,
            1.2, 1.0, 0.5, -0.1, -1.1, -2.5, -4.3, -6.6, -9.3]


def test_a_weighting_against_iec_61672_table():
    f = 1000 * 10 ** (np.arange(-20, 14) / 10)
    np.testing.assert_allclose(a_weighting_db(f), TABLE3_A, atol=0.05)


def test_annex_e_pole_frequencies_and_normalisation():
    np.testing.assert_allclose(A_POLES_HZ, (20.598997, 107.65265, 737.86223, 12194.217),
                               rtol=1e-7)
    assert A_1000_DB == pytest.approx(-2.000, abs=0.0005)
    assert a_weighting_db(1000.0) == 0.0


@pytest.mark.parametrize('freq', [250.0, 630.0, 1000.0, 3150.0, 6400.0, 10000.0])
def test_pure_tone_a_level_minus_linear_level_is_a_of_f(freq):
    fs = 96000.0
    t = np.arange(int(fs)) / fs
    p = 0.2 * np.sqrt(2) * np.sin(2 * np.pi * freq * t)       # 0.2 Pa rms = 80.0 dB
    f, psd = welch_psd(p, fs, segment_duration=0.1)
    lin = pressure_level_db(np.sum(psd) * (f[1] - f[0]))
    assert lin == pytest.approx(80.0, abs=0.01)
    assert a_weighted_level_db(f, psd) - lin == pytest.approx(a_weighting_db(freq), abs=0.05)


def test_levels_references():
    assert pressure_level_db(20e-6 ** 2) == 0.0
    assert power_level_db(1e-12) == 0.0
    assert power_level_db(1.0) == pytest.approx(120.0)
    assert pressure_level_db(0.0) == -np.inf
    with pytest.raises(ValueError):
        pressure_level_db(-1.0)
    with pytest.raises(ValueError):
        a_weighting_db(-5.0)
