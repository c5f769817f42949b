"""``squeal sweep`` in this process: spec refusals, designs, resume, the squeal map's
boundary, failed and diverged cases in their rows, the sound levels of simulate cases
and their dB(A) map."""
import io
import json
import time

import numpy as np
import pytest

from squeal_ros.cli import main
from squeal_ros.studies.spec import load_spec
from squeal_ros.studies.table import as_float, read_table

from helpers import ROOT, config
from sweep_specs import GRID, sweep, write_spec


@pytest.mark.parametrize('text,words', [
    ('axes: {friction.gamaa: [1.0]}\ncompute: {stability: {}}\n',
     ["'friction.gamaa' is no parameter", 'closest: friction.gamma']),
    ('axes: {disc.thickness: [0.003, -0.003]}\ncompute: {stability: {}}\n',
     ['disc.thickness', '-0.003', 'allowed']),
    ('axes: {friction.gamma: []}\ncompute: {stability: {}}\n', ['empty list']),
    ('axes: {friction.gamma: {linspace: [0, 1, 0]}}\ncompute: {stability: {}}\n',
     ['empty axis']),
    ('axes: {friction.gamma: {linspace: [0, 1, 20000]}}\ncompute: {stability: {}}\n',
     ['20000 values', 'allowed: 1 to 10000']),
    ('axes:\n  modes.loss_factor(5,1): [0.01]\ncompute: {stability: {}}\n',
     ['mode (5, 1) is not in']),
    ('axes: {friction.gamma: {random: uniform, low: 0, high: 1, samples: 3}}\n'
     'compute: {stability: {}}\n', ['need a seed']),
    ('design: monte_carlo\nsamples: 5\nseed: 1\naxes: {friction.gamma: [1.0, 2.0]}\n'
     'compute: {stability: {}}\n', ['monte_carlo', 'random']),
    ('axes: {friction.gamma: [1.0]}\ncompute: {simulate: {duration: -1}}\n',
     ['compute.simulate.duration']),
    ('axes: {friction.gamma: [1.0]}\ncompute: {nothing: {}}\n', ['compute']),
    ('axes: {friction.gamma: {linspace: [0, 1, 1001]}, crabbing_speed: {linspace: '
     '[0, 1e-4, 1001]}}\ncompute: {stability: {}}\n', ['1002001 cases', 'up to 1000000']),
])
def test_bad_specs_are_refused_with_one_line_before_any_case(capsys, tmp_path, text, words):
    spec = write_spec(tmp_path, text)
    out = tmp_path / 'table.csv'
    code, _, err = sweep(capsys, spec, '--out', out)
    assert code == 2
    line, = err.strip().splitlines()
    for w in words:
        assert w in line, line
    assert not out.exists()


def test_random_designs_are_reproducible(tmp_path):
    spec = write_spec(tmp_path, 'design: monte_carlo\nsamples: 7\nseed: 3\naxes:\n'
                      '  friction.gamma: {random: uniform, low: 1000, high: 20000}\n'
                      '  modes.loss_factor(3,1): {random: loguniform, low: 0.001, high: 0.03}\n'
                      'compute: {stability: {}}\n')
    a, b = load_spec(spec), load_spec(spec)
    assert len(a.cases) == 7 and a.cases == b.cases
    assert all(1000 <= c['friction.gamma'] <= 20000 for c in a.cases)
    assert len({a.case_id(c) for c in a.cases}) == 7


SOUND = ('sound_power_level_db', 'sound_pressure_level_db', 'sound_level_dba')


def test_a_resumed_sweep_computes_only_the_missing_cases(capsys, tmp_path):
    spec = write_spec(tmp_path, GRID)
    table = tmp_path / 't.csv'
    assert sweep(capsys, spec, '--workers', 1, '--out', table)[1]['computed'] == 20
    full = table.read_text().splitlines(keepends=True)
    # a killed sweep: 12 finished rows and half a line
    table.write_text(''.join(full[:13]) + full[13][:25])
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', table)
    assert code == 0 and stats['skipped'] == 12 and stats['computed'] == 8
    rows = read_table(table)
    assert len(rows) == 20 and len({r['case_id'] for r in rows}) == 20
    assert sweep(capsys, spec, '--workers', 1, '--out', table)[1]['computed'] == 0


def test_a_table_of_another_spec_is_refused(capsys, tmp_path):
    table = tmp_path / 't.csv'
    assert sweep(capsys, write_spec(tmp_path, GRID), '--workers', 1, '--out', table)[0] == 0
    other = write_spec(tmp_path, 'axes: {crabbing_speed: [1.0e-5]}\ncompute: {stability: {}}\n',
                       'other.yaml')
    code, _, err = sweep(capsys, other, '--workers', 1, '--out', table)
    assert code == 2 and 'columns differ' in err and len(err.strip().splitlines()) == 1


def test_the_shipped_map_boundary_matches_critical_value(capsys, tmp_path):
    from squeal_ros.model import build_model
    from squeal_ros.model.stability import critical_value
    from squeal_ros.studies.spec import apply_case
    shipped = load_spec(config('sweep_gamma_eta.yaml'))
    assert len(shipped.cases) == 41 * 30
    assert [a.name for a in shipped.axes] == ['friction.gamma', 'modes.loss_factor(3,1)']
    # the same study on a coarser grid, to keep the test short
    spec = write_spec(tmp_path, """axes:
  friction.gamma: {linspace: [0.0, 20000.0, 21]}
  modes.loss_factor(3,1): {linspace: [0.001, 0.021, 6]}
compute:
  stability: {critical: [{parameter: friction.gamma, mode: [3, 1], bracket: [0.0, 50000.0]}]}
""")
    table, png = tmp_path / 'map.csv', tmp_path / 'map.png'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', table, '--plot', png)
    assert code == 0 and stats['computed'] == 126 and png.stat().st_size > 20000
    study = load_spec(spec)
    step = 1000.0
    rows = read_table(table)
    boundary = []
    for eta in study.axes[1].values:
        line = sorted((as_float(r['friction.gamma']), as_float(r['growth_3_1_per_s']))
                      for r in rows if as_float(r['modes.loss_factor(3,1)']) == eta)
        first = next(g for g, sigma in line if sigma > 0)       # first unstable grid point
        model = build_model(apply_case(study.base, study.axes, {
            'friction.gamma': 0.0, 'modes.loss_factor(3,1)': eta}))
        gamma_c = critical_value(model, (3, 1), 'friction.gamma', (0.0, 50000.0))
        assert first - step <= gamma_c <= first                 # within one grid step
        tabled = {as_float(r['critical_friction.gamma_3_1']) for r in rows
                  if as_float(r['modes.loss_factor(3,1)']) == eta}
        assert tabled == {gamma_c}
        boundary.append(gamma_c)
    assert np.all(np.diff(boundary) > 0)                        # rises with eta
    leading = {r['leading_mode'] for r in rows if as_float(r['leading_growth_rate_per_s']) > 0}
    assert leading == {'(3,1)'}


def test_failed_and_diverged_cases_are_rows_not_crashes(capsys, tmp_path):
    spec = tmp_path / 'bad.yaml'
    spec.write_text(f"""base: [{ROOT}/config/fig7c.yaml]
axes:
  disc.inner_radius: [0.01, 0.05]       # 0.05 m > the outer radius: the model is refused
compute: {{simulate: {{duration: 0.06}}}}
""")
    table = tmp_path / 'bad.csv'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', table)
    assert code == 0 and stats['computed'] == 2 and stats['failed'] == 1
    rows = {as_float(r['disc.inner_radius']): r for r in read_table(table)}
    assert rows[0.01]['status'] == 'diverged' and rows[0.01]['sim_status'] == 'diverged'
    assert 'divergence' in rows[0.01]['reason']
    # a blow-up radiates no level worth reporting: empty cells and simulate's note
    assert all(rows[0.01][k] == '' for k in SOUND)
    assert rows[0.01]['sound_note'] == 'no sound levels: the run diverged'
    assert all(rows[0.05][k] == '' for k in SOUND)
    assert rows[0.05]['status'] == 'failed'
    assert 'disc.inner_radius' in rows[0.05]['reason']


def test_progress_bar_shows_cases_and_time_left():
    from squeal_ros.io.progress import Progress
    buf = io.StringIO()
    bar = Progress('sweep', 40, 'cases', stream=buf, force=True, start_done=10)
    time.sleep(0.05)
    bar(20)
    bar.close()
    line = buf.getvalue().strip().split('\r')[-1]
    assert '20/40 cases' in line and 'elapsed' in line and 'left' in line
    assert '--:--' not in line.split('elapsed')[1]


@pytest.mark.parametrize('text,cases', [
    ('design: monte_carlo\nsamples: 60\nseed: 7\naxes:\n'
     '  friction.gamma: {random: uniform, low: 0.0, high: 20000.0}\n'
     '  modes.loss_factor(3,1): {random: loguniform, low: 0.001, high: 0.03}\n'
     'compute: {stability: {}}\n', 60),
    ('axes:\n  friction.gamma: [0.0, 15000.0]\n  modes.loss_factor(3,1): [0.004, 0.03]\n'
     'compute: {simulate: {duration: 0.1}}\n', 4),
])
def test_maps_of_monte_carlo_and_simulate_studies(capsys, tmp_path, text, cases):
    from PIL import Image
    spec = write_spec(tmp_path, text)
    png = tmp_path / 'map.png'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', tmp_path / 't.csv',
                           '--plot', png)
    assert code == 0 and stats['computed'] == cases
    assert Image.open(png).text['Title'] == f'Squeal map: study.yaml, {cases} cases'
    rows = read_table(tmp_path / 't.csv')
    if 'sim_status' in rows[0]:        # gamma 0 is quiet, 15000 at eta 0.004 squeals
        status = {(as_float(r['friction.gamma']), as_float(r['modes.loss_factor(3,1)'])):
                  r['sim_status'] for r in rows}
        assert status[(0.0, 0.004)] == 'quiet' and status[(15000.0, 0.004)] == 'squeal'


def test_simulate_rows_carry_the_sound_levels_of_simulate_json(capsys, tmp_path):
    """Each simulate case's levels are simulate --json's for its parameters, to the bit,
    at the receiver of the case's radiation.* values."""
    spec = write_spec(tmp_path, 'axes:\n  crabbing_speed: [3.0e-5, 6.0e-5]\n'
                      '  radiation.distance: [7.5, 15.0]\ncompute: {simulate: {duration: 0.15}}\n')
    table = tmp_path / 't.csv'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', table)
    assert code == 0 and stats['computed'] == 4
    rows = read_table(table)
    assert list(rows[0])[-7:] == ['sim_divergences', *SOUND, 'sound_note', 'run_time_s',
                                  'worker_pid']
    level = {}
    for r in rows:
        assert r['status'] == 'ok' and r['sim_status'] == 'squeal' and r['sound_note'] == ''
        assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.15',
                     '-p', f"crabbing_speed:={r['crabbing_speed']}",
                     '-p', f"radiation.distance:={r['radiation.distance']}", '--json']) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc['receiver']['distance_m'] == as_float(r['radiation.distance'])
        for k in SOUND:
            assert as_float(r[k]) == doc[k], (k, r[k], doc[k])
        level[as_float(r['crabbing_speed']), as_float(r['radiation.distance'])] = r
    for V in (3.0e-5, 6.0e-5):       # twice the distance: 6.02 dB less, the same power
        near, far = level[V, 7.5], level[V, 15.0]
        assert as_float(near['sound_pressure_level_db']) - as_float(
            far['sound_pressure_level_db']) == pytest.approx(20 * np.log10(2), abs=1e-9)
        assert near['sound_power_level_db'] == far['sound_power_level_db']
    # louder at the larger crabbing speed (a larger limit cycle)
    assert as_float(level[6.0e-5, 7.5]['sound_level_dba']) > \
        as_float(level[3.0e-5, 7.5]['sound_level_dba']) + 3


def test_the_map_of_sound_level_dba_is_drawn(capsys, tmp_path):
    """--plot-value sound_level_dba colours the map by dB(A); refused with one line,
    before any case, where the study has no simulate (or no --plot)."""
    from PIL import Image
    spec = write_spec(tmp_path, 'axes:\n  crabbing_speed: [1.0e-5, 3.0e-5, 6.0e-5]\n'
                      '  modes.loss_factor(3,1): [0.004, 0.012]\n'
                      'compute: {simulate: {duration: 0.15}}\n')
    table, dba, level = tmp_path / 't.csv', tmp_path / 'dba.png', tmp_path / 'level.png'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', table, '--plot', dba,
                           '--plot-value', 'sound_level_dba')
    assert code == 0 and stats['computed'] == 6 and stats['plot'] == str(dba)
    assert Image.open(dba).text['Title'] == 'Squeal map: study.yaml, 6 cases'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', table, '--plot', level)
    assert code == 0 and stats['computed'] == 0           # the default colours sim_level_db
    a = np.asarray(Image.open(dba).convert('RGB'), float)
    b = np.asarray(Image.open(level).convert('RGB'), float)
    assert a.shape == b.shape and np.mean(np.any(a != b, axis=2)) > 0.05   # other colours
    rows = read_table(table)
    quiet = [r for r in rows if r['sim_status'] == 'quiet']
    assert quiet and all(as_float(r['sound_level_dba']) < -100 for r in quiet)
    stab = write_spec(tmp_path, GRID, 'stab.yaml')
    for args, words in ((['--plot', tmp_path / 'm.png', '--plot-value', 'sound_level_dba'],
                         ['--plot-value', 'sound_level_dba', 'compute: simulate']),
                        (['--plot', tmp_path / 'm.png', '--plot-value', 'loudness'],
                         ['--plot-value', "'loudness'", 'allowed', 'sound_level_dba']),
                        (['--plot-value', 'sound_level_dba'], ['--plot-value', '--plot'])):
        out = tmp_path / 'refused.csv'
        code, _, err = sweep(capsys, stab, '--workers', 1, '--out', out, *args)
        line, = err.strip().splitlines()
        assert code == 2 and all(w in line for w in words), line
        assert not out.exists()
