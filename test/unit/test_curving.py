"""Operating conditions -> angle of attack, crabbing speed, creepage (curving.py)."""
import math

import pytest

from squeal_ros.model import build_model
from squeal_ros.model.curving import (
    angle_of_attack,
    curve_point,
    law_range_note,
    operating_point,
    rig_point,
)
from squeal_ros.model.law_validity import stick_slip_diverges
from squeal_ros.params import ParameterError, defaults


def test_rigid_bogie_hand_computed_cases():
    # trailing axle radial: leading psi = atan(L/R); L = 2.5 m, R = 100 m
    assert angle_of_attack(100.0, 2.5) == pytest.approx(math.atan(0.025))
    assert angle_of_attack(100.0, 2.5, axle='trailing') == 0.0
    # symmetric chord position: psi = asin(L/2R) = asin(0.0125), trailing the other way
    assert angle_of_attack(100.0, 2.5, position='symmetric') == pytest.approx(
        0.012500325540, rel=1e-9)
    assert angle_of_attack(100.0, 2.5, position='symmetric', axle='trailing') == \
        pytest.approx(-0.012500325540, rel=1e-9)
    # radial steering removes crabbing; straight track has none
    assert angle_of_attack(100.0, 2.5, bogie='radial') == 0.0
    assert angle_of_attack(math.inf, 2.5) == 0.0
    # independent wheels in an unsteered frame: same yaw as the rigid bogie
    assert angle_of_attack(50.0, 2.0, bogie='independent') == angle_of_attack(50.0, 2.0)


def test_crabbing_speed_and_creepage():
    # U = 5 m/s, R = 100 m, L = 2.5 m: V = 5 sin(atan(0.025)) = 0.124961 m/s
    op = curve_point(5.0, 100.0, 2.5)
    assert op.crabbing_speed == pytest.approx(5 * 0.025 / math.sqrt(1 + 0.025 ** 2))
    assert op.creepage == pytest.approx(op.crabbing_speed / 5.0)
    assert op.rolling_speed == 5.0
    # halving the speed halves V; doubling R about halves it (Section 6 of the paper)
    assert curve_point(2.5, 100.0, 2.5).crabbing_speed == pytest.approx(op.crabbing_speed / 2)
    assert curve_point(5.0, 200.0, 2.5).crabbing_speed / op.crabbing_speed == \
        pytest.approx(0.5, rel=1e-3)
    # outer and inner wheel: U_0 (R +- h)/R, same angle of attack
    outer = curve_point(5.0, 100.0, 2.5, wheel='outer', half_gauge=0.75)
    inner = curve_point(5.0, 100.0, 2.5, wheel='inner', half_gauge=0.75)
    assert outer.rolling_speed == pytest.approx(5.0375)
    assert inner.rolling_speed == pytest.approx(4.9625)
    assert outer.creepage == pytest.approx(inner.creepage)


def test_turn_table_rig():
    # r_t = 0.2 m, Omega = 1 rad/s: U = 0.2 m/s; alpha = 2.5e-4 rad -> V = 50 um/s
    op = rig_point(0.2, 1.0, 2.5e-4)
    assert op.rolling_speed == pytest.approx(0.2)
    assert op.crabbing_speed == pytest.approx(0.2 * math.sin(2.5e-4))
    assert op.crabbing_speed == pytest.approx(50e-6, rel=1e-6)


def test_operation_parameters_set_v_and_the_rolling_speed():
    values = {'operation.mode': 'rig', 'operation.rig_radius': 0.2,
              'operation.rig_angular_speed': 1.0, 'operation.rig_misalignment': 2.5e-4,
              'friction.law': 'creep_curve'}
    model = build_model(values)
    assert model.crabbing_speed == pytest.approx(50e-6, rel=1e-6)
    assert model.params['friction.rolling_speed'] == pytest.approx(0.2)
    assert model.friction.coeffs[1] == pytest.approx(0.2)          # creep curve's U
    # unset: V as given
    assert build_model({'crabbing_speed': 3e-5}).crabbing_speed == 3e-5
    assert operating_point(defaults('model')) is None


@pytest.mark.parametrize('values, name', [
    ({'operation.mode': 'curve', 'operation.curve_radius': 100.0, 'operation.wheelbase': 2.5},
     'operation.speed'),
    ({'operation.mode': 'curve', 'operation.speed': 5.0, 'operation.wheelbase': 2.5},
     'operation.curve_radius'),
    ({'operation.mode': 'curve', 'operation.speed': 5.0, 'operation.curve_radius': 100.0},
     'operation.wheelbase'),
    ({'operation.mode': 'rig', 'operation.rig_angular_speed': 1.0}, 'operation.rig_radius'),
    ({'operation.mode': 'curve', 'operation.speed': 5.0, 'operation.curve_radius': 1.0,
      'operation.wheelbase': 2.5, 'operation.position': 'symmetric'}, 'operation.wheelbase'),
])
def test_missing_or_impossible_conditions_are_refused(values, name):
    with pytest.raises(ParameterError) as err:
        build_model(values)
    assert err.value.name == name
    assert 'allowed' in str(err.value) and '\n' not in str(err.value)


def test_law_validity():
    assert law_range_note('linear', 1e-3) is not None
    assert law_range_note('coulomb', 0.1) is None
    base = build_model({})
    assert not stick_slip_diverges(base, 50e-6)
    assert stick_slip_diverges(base, 0.01)


def test_stability_warns_like_simulate_when_operation_gives_v_beyond_the_law(capsys):
    from squeal_ros.cli import main
    full_size = ['-p', 'operation.mode:=curve', '-p', 'operation.speed:=5', '-p',
                 'operation.curve_radius:=100', '-p', 'operation.wheelbase:=2.5']
    assert main(['stability'] + full_size) == 0
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'stick_slip diverges at V = 0.125 m/s' in err
    assert main(['stability']) == 0
    assert capsys.readouterr().err == ''


def test_longitudinal_creepage_of_a_rigid_axle():
    """Rigid axle: |s_x| = h/R (0.75/25 = 3 %), both wheels; independent wheels: 0."""
    from squeal_ros.model.curving import longitudinal_creepage
    for wheel in ('outer', 'inner'):
        op = curve_point(4.17, 25.0, 1.8, wheel=wheel, half_gauge=0.75)
        assert op.longitudinal_creepage == pytest.approx(0.03, rel=1e-12)
    assert curve_point(4.17, 25.0, 1.8, bogie='independent',
                       half_gauge=0.75).longitudinal_creepage == 0.0
    assert longitudinal_creepage(25.0, 0.75, 'radial') == pytest.approx(0.03)
    assert longitudinal_creepage(math.inf, 0.75, 'rigid') == 0.0
    values = {'operation.mode': 'curve', 'operation.speed': 4.17, 'operation.curve_radius': 50.0,
              'operation.wheelbase': 1.8, 'operation.half_gauge': 0.75}
    assert build_model(values).params['friction.longitudinal_creepage'] == pytest.approx(0.015)
    values['operation.bogie'] = 'independent'
    assert build_model(values).params['friction.longitudinal_creepage'] == 0.0


@pytest.mark.parametrize('position', ['trailing_radial', 'symmetric'])
@pytest.mark.parametrize('bogie', ['rigid', 'radial', 'independent'])
def test_one_geometry_check_for_every_bogie(position, bogie):
    """A wheelbase longer than the curve's diameter is refused, with the criterion."""
    with pytest.raises(ParameterError) as err:
        angle_of_attack(0.5, 1.8, bogie=bogie, position=position)
    assert err.value.name == 'operation.wheelbase' and 'L <= 2R' in str(err.value)
    assert angle_of_attack(0.9, 1.8, bogie=bogie, position=position) is not None


def test_small_angle_warning(capsys):
    from squeal_ros.cli import main
    from squeal_ros.model.curving import geometry_note
    assert geometry_note(0.099) is None and geometry_note(-0.101) is not None
    args = ['curving', '-p', 'operation.mode:=curve', '-p', 'operation.speed:=4.0',
            '-p', 'operation.wheelbase:=1.8', '-p', 'friction.law:=coulomb']
    assert main(args + ['-p', 'operation.curve_radius:=10.0']) == 0        # psi = 178 mrad
    err = capsys.readouterr().err
    assert 'small-angle range of creep theory' in err and len(err.strip().splitlines()) == 1
    assert main(args + ['-p', 'operation.curve_radius:=25.0']) == 0        # psi = 72 mrad
    assert capsys.readouterr().err == ''
    assert main(args + ['-p', 'operation.curve_radius:=0.5']) == 2         # L > 2R
    assert 'L <= 2R' in capsys.readouterr().err
