"""Quantities with units (squeal_ros.params.units)."""
import math

import pytest

from squeal_ros.params import ParameterError
from squeal_ros.params.units import parse_quantity


@pytest.mark.parametrize('text, kind, si', [
    ('15km/h', 'speed', 15 / 3.6), ('4.2m/s', 'speed', 4.2), ('25m', 'length', 25.0),
    ('0.025km', 'length', 25.0), ('300 mm', 'length', 0.3), ('40kN', 'force', 4e4),
    ('1.5e3 N', 'force', 1500.0), ('.5m', 'length', 0.5)])
def test_accepted_forms(text, kind, si):
    assert parse_quantity(text, kind, '--x') == pytest.approx(si, rel=1e-15)


def test_inf_and_bare_numbers():
    assert parse_quantity('inf', 'length', '--radius', allow_inf=True) == math.inf
    assert parse_quantity(0.33, 'length', 'wheel.rolling_radius', bare_si=True) == 0.33
    assert parse_quantity('0.33', 'length', 'wheel.rolling_radius', bare_si=True) == 0.33


@pytest.mark.parametrize('value, kind, says', [
    ('15', 'speed', "'15' has no unit"), (15, 'speed', 'has no unit'),
    ('15 kmh', 'speed', "unit 'kmh' is not a speed unit"),
    ('15km', 'speed', "unit 'km' is not a speed unit"), ('fast', 'speed', 'is not a speed'),
    ('25m/s', 'length', 'is not a length unit'), ('inf', 'length', 'has no unit'),
    ('nan m', 'length', 'is not a length'), (True, 'force', 'is not a force')])
def test_refused_forms_in_one_line(value, kind, says):
    with pytest.raises(ParameterError) as err:
        parse_quantity(value, kind, '--x')
    text = str(err.value)
    assert text.startswith('--x: ') and says in text and 'allowed: ' in text
    assert '\n' not in text


def test_the_command_refuses_in_one_line(capsys):
    from squeal_ros.cli import main
    for args, says in ((['--radius', '25', '--speed', '15km/h'], "--radius: '25' has no unit"),
                       (['--radius', '25m', '--speed', '15kph'], "unit 'kph'"),
                       (['--radius=-25m', '--speed', '15km/h'], '--radius')):
        assert main(['assess', 'config/vehicles/tram_table.yaml', *args]) == 2
        err = capsys.readouterr().err
        assert says in err and len(err.strip().splitlines()) == 1
