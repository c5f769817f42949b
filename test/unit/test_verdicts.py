"""Verdicts that cannot lie and simulate's edges:
status everywhere, quiet titles, named peaks, too-short runs, topics that are no
velocity, MemoryError, output paths checked before the run, Ctrl-C (test_streaming)."""
import json

import numpy as np
import pytest

from squeal_ros.cli import main

from helpers import config, run_cli


def png_title(path) -> str:
    from PIL import Image
    return Image.open(path).text['Title']


def test_analyze_and_plot_of_a_diverged_run_say_diverged(capsys, tmp_path):
    run, png = tmp_path / 'fig7c.h5', tmp_path / 'fig7c.png'
    code, out, _ = run_cli(capsys, 'simulate', '--params-file', config('fig7c.yaml'),
                           '--duration', '0.15', '--out', str(run), '--plot', str(png), '--json')
    sim = json.loads(out)
    assert code == 0 and sim['status'] == 'diverged' and sim['divergences'] > 0
    # a blow-up gets no sound levels (they would read as a loud squeal)
    assert 'sound_level_dba' not in sim and 'sound_power_level_db' not in sim
    assert sim['sound_note'] == 'no sound levels: the run diverged'
    assert sim['level_note'].startswith('the run diverged: level_db, frequency_hz and mode')
    from squeal_ros.io.runfile import open_run
    with open_run(run) as f:                       # the file records the divergences
        assert f.divergences.size == sim['divergences']
        assert f.divergences[0] * f.time_step == pytest.approx(sim['first_divergence_s'])
    code, out, _ = run_cli(capsys, 'analyze', str(run), '--json')
    verdict = json.loads(out)
    assert code == 0
    assert verdict['status'] == 'diverged' and verdict['squeal'] is False
    assert verdict['divergences'] == sim['divergences']
    title = png_title(png)
    assert title.startswith('diverged') and 'squeal:' not in title


def test_quiet_run_title_names_no_mode(capsys, tmp_path):
    png = tmp_path / 'quiet.png'
    code, out, _ = run_cli(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                           '-p', 'friction.gamma:=0.0', '--duration', '0.1', '--plot', str(png),
                           '--json')
    verdict = json.loads(out)
    assert code == 0 and verdict['status'] == 'quiet' and verdict['mode'] is None
    assert verdict['level_db'] < 40
    title = png_title(png)
    assert title.startswith('quiet') and 'mode' not in title and 'Hz' not in title


def test_plot_run_default_title_carries_the_status(tmp_path):
    from squeal_ros.io.plotting import plot_run
    from squeal_ros.model.iteration import simulate

    from helpers import case_model
    model = case_model('fig8b.yaml', friction__gamma=0.0)
    run = simulate(model, 0.06)
    png = tmp_path / 'p.png'
    plot_run(png, run.t, run.velocity, run.friction_force, modes=model.modes)
    assert png_title(png).startswith('quiet')


def test_peaks_are_named_and_the_whole_run_maximum_reported(capsys, tmp_path):
    png = tmp_path / 'fig8d.png'
    code, out, _ = run_cli(capsys, 'simulate', '--params-file', config('fig8d.yaml'),
                           '--duration', '0.3', '--plot', str(png), '--json')
    v = json.loads(out)
    assert code == 0 and 'peak_velocity' not in v
    # fig8d overshoots during the growth: the run's peak is well above the final one
    assert v['run_peak_velocity'] > 1.2 * v['final_peak_velocity']
    assert 0 < v['run_peak_time_s'] < v['final_window_s'][0]
    title = png_title(png)
    assert 'over the run' in title and 'in the final window' in title
    assert f"{v['run_peak_velocity'] * 1e6:.3g} µm/s" in title


@pytest.mark.parametrize('duration', ['1e-6', '1e-5'])
def test_runs_too_short_to_judge_are_refused(capsys, tmp_path, duration):
    png = tmp_path / 'short.png'
    code, out, err = run_cli(capsys, 'simulate', '--duration', duration, '--plot', str(png))
    assert code == 2 and out == ''
    line, = err.strip().splitlines()
    assert '--duration' in line and 'too short to judge' in line and 'allowed' in line
    assert not png.exists()


def test_short_run_is_reported_too_short_and_still_plotted(capsys, tmp_path):
    png = tmp_path / 'short.png'
    code, out, err = run_cli(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                             '--duration', '0.01', '--plot', str(png), '--json')
    verdict = json.loads(out)
    assert code == 0 and verdict['status'] == 'too short' and verdict['squeal'] is False
    assert png.exists() and png_title(png).startswith('too short to judge')


@pytest.fixture
def bag(tmp_path):
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Bool

    from squeal_ros.io.recording import BagRecorder
    from squeal_ros.model.iteration import simulate
    from squeal_ros.nodes.blocks import make_block

    from helpers import case_model
    run = simulate(case_model('fig8b.yaml'), 0.1)
    path = tmp_path / 'bag'
    with BagRecorder(path, {'/contact_velocity': 'std_msgs/msg/Float64MultiArray',
                            '/friction_force': 'std_msgs/msg/Float64MultiArray',
                            '/squealing': 'std_msgs/msg/Bool'}) as rec:
        for i in range(0, len(run.t), 1667):
            sl = slice(i, i + 1667)
            rec.write('/contact_velocity', i, serialize_message(make_block(run.t[sl],
                                                                           run.velocity[sl])))
            rec.write('/friction_force', i, serialize_message(make_block(
                run.t[sl], run.friction_force[sl])))
            rec.write('/squealing', i, serialize_message(Bool(data=True)))
    return path


@pytest.mark.parametrize('topic,what', [('/friction_force', 'a force [N]'),
                                        ('/squealing', 'squeal flag'),
                                        ('/wheel/nothing', 'not in this recording')])
def test_analyze_refuses_topics_that_are_no_velocity(capsys, bag, topic, what):
    code, out, err = run_cli(capsys, 'analyze', str(bag), '--topic', topic)
    assert code == 2 and out == ''
    line, = err.strip().splitlines()
    assert topic in line and what in line and '/contact_velocity' in line


def test_analyze_of_the_velocity_topic_of_a_recording(capsys, bag):
    code, out, _ = run_cli(capsys, 'analyze', str(bag), '--topic', '/contact_velocity',
                           '--json')
    verdict = json.loads(out)
    assert code == 0 and verdict['status'] == 'squeal' and verdict['divergences'] == 0


def test_memory_error_in_hilbert_envelope_is_one_line(capsys, tmp_path, monkeypatch):
    from squeal_ros.analysis import transients
    run = tmp_path / 'r.h5'
    assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.1',
                 '--out', str(run)]) == 0
    capsys.readouterr()

    def no_memory(*args, **kwargs):
        raise MemoryError
    monkeypatch.setattr(transients.signal, 'hilbert', no_memory)
    with pytest.raises(ValueError, match='hilbert_envelope: .* GB'):
        transients.hilbert_envelope(np.ones(100))
    code, out, err = run_cli(capsys, 'analyze', str(run))
    assert code == 2 and out == '' and 'Traceback' not in err
    line, = err.strip().splitlines()
    assert 'hilbert_envelope' in line and 'allowed' in line


@pytest.mark.parametrize('option,path,reason', [
    ('--plot', '/missing/x.png', 'does not exist'),
    ('--wav', '/missing/x.wav', 'does not exist'),
    ('--out', '/missing/x.h5', 'does not exist'),
    ('--out', 'run.npz', 'HDF5'),
    ('--plot', 'x.doc', 'unknown file type'),
    ('--out', '/', 'is a directory'),
])
def test_output_paths_are_checked_before_the_run(capsys, monkeypatch, option, path, reason):
    from squeal_ros.model import iteration

    def no_run(*args, **kwargs):
        raise AssertionError('the run started before its outputs were checked')
    monkeypatch.setattr(iteration.Simulator, 'advance', no_run)
    code, out, err = run_cli(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                             '--duration', '5', option, path)
    assert code == 2 and out == ''
    line, = err.strip().splitlines()
    assert option in line and reason in line


def test_a_silent_run_has_no_levels_or_tone_but_a_note():
    """Rung down to 1e-67 m/s (-1209 dB) or at rest (-inf): null levels and tone, one note;
    a quiet but real level (-98 dB) is kept."""
    from squeal_ros.analysis.verdict import silence
    rung = {'level_db': -1208.9, 'tone_level_db': -1210.0, 'frequency_hz': 2986.0,
            'dominant_frequency_hz': 2986.0, 'prominence_db': 20.0, 'mode': [0, 1],
            'final_window_s': [1.9, 2.0], 'sound_level_dba': -1278.3,
            'sound_power_level_db': -1250.0, 'sound_pressure_level_db': -1276.0}
    out = silence(rung)
    assert all(out[k] is None for k in rung if k != 'final_window_s')
    assert 'silent' in out['level_note'] and 'no sound' in out['sound_note']
    at_rest = silence({'level_db': None, 'frequency_hz': None, 'final_window_s': [0.0, 0.1]})
    assert 'silent' in at_rest['level_note']
    quiet = {'level_db': -98.0, 'frequency_hz': 3000.0, 'final_window_s': [0.1, 0.2],
             'sound_level_dba': -150.0}
    assert silence(quiet) == quiet
    assert 'level_note' not in silence({'level_db': None, 'analysis_error': 'too few'})
