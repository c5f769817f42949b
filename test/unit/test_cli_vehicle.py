"""``vehicle.file`` in the ``squeal`` commands: the wheel, load and contact a vehicle
file sets replace the params' own, as the wheel node applies them at configure; a bad
file and an operating point that overdamps a mode are one line each; the wheel's own
parameters (``block_duration``) are read, not dropped."""
import json
from types import SimpleNamespace

import numpy as np
import pytest

from squeal_ros.cli.common import block_duration, params_of
from squeal_ros.model.system import build_model
from squeal_ros.params.paramfile import resolve
from squeal_ros.params.vehicle import vehicle_file_params

from helpers import ROOT, config, one_line, run_cli

TRAM = f'{ROOT}/config/vehicles/tram_example.yaml'


def test_modes_of_a_vehicle_file_are_its_wheels(capsys):
    code, out, _ = run_cli(capsys, 'modes', '--params-file', config('wheel.yaml'), '-p',
                           f'vehicle.file:={TRAM}', '--json')
    assert code == 0
    listed = np.array([r['frequency_hz'] for r in json.loads(out)['modes']])
    own = build_model({**resolve([config('wheel.yaml')]), **vehicle_file_params(TRAM)})
    assert own.modes.family is not None                  # the tram's FE wheel
    assert np.allclose(listed, own.modes.frequency_hz, rtol=1e-12)
    lab = build_model(resolve([config('wheel.yaml')]))
    assert len(listed) != len(lab.modes.frequency_hz)     # not the lab disc's 5 modes


def test_the_vehicle_replaces_the_params_own_values():
    args = SimpleNamespace(params_file=[config('wheel.yaml')],
                           param=[f'vehicle.file:={TRAM}', 'friction.law:=stick_slip'])
    values = params_of(args)
    for name, value in vehicle_file_params(TRAM).items():
        assert values[name] == value, name
    assert values['friction.law'] == 'polach'


def test_a_bad_vehicle_file_is_one_line_naming_it(capsys, tmp_path):
    code, _, err = run_cli(capsys, 'modes', '-p', f'vehicle.file:={tmp_path}/none.yaml')
    assert code == 2
    assert one_line(err).startswith('squeal: error: vehicle.file: ')
    assert 'none.yaml' in err


def test_stability_where_the_slope_overdamps_a_mode_is_one_line(capsys):
    """The tram at the default crabbing speed: the creep law's slope at v* = 0 overdamps
    the modes, so the eigenvalues cannot be paired with them."""
    code, _, err = run_cli(capsys, 'stability', '-p', f'vehicle.file:={TRAM}')
    assert code == 2
    line = one_line(err)
    assert 'overdamps a mode' in line and 'operation.*' in line


@pytest.mark.parametrize('given, expected', [([], 0.01), (['block_duration:=0.02'], 0.02)])
def test_the_block_duration_of_the_params_is_read(given, expected):
    args = SimpleNamespace(params_file=[config('wheel.yaml')], param=given)
    assert block_duration(args) == expected
