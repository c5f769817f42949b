"""squeal assess and the vehicle file (studies/assess.py, params/vehicle.py, cli/assess.py)."""
import json
import math
import os
import time

import pytest

from squeal_ros.cli import main
from squeal_ros.model import build_model
from squeal_ros.params import ParameterError
from squeal_ros.params.vehicle import load_vehicle, vehicle_params
from squeal_ros.studies.assess import speed_measure

from helpers import ROOT, decay_ratio, measured_params

TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_table.yaml')
U15 = 15 / 3.6


@pytest.fixture(scope='module')
def tight(tmp_path_factory):
    return _assess(['--radius', '25m', '--speed', '15km/h'])


def _assess(args):
    import contextlib
    import io
    out = io.StringIO()
    started = time.perf_counter()
    with contextlib.redirect_stdout(out):
        assert main(['assess', TRAM, *args, '--json']) == 0
    result = json.loads(out.getvalue())
    result['_wall'] = time.perf_counter() - started
    return result


def test_tight_curve_squeals_with_its_mode_level_and_json_keys(tight):
    for key in ('squeal', 'frequency_hz', 'mode', 'growth_rate_per_s', 'sound_level_dba',
                'measures'):
        assert key in tight
    assert tight['squeal'] is True
    assert set(tight['mode']) >= {'m', 'n', 'family'}
    assert tight['unstable_modes'] and tight['growth_rate_per_s'] > 0
    assert tight['frequency_hz'] > 0 and 40 < tight['sound_level_dba'] < 200
    assert tight['leaves_out'].startswith('rail dynamics, vertical-lateral coupling, rolling noise')
    # the limit cycle's mode is one the stability analysis finds growing
    grows = {(u['m'], u['n']) for u in tight['unstable_modes']}
    assert (tight['mode']['m'], tight['mode']['n']) in grows
    # the run itself: sustained, not a ring-down
    params = load_vehicle(TRAM).at(25.0, U15)
    assert decay_ratio(params) > 0.9


def test_large_radius_is_quiet():
    quiet = _assess(['--radius', '0.2km', '--speed', '15km/h'])
    assert quiet['squeal'] is False and quiet['measures'] == []
    assert quiet['max_growth_rate_per_s'] < 0 and quiet['sound_level_dba'] is None
    assert decay_ratio(load_vehicle(TRAM).at(200.0, U15)) < 0.5


def test_each_measure_applied_is_quiet(tight):
    """Every measure the command reports, applied here in a run of our own, rings down."""
    vehicle = load_vehicle(TRAM)
    names = {m['measure'] for m in tight['measures']}
    assert names == {'radius', 'speed', 'friction_set', 'loss_factor'}
    for m in tight['measures']:
        if m['value'] == 'none':
            continue
        assert m['check']['quiet'] is True
        if m['measure'] == 'radius':
            assert 25.0 < m['value'] < m['applied'] <= 2000.0
        elif m['measure'] == 'speed':
            lo, hi = m['value'][0]
            assert lo <= m['applied'] <= hi
        assert decay_ratio(measured_params(vehicle, m, 25.0, U15)) < 0.5, m['measure']


def test_a_measure_that_does_not_exist_is_none(capsys):
    from squeal_ros.cli.assess import _measure_line
    vehicle = load_vehicle(TRAM)
    m = speed_measure(vehicle, 25.0, U15, speed_range=(20 / 3.6, 80 / 3.6))
    assert m['value'] == 'none' and m['searched'] == [20 / 3.6, 80 / 3.6]
    assert 'check' not in m
    assert _measure_line(m).endswith('none from 20 km/h to 80 km/h')
    # and it does squeal there, at both ends of the range searched
    for U in (20 / 3.6, 80 / 3.6):
        assert decay_ratio(vehicle.at(25.0, U)) > 0.9


def test_text_answer_and_time(capsys):
    started = time.perf_counter()
    assert main(['assess', TRAM, '--radius', '25m', '--speed', '15km/h']) == 0
    wall = time.perf_counter() - started
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith('squeal: YES')
    assert any(line.strip().startswith('radius:') for line in out)
    assert out[-1].startswith('the model leaves out: rail dynamics')
    assert wall < 40.0          # target 20 s on 2 idle cores; the tests share them


def test_the_wheel_rule_and_the_vehicle_file(tmp_path):
    vehicle = load_vehicle(TRAM)
    assert (vehicle.axle, vehicle.side) == ('leading', 'inner')
    flat = vehicle_params(TRAM, radius=25.0, speed=U15)
    assert flat['friction.law'] == 'polach' and flat['friction.normal_load'] == 4e4
    assert flat['operation.wheel'] == 'inner' and flat['radiation.distance'] == 7.5
    assert flat['contact.rail_head_radius'] == pytest.approx(0.3)
    assert flat['modes.source'] == 'table'          # from the wheel file, relative to it
    assert build_model(flat).params['friction.longitudinal_creepage'] == 0.0   # independent
    text = open(TRAM, encoding='utf-8').read()
    outer = tmp_path / 'outer.yaml'
    outer.write_text(text.replace('side: inner', 'side: outer').replace(
        'file: tram_table_wheel.yaml', f'file: {os.path.abspath(os.path.dirname(TRAM))}/'
        'tram_table_wheel.yaml'))
    assert 'flange contact' in load_vehicle(str(outer)).flange_note(25.0)
    assert vehicle.flange_note(25.0) is None


@pytest.mark.parametrize('edit, says', [
    (('load: 40kN', 'load: 40kph'), "unit 'kph' is not a force unit"),
    (('wheelbase: 1.8m', 'wheelbase: 1.8'), None),                    # SI number: accepted
    (('set: dry', 'set: icy'), "'icy' is not a friction set; allowed: dry, wet"),
    (('side: inner', 'side: middle'), "wheel.side 'middle'; allowed: inner, outer"),
    (('    head_radius: 300mm\n', ''), 'rail.head_radius is missing'),
    (('file: tram_table_wheel.yaml', 'file: nowhere.yaml'), 'cannot read the wheel file'),
])
def test_vehicle_file_refusals_in_one_line(tmp_path, edit, says):
    text = open(TRAM, encoding='utf-8').read()
    assert edit[0] in text
    path = tmp_path / 'v.yaml'
    wheel = os.path.abspath(os.path.join(os.path.dirname(TRAM), 'tram_table_wheel.yaml'))
    path.write_text(text.replace(*edit).replace('file: tram_table_wheel.yaml', f'file: {wheel}'))
    if says is None:
        assert load_vehicle(str(path)).params['operation.wheelbase'] == 1.8
        return
    with pytest.raises(ParameterError) as err:
        load_vehicle(str(path))
    assert says in str(err.value) and '\n' not in str(err.value)


def test_own_friction_set_needs_its_source(tmp_path):
    text = open(TRAM, encoding='utf-8').read()
    wheel = os.path.abspath(os.path.join(os.path.dirname(TRAM), 'tram_table_wheel.yaml'))
    text = text.replace('file: tram_table_wheel.yaml', f'file: {wheel}')
    path = tmp_path / 'v.yaml'
    path.write_text(text.replace('    set: dry', '    set: mine\n    sets:\n      mine: '
                                 '{mu0: 0.5, A: 0.4, B: 0.6, k_A: 1.0, k_S: 0.4}'))
    with pytest.raises(ParameterError) as err:
        load_vehicle(str(path))
    assert 'lacks source' in str(err.value)
    path.write_text(text.replace('    set: dry', '    set: mine\n    sets:\n      mine: '
                                 '{mu0: 0.5, A: 0.4, B: 0.6, k_A: 1.0, k_S: 0.4, source: test}'))
    v = load_vehicle(str(path))
    assert v.params['friction.polach_mu0'] == 0.5 and 'mine' in v.friction_sets
    assert math.isclose(v.with_friction('wet')['friction.polach_mu0'], 0.3)


def test_straight_track_is_quiet():
    straight = _assess(['--radius', 'inf', '--speed', '15km/h'])
    assert straight['squeal'] is False and straight['radius_m'] is None
    assert straight['conditions']['crabbing_speed_m_per_s'] == 0.0
    assert straight['max_growth_rate_per_s'] < 0


def test_flange_contact_and_small_angle_are_warned(tmp_path):
    from squeal_ros.studies.assess import assess
    wheel = os.path.abspath(os.path.join(os.path.dirname(TRAM), 'tram_table_wheel.yaml'))
    path = tmp_path / 'outer.yaml'
    path.write_text(open(TRAM, encoding='utf-8').read().replace('side: inner', 'side: outer')
                    .replace('file: tram_table_wheel.yaml', f'file: {wheel}'))
    outer = assess(load_vehicle(str(path)), 25.0, U15, measures=False)
    assert any('flange contact' in w for w in outer['warnings'])
    tight = assess(load_vehicle(TRAM), 10.0, U15, measures=False)      # psi = 178 mrad
    assert any('small-angle range of creep theory' in w for w in tight['warnings'])
    assert not any('flange' in w for w in tight['warnings'])


def test_a_measure_whose_checking_run_is_not_quiet_says_it_is_not_confirmed():
    from squeal_ros.cli.assess import _measure_line
    m = {'measure': 'speed', 'unit': 'm/s', 'searched': [1 / 3.6, 80 / 3.6],
         'value': [[54 / 3.6, 80 / 3.6]], 'applied': 67 / 3.6}
    assert _measure_line({**m, 'check': {'quiet': True}}).endswith('checked at 67 km/h: quiet)')
    line = _measure_line({**m, 'check': {'quiet': False}})
    assert 'NOT quiet: the measure is not confirmed' in line
