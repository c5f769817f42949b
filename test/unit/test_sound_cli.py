"""Sound at the receiver from the CLI: levels, distance law, WAV calibration and fade,
``squeal curving``, radiation efficiency per mode."""
import json

import numpy as np
import pytest
from scipy.io import wavfile

from squeal_ros.cli import main

from helpers import config


def run_json(capsys, *args):
    code = main(list(args) + ['--json'])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


@pytest.fixture(scope='module')
def fig8b_levels():
    import contextlib
    import io
    out = {}
    for key, extra in (('near', []), ('far', ['-p', 'radiation.distance:=15.0']),
                       ('free', ['-p', 'radiation.field:=free'])):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.3',
                         '--json'] + extra) == 0
        out[key] = json.loads(buf.getvalue())
    return out


def test_simulate_reports_sound_levels_at_the_receiver(fig8b_levels):
    near = fig8b_levels['near']
    assert near['status'] == 'squeal'
    assert near['receiver'] == {'distance_m': 7.5, 'field': 'hemispherical'}
    # the (3,1) tone at ~6460 Hz: A(6.3 kHz) = -0.1 dB, so L_A is close to L_p
    assert near['sound_level_dba'] == pytest.approx(near['sound_pressure_level_db'], abs=0.5)
    # p^2 = rho c W / (2 pi r^2): L_p = L_W + 10 lg(rho c / (400 * 2 pi r^2)) (p0^2/W0 = 400)
    rho_c = 1.2041 * 343.23
    expected = near['sound_power_level_db'] + 10 * np.log10(rho_c / (400 * 2 * np.pi * 7.5 ** 2))
    assert near['sound_pressure_level_db'] == pytest.approx(expected, abs=1e-9)


def test_level_at_15_m_is_6_02_db_below_7_5_m(fig8b_levels):
    near, far = fig8b_levels['near'], fig8b_levels['far']
    assert near['sound_pressure_level_db'] - far['sound_pressure_level_db'] == \
        pytest.approx(20 * np.log10(2), abs=1e-9)
    assert near['sound_level_dba'] - far['sound_level_dba'] == pytest.approx(6.0206, abs=1e-3)
    assert near['sound_power_level_db'] == pytest.approx(far['sound_power_level_db'], abs=1e-9)
    assert near['sound_pressure_level_db'] - fig8b_levels['free']['sound_pressure_level_db'] == \
        pytest.approx(10 * np.log10(2), abs=1e-9)


def test_modes_json_has_radiation_efficiency(capsys):
    modes = run_json(capsys, 'modes')['modes']
    sig = {(r['m'], r['n']): r['radiation_efficiency'] for r in modes}
    assert set(sig) == {(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)}
    assert 0 < sig[(2, 1)] < sig[(3, 1)] < sig[(4, 1)]
    assert all(0 < s < 2 for s in sig.values())


def _wav(path):
    fs, x = wavfile.read(path)
    return fs, x.astype(float) / 32767.0


def test_wav_absolute_scale_quiet_run_is_quiet_and_every_file_fades_out(tmp_path, capsys):
    """An absolute scale keeps a quiet run quiet (a WAV normalised to its own peak would
    not), and every file fades out instead of stopping at the last sample (a click)."""
    squeal, quiet = tmp_path / 'squeal.wav', tmp_path / 'quiet.wav'
    base = ['simulate', '--duration', '0.3', '--wav-full-scale', '1e-4']
    assert main(base + ['--params-file', config('fig8b.yaml'), '--wav', str(squeal)]) == 0
    # stable: every mode damped, the disc rings down after the start transient
    assert main(base + ['-p', 'modes.loss_factor:=[0.07]', '--wav', str(quiet)]) == 0
    capsys.readouterr()
    _, s = _wav(squeal)
    _, q = _wav(quiet)
    half = len(s) // 2           # after the start transient (the step of F0 at t = 0)
    assert np.sqrt(np.mean(s[half:] ** 2)) > 0.05
    assert np.sqrt(np.mean(q[half:] ** 2)) < 1e-3 * np.sqrt(np.mean(s[half:] ** 2))
    # the relative (velocity) WAV of a run ends with a fade too
    rel = tmp_path / 'rel.wav'
    assert main(['simulate', '--duration', '0.3', '--params-file', config('fig8b.yaml'),
                 '--wav', str(rel)]) == 0
    capsys.readouterr()
    for x in (s, _wav(rel)[1]):
        n = len(x)
        assert np.max(np.abs(x[-5:])) < 1e-3 * np.max(np.abs(x))        # no click
        assert np.max(np.abs(x[n - 2000:n - 1000])) > 0.1 * np.max(np.abs(x))   # fade is short


def test_wav_silent_at_its_full_scale_is_warned_and_full_scale_needs_a_wav(tmp_path, capsys):
    """The 76 mm disc at 7.5 m peaks near 2e-5 Pa: at 20 Pa full scale the 16-bit WAV is
    all zeros, which is said in one warning line."""
    wav = tmp_path / 'loud_scale.wav'
    assert main(['simulate', '--duration', '0.3', '--params-file', config('fig8b.yaml'),
                 '--wav', str(wav), '--wav-full-scale', '20']) == 0
    err = capsys.readouterr().err
    assert not np.any(_wav(wav)[1])
    warnings = [line for line in err.splitlines() if 'warning' in line]
    assert len(warnings) == 1 and 'the WAV is silent' in warnings[0]
    assert 'below one 16-bit step (0.00061 Pa)' in warnings[0]
    assert main(['simulate', '--duration', '0.3', '--params-file', config('fig8b.yaml'),
                 '--wav', str(wav), '--wav-full-scale', '1e-4', '--force']) == 0
    assert 'silent' not in capsys.readouterr().err
    code = main(['simulate', '--duration', '0.01', '--wav-full-scale', '20'])
    err = capsys.readouterr().err
    assert code == 2 and 'with --wav FILE' in err and err.count('\n') == 1


def test_wav_full_scale_must_be_positive(capsys):
    code = main(['simulate', '--duration', '0.01', '--wav', '/tmp/x.wav',
                 '--wav-full-scale', '-3'])
    err = capsys.readouterr().err
    assert code == 2 and '--wav-full-scale' in err and err.count('\n') == 1


def test_curving_command(capsys):
    doc = run_json(capsys, 'curving', '-p', 'operation.mode:=curve', '-p',
                   'operation.speed:=5.0', '-p', 'operation.curve_radius:=100.0', '-p',
                   'operation.wheelbase:=2.5', '-p', 'friction.law:=creep_curve')
    assert doc['angle_of_attack_rad'] == pytest.approx(np.arctan(0.025))
    assert doc['crabbing_speed_m_per_s'] == pytest.approx(5 * np.sin(np.arctan(0.025)))
    assert doc['lateral_creepage'] == pytest.approx(np.sin(np.arctan(0.025)))
    assert doc['warning'] is None
    code = main(['curving', '-p', 'operation.mode:=curve', '-p', 'operation.speed:=5.0', '-p',
                 'operation.curve_radius:=100.0', '-p', 'operation.wheelbase:=2.5'])
    out, err = capsys.readouterr()
    assert code == 0 and 'crabbing speed   V = 0.124961 m/s' in out
    assert 'stick_slip diverges' in err            # the paper's law is for tens of um/s
    code = main(['curving'])
    err = capsys.readouterr().err
    assert code == 2 and 'operation.mode' in err


def _fig8b_levels(scheme, time_step):
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.15',
                     '-p', f'integration:={scheme}', '-p', f'time_step:={time_step}',
                     '--json']) == 0
    doc = json.loads(buf.getvalue())
    assert doc['status'] == 'squeal' and doc['integration'] == scheme
    assert 'sound_note' not in doc
    return doc


LEVELS = ('sound_power_level_db', 'sound_pressure_level_db', 'sound_level_dba')


def test_the_three_schemes_levels_converge_to_the_same_sound():
    """Each scheme's replay of its own update gives levels that converge as Δt -> 0:
    the holds agree to ~1e-3 dB at Δt/8 = 0.75 µs; eq 4.5 converges to them at first order
    (its amplitude is -3 % low at 6 µs: ~0.24 dB), so its Richardson limit
    2 L(Δt/8) - L(Δt/4) lands on them.  (Measured: paper 23.5977 / 23.6267 dB at Δt/4 /
    Δt/8, holds 23.6544 dB.)"""
    run = {(s, dt): _fig8b_levels(s, dt) for s in ('paper', 'linear_hold', 'quadratic_hold')
           for dt in (6e-6, 1.5e-6, 7.5e-7)}
    for key in LEVELS:
        L = {k: doc[key] for k, doc in run.items()}
        lim = L['quadratic_hold', 7.5e-7]
        assert abs(L['linear_hold', 7.5e-7] - lim) < 0.003, key
        assert abs(L['linear_hold', 1.5e-6] - lim) < 0.005, key
        assert abs(L['quadratic_hold', 6e-6] - lim) < 0.015, key
        assert abs(L['linear_hold', 6e-6] - lim) < 0.03, key
        gap4, gap8 = lim - L['paper', 1.5e-6], lim - L['paper', 7.5e-7]
        assert 0.02 < gap8 < 0.04 and 1.7 < gap4 / gap8 < 2.3, key     # first order
        assert abs(2 * L['paper', 7.5e-7] - L['paper', 1.5e-6] - lim) < 0.005, key
        assert lim - L['paper', 6e-6] > 0.15, key       # the resolution of this test


def test_hold_schemes_give_levels_and_a_sound_pressure_wav(tmp_path, capsys):
    """Before: a hold scheme gave a sound_note instead of levels and refused --wav-full-scale."""
    for scheme in ('linear_hold', 'quadratic_hold'):
        doc = run_json(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                       '--duration', '0.3', '-p', f'integration:={scheme}')
        assert 'sound_note' not in doc and doc['status'] == 'squeal'
        rho_c = 1.2041 * 343.23
        assert doc['sound_pressure_level_db'] == pytest.approx(
            doc['sound_power_level_db'] + 10 * np.log10(rho_c / (400 * 2 * np.pi * 7.5 ** 2)),
            abs=1e-9)
        assert doc['sound_level_dba'] == pytest.approx(doc['sound_pressure_level_db'], abs=0.5)
        # the WAV of the sound pressure: full scale 1e-4 Pa, p_rms = 10^(L_p/20) 20 µPa
        wav = tmp_path / f'{scheme}.wav'
        assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.3',
                     '-p', f'integration:={scheme}', '--wav', str(wav),
                     '--wav-full-scale', '1e-4']) == 0
        capsys.readouterr()
        fs, x = _wav(wav)
        tail = x[int(0.2 * fs):int(0.29 * fs)]           # the final window, before the fade
        p_rms = 1e-4 * np.sqrt(np.mean(tail ** 2))
        assert 20 * np.log10(p_rms / 2e-5) == pytest.approx(doc['sound_pressure_level_db'],
                                                            abs=0.05)
