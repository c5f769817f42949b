"""The ``squeal`` command line in this process: JSON outputs, params layering, refusals,
run files, the one interface of every command module."""
import json

import pytest

from squeal_ros.cli import main

from helpers import config, run_cli


def test_modes_json_lists_table1_scale_modes(capsys):
    code, out, _ = run_cli(capsys, 'modes', '--params-file', config('wheel.yaml'), '--json')
    assert code == 0
    modes = json.loads(out)['modes']
    assert [(r['m'], r['n']) for r in modes] == [(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)]
    r31 = modes[3]
    assert set(r31) == {'m', 'n', 'frequency_hz', 'g_real', 'g_imag', 'loss_factor',
                        'radiation_efficiency'}
    assert r31['frequency_hz'] == pytest.approx(6482, rel=2e-3)
    assert r31['g_imag'] == pytest.approx(2141e-9, rel=0.03)
    assert r31['loss_factor'] == 0.004


def test_later_files_and_p_override_earlier(capsys):
    code, out, _ = run_cli(capsys, 'modes', '--params-file', config('fig8a.yaml'),
                           '--params-file', config('table1_modes.yaml'),
                           '-p', 'modes.loss_factor:=[0.1]', '--json')
    modes = json.loads(out)['modes']
    assert modes[3]['frequency_hz'] == 6482.0             # from the table overlay
    assert all(r['loss_factor'] == 0.1 for r in modes)    # -p wins over files


def test_stability_json(capsys):
    code, out, _ = run_cli(capsys, 'stability', '--params-file', config('fig7c.yaml'), '--json')
    rows = {(r['m'], r['n']): r for r in json.loads(out)['modes']}
    assert code == 0 and rows[(3, 1)]['growth_rate_per_s'] > rows[(2, 1)]['growth_rate_per_s'] > 0
    assert set(rows[(3, 1)]) == {'m', 'n', 'frequency_hz', 'growth_rate_per_s',
                                 'critical_gamma_n_s_per_m', 'critical_loss_factor',
                                 'critical_slope_n_s_per_m', 'stable_up_to_slope_n_s_per_m'}


@pytest.mark.parametrize('override,name', [
    ('disc.thickness:=-0.003', 'disc.thickness'),
    ('disc.inner_radius:=0.04', 'disc.inner_radius'),
    ('friction.law:=sticky', 'friction.law'),
    ('friction.gamma:=nan', 'friction.gamma'),
    ('time_step:=1e-4', 'time_step'),
    ('modes.loss_factor:=[0.1, 0.2]', 'modes.loss_factor'),
])
def test_bad_values_exit_nonzero_with_one_clear_line(capsys, override, name):
    code, out, err = run_cli(capsys, 'simulate', '--duration', '0.01', '-p', override)
    assert code == 2 and out == ''
    lines = err.strip().splitlines()
    assert len(lines) == 1 and name in lines[0] and 'allowed' in lines[0]


def test_simulate_plot_wav_and_analyze_round_trip(capsys, tmp_path):
    from scipy.io import wavfile
    npz, png, wav = tmp_path / 'r.h5', tmp_path / 'r.png', tmp_path / 'r.wav'
    assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.2',
                 '--out', str(npz), '--plot', str(png), '--wav', str(wav)]) == 0
    capsys.readouterr()
    assert png.stat().st_size > 20000
    rate, data = wavfile.read(wav)
    assert rate == 48000 and abs(len(data) - 0.2 * 48000) <= 1
    assert main(['analyze', str(npz), '--json']) == 0
    verdict = json.loads(capsys.readouterr().out)
    assert verdict['squeal'] is True and verdict['mode'] == [3, 1]
    assert verdict['frequency_hz'] == pytest.approx(6460, rel=0.005)


def test_params_schema_lists_every_group(capsys):
    assert main(['params', '--json']) == 0
    rows = json.loads(capsys.readouterr().out)
    groups = {r['group'] for r in rows}
    assert {'model', 'wheel', 'controller'} <= groups
    names = {r['name'] for r in rows}
    assert {'disc.thickness', 'friction.gamma', 'real_time_factor', 'strategy'} <= names


def test_every_command_module_has_the_one_interface():
    import importlib

    import squeal_ros.cli as c
    for name, module in c.COMMANDS.items():
        mod = importlib.import_module(f'squeal_ros.cli.{module}')
        assert callable(mod.add_parser), name
        assert callable(getattr(mod, 'run', None) or getattr(mod, 'run_node', None)), name


def test_simulate_writes_run_file_and_summary(capsys, tmp_path):
    from squeal_ros.io.runfile import open_run
    out_file = tmp_path / 'run.h5'
    code, out, _ = run_cli(capsys, 'simulate', '--params-file', config('fig8a.yaml'),
                           '--duration', '0.25', '--out', str(out_file), '--json')
    assert code == 0
    summary = json.loads(out)
    assert summary['dominant_frequency_hz'] == pytest.approx(3636, rel=0.01)
    assert summary['final_peak_velocity'] == pytest.approx(50e-6, rel=0.25)
    assert summary['run_peak_velocity'] >= summary['final_peak_velocity']
    with open_run(out_file) as run:
        assert run.samples == round(0.25 / 6e-6) == run.velocity.shape[0]
        assert run.friction_force.shape == run.velocity.shape
        assert run.time_step == 6e-6 and run.t0 == 0.0 and run.status == 'complete'
        t = run.time()
        assert t[1] - t[0] == pytest.approx(6e-6) and len(t) == run.samples
