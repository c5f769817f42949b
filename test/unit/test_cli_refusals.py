"""The command line refuses bad input in one line before any work: params files,
unset mode inputs, ROS arguments outside ``--ros-args``, demo arguments; the grid and map
edges; only ``squeal`` on the venv's PATH."""
import os
import sys

import pytest

from squeal_ros.cli import main as cli_main
from squeal_ros.nodes import demo as demo_mod
from squeal_ros.params import resolve

from helpers import config, one_line, run_cli, write


def test_a_params_file_that_is_not_utf8_is_named(capsys, tmp_path):
    bad = tmp_path / 'latin1.yaml'
    bad.write_bytes(b'wheel:\n  ros__parameters:\n    friction.gamma: 1.0  # \xe9t\xe9\n')
    code, _, err = run_cli(capsys, 'stability', '--params-file', str(bad))
    assert code == 2 and err.count('\n') == 1
    assert f'--params-file: {bad} is not a text (UTF-8) file' in err


@pytest.mark.parametrize('mode, missing', [('curve', 'operation.speed'),
                                           ('rig', 'operation.rig_radius')])
def test_a_mode_input_left_unset_says_not_set(capsys, mode, missing):
    code, _, err = run_cli(capsys, 'curving', '-p', f'operation.mode:={mode}')
    assert code == 2
    assert err == f'squeal: error: {missing}: not set (needed for mode {mode}); ' \
        f'allowed: (0, inf) {"m/s" if missing == "operation.speed" else "m"}\n'
    code, _, err = run_cli(capsys, 'curving', '-p', 'operation.mode:=curve',
                           '-p', 'operation.speed:=10', '-p', 'operation.wheelbase:=2')
    assert 'operation.curve_radius: not set (needed for mode curve)' in err


def test_grid_axis_values_are_the_decimals_meant():
    from squeal_ros.studies.spec import _axis_values
    values, _ = _axis_values('axes: crabbing_speed', {'linspace': [0.0, 1e-4, 6]}, 'grid',
                             None, None)
    assert [repr(float(v)) for v in values] == ['0.0', '2e-05', '4e-05', '6e-05', '8e-05',
                                                '0.0001']
    values, _ = _axis_values('axes: x', {'logspace': [1e-5, 1e-3, 3]}, 'grid', None, None)
    assert [repr(float(v)) for v in values] == ['1e-05', '0.0001', '0.001']


def test_the_map_boundary_stands_out_on_both_colour_maps():
    """The quiet cases take the lowest colour of 'magma' (black): a black boundary line
    vanished there."""
    from matplotlib import colormaps
    from matplotlib.colors import to_rgb

    from squeal_ros.studies import squeal_map as M

    def luminance(c):
        return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
    line, edge = luminance(to_rgb(M.BOUNDARY_COLOR)), luminance(to_rgb(M.BOUNDARY_EDGE))
    for name, x in (('magma', 0.0), ('magma', 1.0), ('RdBu_r', 0.0), ('RdBu_r', 1.0),
                    ('RdBu_r', 0.5)):
        bg = luminance(colormaps[name](x))
        assert max(abs(line - bg), abs(edge - bg)) > 0.5, (name, x)


def test_the_venv_puts_only_squeal_on_path():
    bindir = os.path.dirname(sys.executable)
    assert os.access(os.path.join(bindir, 'squeal'), os.X_OK)
    for name in ('wheel', 'spectrum', 'controller', 'demo', 'record', 'route', 'view'):
        assert not os.path.exists(os.path.join(bindir, name)), name


@pytest.fixture
def no_ros(monkeypatch):
    """Refusals before ROS starts: rclpy.init must not be reached."""
    import rclpy

    def fail(*a, **k):
        raise AssertionError('rclpy.init was called: the node started')
    monkeypatch.setattr(rclpy, 'init', fail)


def test_cli_names_the_closest_parameter_too(capsys):
    assert cli_main(['simulate', '--duration', '0.01', '-p', 'frction.gamma:=1']) == 2
    assert 'frction.gamma: no squeal_ros node has this parameter; did you mean ' \
        'friction.gamma?' in one_line(capsys.readouterr().err)


def test_cli_broken_params_file_is_one_line(capsys, tmp_path):
    f = write(tmp_path, 'b.yaml', '/**:\n  ros__parameters:\n    friction: [gamma: 1\n')
    assert cli_main(['simulate', '--duration', '0.01', '--params-file', f]) == 2
    assert 'not valid YAML' in one_line(capsys.readouterr().err)


@pytest.mark.parametrize('args', [['-p', 'friction.gamma:=2000.0'],
                                  ['--params-file', 'config/wheel.yaml']])
def test_ros_arguments_outside_ros_args_are_refused_with_a_hint(no_ros, capsys, args):
    from squeal_ros.nodes.wheel import main
    assert main(['squeal wheel', *args]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"'squeal wheel --ros-args {' '.join(args)}'" in line


def test_start_line_of_a_quiet_model_says_no_unstable_mode():
    from squeal_ros.model import build_model
    from squeal_ros.model.margins import describe
    text = describe(build_model(resolve([config('wheel.yaml')], ['friction.gamma:=1000.0'])))
    assert text == ('law stick_slip, gamma 1000 N s/m, V 5e-05 m/s; no unstable mode: mode '
                    '(3,1) grows only for dF/dv > 3722.8 N s/m at the operating point (quiet '
                    'unless excited)')


# --------------------------------------------------------------- 2. one line, no traceback
@pytest.mark.parametrize('case', ['broken', 'missing', 'no_section', 'empty_value', 'null',
                                  'mixed'])
def test_broken_params_input_is_one_line_before_ros_starts(no_ros, capsys, tmp_path, case):
    from squeal_ros.nodes.wheel import main
    files = {'broken': '/**:\n  ros__parameters:\n    friction: [gamma: 1\n',
             'no_section': 'wheel:\n  ros__parameter:\n    a: 1\n',
             'null': '/**:\n  ros__parameters:\n    friction:\n      gamma:\n'}
    if case == 'empty_value':
        args, want = ['-p', 'friction.gamma:='], 'friction.gamma'
    elif case == 'mixed':       # rcl: "Sequence should be of same type" as a traceback
        args, want = ['-p', 'modes.loss_factor:=[0, 0.07]'], 'mixes integers and decimals'
    elif case == 'missing':
        args, want = ['--params-file', str(tmp_path / 'nope.yaml')], 'nope.yaml'
    else:
        args = ['--params-file', write(tmp_path, f'{case}.yaml', files[case])]
        want = {'broken': 'line 4', 'no_section': 'ros__parameters',
                'null': 'friction.gamma'}[case]
    assert main(['squeal wheel', '--ros-args', *args]) == 2
    assert want in one_line(capsys.readouterr().err)


@pytest.mark.parametrize('args, name', [
    (['--duration', '0'], '--duration'),
    (['--duration', '-5'], '--duration'),
    (['--control-on', '5', '--control-off', '2'], '--control-off'),
    (['--plot', '/proc/no/such/dir/x.png'], '--plot'),
    (['--plot', 'run.txt'], '--plot'),
])
def test_demo_refuses_arguments_before_the_run(no_ros, capsys, args, name):
    assert demo_mod.main(['squeal demo', *args]) == 2
    assert one_line(capsys.readouterr().err).startswith(f'demo: invalid argument: {name}:')
