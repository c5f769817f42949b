"""Signal analysis core: spectra, bands, peak refinement, detection, fits, WAV, plot.

Physics checks on simulated streams (Heckl & Abrahams 2000, Figs 7-8) plus
synthetic signals of known content.  No ROS.
"""
import json
import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.io import wavfile

from squeal_ros import analysis as A
from squeal_ros.io.audio import resample_ratio, write_wav
from squeal_ros.model.iteration import simulate
from squeal_ros.model.stability import mode_stability
from squeal_ros.model.system import build_model

FS = 1 / 6e-6                       # default Δt = 6 µs
LIMIT_CYCLE_HZ = 6460.0             # fig8b, mode (3,1), friction-coupled


@pytest.fixture(scope='module')
def fig8b():
    model = build_model({})
    return model, simulate(model, 0.3)


@pytest.fixture(scope='module')
def fig8b_verdict(fig8b):
    model, block = fig8b
    return A.analyze_run(block.t, block.velocity, block.friction_force, model.modes)


def tone(frequency_hz, v_rms, duration=0.1, fs=FS, phase=0.3):
    t = np.arange(int(round(duration * fs))) / fs
    return math.sqrt(2) * v_rms * np.sin(2 * np.pi * frequency_hz * t + phase)


# ------------------------------------------------------------------ spectra and levels

def test_welch_psd_integrates_to_mean_square():
    x = tone(1234.5, 2e-6)
    x = x + np.random.default_rng(1).normal(0, 1e-6, x.size)
    f, psd = A.welch_psd(x, FS)
    assert f[0] == 0 and f[-1] == pytest.approx(FS / 2, rel=1e-3)
    assert f[1] - f[0] == pytest.approx(50, rel=1e-3)       # 0.02 s segments
    assert np.trapezoid(psd, f) == pytest.approx(np.mean(x ** 2), rel=0.03)


@pytest.mark.parametrize('kwargs, words', [
    (dict(overlap=1.0), 'overlap'), (dict(segment_duration=0.0), 'segment_duration'),
    (dict(segment_duration=float('nan')), 'segment_duration')])
def test_welch_psd_refuses_nonsense(kwargs, words):
    with pytest.raises(ValueError, match=words):
        A.welch_psd(np.ones(100), FS, **kwargs)
    with pytest.raises(ValueError, match='fs'):
        A.welch_psd(np.ones(100), -1.0)
    with pytest.raises(ValueError, match='NaN'):
        A.welch_psd(np.full(100, np.nan), FS)


def test_velocity_level_reference_is_1e_9_m_per_s():
    assert A.velocity_level_db(1e-12) == pytest.approx(60.0)          # 1e-6 m/s rms
    assert A.velocity_level_db(1e-18) == pytest.approx(0.0)
    assert A.velocity_level_db(0.0) == -math.inf
    assert A.spectrum_level_db(np.array([1e-18, 1e-16])) == pytest.approx([0.0, 20.0])
    with pytest.raises(ValueError):
        A.velocity_level_db(-1.0)


def test_band_power_weights_partial_bins_and_adds_up():
    f = np.arange(0.0, 1001.0, 10.0)
    psd = np.ones_like(f)
    assert A.band_power(f, psd, 100.0, 200.0) == pytest.approx(100.0)
    assert A.band_power(f, psd, 102.5, 107.5) == pytest.approx(5.0)   # inside one bin
    parts = A.band_power(f, psd, np.array([0.0, 333.3]), np.array([333.3, 1000.0]))
    assert parts.sum() == pytest.approx(A.band_power(f, psd, 0.0, 1000.0))


# ------------------------------------------------------------------ peaks

def test_refine_peak_between_bins():
    worst_raw = worst = 0.0
    for f0 in np.linspace(6000.0, 6050.0, 26):       # one 50 Hz bin, 2 Hz apart
        f, psd = A.welch_psd(tone(f0, 1e-6), FS)
        k = int(np.argmax(psd))
        freq, peak = A.refine_peak(f, psd, k)
        worst_raw = max(worst_raw, abs(f[k] - f0))
        worst = max(worst, abs(freq - f0))
        assert peak >= psd[k]
    bin_width = f[1] - f[0]
    assert worst_raw > 0.4 * bin_width
    assert worst < 0.03 * bin_width                    # < 1.5 Hz at 50 Hz bins


def test_refine_peak_edge_and_validation():
    f = np.arange(5.0)
    psd = np.array([3.0, 2.0, 1.0, 2.0, 4.0])
    assert A.refine_peak(f, psd, 0) == (0.0, 3.0)
    assert A.refine_peak(f, psd, 4) == (4.0, 4.0)
    assert A.refine_peak(f, psd, 2) == (2.0, 1.0)       # a minimum is not refined
    with pytest.raises(ValueError, match='outside'):
        A.refine_peak(f, psd, 5)
    with pytest.raises(ValueError, match='integer'):
        A.refine_peak(f, psd, 1.5)
    with pytest.raises(ValueError, match='no frequency bin'):
        A.dominant_peak(f, psd, 10.0, 20.0)


def test_fig8b_short_window_matches_long_fft(fig8b):
    model, block = fig8b
    v = block.velocity
    steady = v[int(0.05 * FS):]
    n = 16 * steady.size
    spectrum = np.abs(np.fft.rfft(steady * np.hanning(steady.size), n))
    reference = np.fft.rfftfreq(n, 1 / FS)[np.argmax(spectrum)]
    assert reference == pytest.approx(LIMIT_CYCLE_HZ, rel=5e-3)
    for start in (0.1, 0.17, 0.2):
        window = v[int(start * FS):int((start + 0.1) * FS)]
        f, psd = A.welch_psd(window, FS)
        freq, _ = A.dominant_peak(f, psd, 100.0, 20000.0)
        assert freq == pytest.approx(reference, rel=1e-3)


# ------------------------------------------------------------------ bands, prominence

def test_nominal_third_octave_labels():
    x = A.third_octave_index(np.array([20.0, 1000.0, 6309.6, 20000.0]))
    assert list(x) == [-17, 0, 8, 13]
    nominal = A.nominal_third_octave(np.arange(-17, 14))
    assert list(nominal) == [20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315,
                             400, 500, 630, 800, 1000, 1250, 1600, 2000, 2500, 3150, 4000,
                             5000, 6300, 8000, 10000, 12500, 16000, 20000]
    lo, hi = A.third_octave_edges(8)
    assert (lo, hi) == pytest.approx((6309.573 / 10 ** 0.05, 6309.573 * 10 ** 0.05), rel=1e-6)


@pytest.mark.parametrize('frequency_hz, nominal', [(1000.0, 1000.0), (6300.0, 6300.0),
                                                    (5700.0, 6300.0), (3000.0, 3150.0)])
def test_third_octave_level_of_a_sine(frequency_hz, nominal):
    f, psd = A.welch_psd(tone(frequency_hz, 1e-6), FS)
    bands = A.third_octave_bands(f, psd)
    k = int(np.argmax(bands.level_db))
    assert bands.nominal_hz[k] == nominal
    assert bands.level_db[k] == pytest.approx(60.0, abs=0.5)      # 1e-6 m/s rms
    assert bands.level_db[k - 1] < 40.0 and bands.level_db[k + 1] < 40.0
    assert bands.nominal_hz[0] == 100.0 and bands.nominal_hz[-1] == 20000.0
    assert bands.mid_hz.shape == bands.level_db.shape == bands.nominal_hz.shape


def test_third_octave_bands_drop_bands_above_the_spectrum():
    f, psd = A.welch_psd(tone(1000.0, 1e-6, fs=8000.0), 8000.0)
    bands = A.third_octave_bands(f, psd)
    assert bands.nominal_hz[-1] == 3150.0            # 4000 Hz band reaches above 4 kHz
    with pytest.raises(ValueError, match='inside the spectrum'):
        A.third_octave_bands(f, psd, 10000.0, 20000.0)


def test_tonal_prominence_tone_versus_noise():
    rng = np.random.default_rng(7)
    noise = rng.normal(0.0, 1e-6, int(0.5 * FS))
    f, psd = A.welch_psd(noise, FS)
    assert abs(A.tonal_prominence(f, psd, 6300.0)) < 1.5      # white noise: no tone
    f, psd = A.welch_psd(noise + tone(6300.0, 1e-5, duration=0.5), FS)
    assert A.tonal_prominence(f, psd, 6300.0) > 15.0
    assert A.tonal_prominence(f, psd, 6300.0, reference='max') <= \
        A.tonal_prominence(f, psd, 6300.0)
    with pytest.raises(ValueError, match='reference'):
        A.tonal_prominence(f, psd, 6300.0, reference='median')


# ------------------------------------------------------------------ modes

def test_match_mode():
    model = build_model({})
    freqs, labels = model.modes.frequency_hz, model.modes.labels
    assert A.match_mode(6459.9, freqs, labels) == (3, 1)          # 0.3 % below 6477 Hz
    assert A.match_mode(3636.0, freqs, labels) == (2, 1)
    assert A.match_mode(5000.0, freqs, labels) is None
    assert A.match_mode(6459.9, freqs, labels, tolerance=0.001) is None
    assert A.match_mode(float('nan'), freqs, labels) is None
    with pytest.raises(ValueError, match='labels'):
        A.match_mode(6459.9, freqs, labels[:2])
    with pytest.raises(ValueError, match='tolerance'):
        A.match_mode(6459.9, freqs, labels, tolerance=0.0)


# ------------------------------------------------------------------ detector

def test_detector_hysteresis_and_hold_times():
    det = A.SquealDetector(on_threshold_db=10, off_threshold_db=5, min_level_db=40,
                           on_hold_s=0.05, off_hold_s=0.1)
    loud = 80.0
    assert det.update(0.00, 12, loud) is False
    assert det.update(0.04, 12, loud) is False         # above, but not for 0.05 s yet
    assert det.update(0.05, 12, loud) is True
    assert det.changed_at == 0.05
    assert det.update(0.10, 7, loud) is True           # between thresholds: stays on
    assert det.update(0.20, 4, loud) is True           # below off: hold starts
    assert det.update(0.25, 7, loud) is True           # back between: hold restarts
    assert det.update(0.30, 4, loud) is True
    assert det.update(0.39, 4, loud) is True
    assert det.update(0.40, 4, loud) is False          # 0.1 s below off
    assert det.update(0.41, 7, loud) is False          # between thresholds: stays off
    assert det.update(0.50, 20, 30.0) is False         # prominent but too quiet
    assert det.update(0.60, 20, loud) is False
    assert det.update(0.64, float('nan'), loud) is False   # NaN breaks the run
    assert det.update(0.70, 20, loud) is False
    assert det.update(0.75, 20, loud) is True
    det.reset()
    assert det.squealing is False and det.changed_at is None
    assert det.update(0.0, 20, loud) is False          # time may restart after reset


def test_detector_zero_hold_and_validation():
    det = A.SquealDetector(on_hold_s=0.0, off_hold_s=0.0)
    assert det.update(1.0, 30, 80) is True
    assert det.update(1.0, 0, 80) is False
    with pytest.raises(ValueError, match='backwards'):
        det.update(0.5, 30, 80)
    with pytest.raises(ValueError, match='off_threshold_db'):
        A.SquealDetector(on_threshold_db=5, off_threshold_db=8)
    with pytest.raises(ValueError, match='on_hold_s'):
        A.SquealDetector(on_hold_s=-1)
    with pytest.raises(ValueError, match='min_level_db'):
        A.SquealDetector(min_level_db=float('nan'))


def test_detector_on_the_fig8b_stream(fig8b):
    model, block = fig8b
    det = A.SquealDetector()
    n, hop = int(0.05 * FS), int(0.01 * FS)
    for end in range(n, int(0.2 * FS), hop):
        frame = A.analyze_frame(block.velocity[end - n:end], FS)
        det.update(block.t[end - 1], frame.prominence_db, frame.level_db)
    assert det.squealing and det.changed_at < 0.2
    assert frame.frequency_hz == pytest.approx(LIMIT_CYCLE_HZ, rel=5e-3)
    assert frame.bands.nominal_hz[np.argmax(frame.bands.level_db)] == 6300.0


# ------------------------------------------------------------------ offline verdict

def test_fig8b_verdict(fig8b_verdict):
    v = fig8b_verdict
    assert v.squeal
    assert v.frequency_hz == pytest.approx(LIMIT_CYCLE_HZ, rel=5e-3)
    assert v.mode == (3, 1)
    assert 40e-6 < v.final_peak_velocity < 60e-6               # limit cycle amplitude ~ V
    assert v.level_db == pytest.approx(A.velocity_level_db(35e-6 ** 2), abs=1.5)
    assert v.prominence_db > 30
    assert 0 < v.mean_friction_force < 1.06929            # mean force drops in the limit cycle
    json.dumps(v.to_dict())


def test_fig8b_onset_follows_growth_stage(fig8b, fig8b_verdict):
    model, block = fig8b
    v = fig8b_verdict
    assert 0.0 < v.onset_time_s < 0.05
    start, end = v.growth_window_s
    assert start < end <= v.onset_time_s                  # growth stage comes first
    env = A.band_envelope(block.velocity, FS, v.frequency_hz)
    late = (block.t > v.onset_time_s + 0.01) & (block.t < block.t[-1] - 0.002)   # no end effect
    assert np.min(env[late]) > 0.9 * v.final_amplitude    # limit cycle after onset
    assert np.max(env[late]) < 1.1 * v.final_amplitude
    assert 0 < v.growth_rate_per_s                        # grew towards it


@pytest.mark.parametrize('params, mode', [
    ({'friction.law': 'linear'}, (3, 1)),
    ({'friction.law': 'linear', 'modes.loss_factor': [0.07, 0.07, 0.007, 0.07, 0.07]}, (2, 1)),
])
def test_growth_rate_fit_matches_linear_stability(params, mode):
    model = build_model(params)
    stability = mode_stability(model)
    unstable = [s for s in stability if s.unstable]
    assert [(s.m, s.n) for s in unstable] == [mode]
    block = simulate(model, 0.025)                        # before |v| reaches 1 m/s
    assert not block.divergences
    verdict = A.analyze_run(block.t, block.velocity, block.friction_force, model.modes)
    assert verdict.mode == mode
    assert verdict.frequency_hz == pytest.approx(unstable[0].frequency_hz, rel=5e-3)
    assert verdict.growth_rate_per_s == pytest.approx(unstable[0].growth_rate_per_s, rel=0.05)
    assert verdict.growth_window_s[0] > 0.005             # stable modes' transients gone


def test_stable_run_is_no_squeal():
    model = build_model({'modes.loss_factor': [0.07]})
    assert not any(s.unstable for s in mode_stability(model))
    block = simulate(model, 0.1)
    verdict = A.analyze_run(block.t, block.velocity, block.friction_force, model.modes)
    assert not verdict.squeal
    assert verdict.onset_time_s is None and verdict.growth_rate_per_s is None
    assert json.loads(json.dumps(verdict.to_dict()))['onset_time_s'] is None


def test_analyze_run_refuses_gaps_and_mismatch():
    t = np.arange(1000) / FS
    with pytest.raises(ValueError, match='uniformly'):
        A.analyze_run(np.delete(t, 500), np.zeros(999))
    with pytest.raises(ValueError, match='same length'):
        A.analyze_run(t, np.zeros(999))


def test_spectrogram_shape_and_levels():
    x = tone(5000.0, 1e-6, duration=0.05)
    t = 1.0 + np.arange(x.size) / FS
    f, ts, level = A.spectrogram(t, x)
    assert level.shape == (f.size, ts.size)
    assert 1.0 < ts[0] < ts[-1] < t[-1]
    assert f[np.argmax(level[:, ts.size // 2])] == pytest.approx(5000.0, abs=f[1])


# ------------------------------------------------------------------ audio, plot

def test_resample_ratio_is_exact():
    assert resample_ratio(6e-6, 48000) == Fraction(36, 125)
    assert resample_ratio(1 / (1 / 6e-6), 48000) == Fraction(36, 125)
    assert resample_ratio(5e-6, 44100) == Fraction(441, 2000)
    with pytest.raises(ValueError, match='dt'):
        resample_ratio(0.0, 48000)


def test_wav_rate_length_and_pitch(fig8b, tmp_path):
    model, block = fig8b
    path = tmp_path / 'fig8b.wav'
    count = write_wav(path, block.velocity, model.sample_rate)
    rate, data = wavfile.read(path)
    duration = block.velocity.size * model.time_step
    assert rate == 48000 and data.dtype == np.int16
    assert count == data.size and abs(data.size - duration * 48000) <= 1
    assert np.max(np.abs(data)) == pytest.approx(0.9 * 32767, rel=0.01)
    steady = data[int(0.05 * rate):].astype(float)
    n = 8 * steady.size
    spectrum = np.abs(np.fft.rfft(steady * np.hanning(steady.size), n))
    dominant = np.fft.rfftfreq(n, 1 / rate)[np.argmax(spectrum)]
    assert dominant == pytest.approx(LIMIT_CYCLE_HZ, rel=5e-3)


def test_wav_of_silence(tmp_path):
    path = tmp_path / 'silence.wav'
    assert write_wav(path, np.zeros(1000), FS) == 288
    rate, data = wavfile.read(path)
    assert not np.any(data)
    with pytest.raises(ValueError, match='fs_out'):
        write_wav(path, np.zeros(10), FS, fs_out=44100.5)


def test_plot_run_writes_png(fig8b, fig8b_verdict, tmp_path):
    model, block = fig8b
    from squeal_ros.io.plotting import plot_run
    keep = slice(0, int(0.1 * FS))
    path = plot_run(tmp_path / 'run.png', block.t[keep], block.velocity[keep],
                    block.friction_force[keep], model.modes)
    with open(path, 'rb') as fh:
        head = fh.read(8)
    assert head == b'\x89PNG\r\n\x1a\n'
    assert (tmp_path / 'run.png').stat().st_size > 20000


def test_no_ros_import():
    import sys

    import squeal_ros.analysis  # noqa: F401
    import squeal_ros.io.audio  # noqa: F401
    import squeal_ros.io.plotting  # noqa: F401
    for name in ('analysis', 'io.audio', 'io.plotting'):
        source = open(sys.modules[f'squeal_ros.{name}'].__file__).read()
        assert 'rclpy' not in source


def test_frame_of_silence_is_quiet():
    frame = A.analyze_frame(np.zeros(int(0.05 * FS)), FS)
    assert frame.level_db == -math.inf and math.isnan(frame.prominence_db)
    det = A.SquealDetector(on_hold_s=0.0)
    assert det.update(0.0, frame.prominence_db, frame.level_db) is False
