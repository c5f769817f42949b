"""``squeal assess`` of the tram example on its FE wheel (config/vehicles/tram_example.yaml):
squeal in a tight curve, quiet in a large one, each measure checked by a run of our own,
a measure that does not exist, and the axle-coupled modes flagged."""
import contextlib
import io
import json
import os
import re
import time

import numpy as np
import pytest

from squeal_ros.cli import main
from squeal_ros.model import build_model
from squeal_ros.params import ParameterError
from squeal_ros.params.vehicle import load_vehicle
from squeal_ros.studies.assess import speed_measure, with_loss_factor

from helpers import ROOT, decay_ratio, measured_params

TRAM = os.path.join(ROOT, 'config', 'vehicles', 'tram_example.yaml')
U15 = 15 / 3.6


def _assess(*args):
    out = io.StringIO()
    started = time.perf_counter()
    with contextlib.redirect_stdout(out):
        assert main(['assess', TRAM, *args]) == 0
    return out.getvalue(), time.perf_counter() - started


@pytest.fixture(scope='module')
def vehicle():
    v = load_vehicle(TRAM)
    build_model(v.at(25.0, U15))          # the FE solve, cached on disk after the first run
    return v


@pytest.fixture(scope='module')
def tight(vehicle):
    text, wall = _assess('--radius', '25m', '--speed', '15km/h', '--json')
    result = json.loads(text)
    result['_wall'] = wall
    return result


def test_tight_curve_squeals_in_a_mode_stability_finds_growing(tight, vehicle):
    for key in ('squeal', 'frequency_hz', 'mode', 'growth_rate_per_s', 'sound_level_dba',
                'measures'):
        assert key in tight
    assert tight['squeal'] is True
    assert tight['mode']['family'] in ('axial', 'radial', 'circumferential', 'torsional')
    grows = {(u['m'], u['n']) for u in tight['unstable_modes']}
    assert (tight['mode']['m'], tight['mode']['n']) in grows
    assert tight['growth_rate_per_s'] > 0 and 40 < tight['sound_level_dba'] < 200
    assert decay_ratio(vehicle.at(25.0, U15)) > 0.9          # sustained, not a ring-down
    print(f"assess wall time {tight['_wall']:.1f} s (cached wheel)")
    assert tight['_wall'] < 40.0      # target 20 s on 2 idle cores; the tests share them


def test_axle_coupled_modes_are_flagged(tight):
    """Every mode the answer names says whether it is an m = 0, 1 mode of the clamped bore."""
    assert tight['unstable_modes']
    for u in tight['unstable_modes']:
        assert u['axle_coupled'] is (u['m'] <= 1)
    assert tight['mode']['axle_coupled'] is (tight['mode']['m'] <= 1)
    named = tight['mode']['axle_coupled'] or any(u['axle_coupled']
                                                 for u in tight['unstable_modes'])
    assert (tight['axle_coupled_note'] is not None) is named


def test_text_marks_axle_coupled_modes(vehicle):
    text, _ = _assess('--radius', '25m', '--speed', '15km/h')
    lines = text.splitlines()
    grow = next(line for line in lines if line.strip().startswith('stability:'))
    listed = re.findall(r'\((\d+),(\d+)\)(\*?) ', grow)
    assert listed
    for m, _n, star in listed:
        assert (star == '*') is (int(m) <= 1)
    cycle = next(line for line in lines if line.strip().startswith('limit cycle:'))
    assert ('axle-coupled' in cycle) is ('(m=0,' in cycle or '(m=1,' in cycle)
    note = [line for line in lines if line.strip().startswith('* axle-coupled:')]
    assert bool(note) is (any(star for *_, star in listed) or 'axle-coupled' in cycle)


def test_without_axle_coupled_modes_no_mode_below_m2(vehicle):
    """``--m-min 2`` (wheel.m_min) leaves the m = 0, 1 modes out of the modal set."""
    params = {**vehicle.at(25.0, U15), 'wheel.m_min': 2}
    model = build_model(params)
    assert model.modes.m.min() >= 2
    full = build_model(vehicle.at(25.0, U15))
    assert len(model.modes) == int(np.sum(full.modes.m >= 2))
    text, _ = _assess('--radius', '25m', '--speed', '15km/h', '--m-min', '2', '--json')
    result = json.loads(text)
    assert all(u['m'] >= 2 and not u['axle_coupled'] for u in result['unstable_modes'])
    assert result['modes_m_min'] == 2
    with pytest.raises(ParameterError, match='wheel.m_min'):
        build_model({**params, 'wheel.m_min': 9})


def test_large_radius_is_quiet(vehicle):
    text, _ = _assess('--radius', '2km', '--speed', '15km/h', '--json')
    quiet = json.loads(text)
    assert quiet['squeal'] is False and quiet['measures'] == []
    assert quiet['max_growth_rate_per_s'] < 0 and quiet['sound_level_dba'] is None
    assert decay_ratio(vehicle.at(2000.0, U15)) < 0.5


def test_each_measure_applied_is_quiet(tight, vehicle):
    """Every measure the command reports, applied here in a run of our own, rings down."""
    assert {m['measure'] for m in tight['measures']} == {'radius', 'speed', 'friction_set',
                                                         'loss_factor'}
    for m in tight['measures']:
        if m['value'] == 'none':
            continue
        assert m['check']['quiet'] is True
        if m['measure'] == 'radius':
            assert 25.0 < m['value'] < m['applied'] <= 2000.0
        elif m['measure'] == 'speed':
            lo, hi = max(m['value'], key=lambda iv: iv[1] - iv[0])
            assert lo <= m['applied'] <= hi
        assert decay_ratio(measured_params(vehicle, m, 25.0, U15)) < 0.5, m['measure']


def test_a_measure_reported_none_squeals_across_its_range(tight, vehicle):
    """Each measure that is ``none`` squeals at both ends of the range it searched."""
    for m in tight['measures']:
        if m['value'] != 'none':
            continue
        if m['measure'] == 'radius':
            cases = [vehicle.at(R, U15) for R in m['searched']]
        elif m['measure'] == 'speed':
            cases = [vehicle.at(25.0, U) for U in m['searched']]
        elif m['measure'] == 'friction_set':
            cases = [vehicle.at(25.0, U15, **vehicle.with_friction(n)) for n in m['searched']]
        else:
            cases = [with_loss_factor(vehicle.at(25.0, U15), m['searched'][1])]
        for params in cases:
            assert decay_ratio(params) > 0.9, m['measure']


def test_speed_none_in_a_range_where_it_squeals(vehicle):
    from squeal_ros.cli.assess import _measure_line
    m = speed_measure(vehicle, 25.0, U15, speed_range=(12 / 3.6, 18 / 3.6))
    assert m['value'] == 'none' and 'check' not in m
    assert _measure_line(m).endswith('none from 12 km/h to 18 km/h')
    for U in (12 / 3.6, 18 / 3.6):
        assert decay_ratio(vehicle.at(25.0, U)) > 0.9
