"""Command-line edges, each refused in one line with status 2 or read as meant: --topic of
a run file, a missing or unknown analyze input, a scalar for an array parameter, a
negative value with a unit, an option the subcommand does not have."""
import json

import numpy as np
import pytest

from squeal_ros.params import SPEC_BY_NAME, ParameterError, resolve
from squeal_ros.params.schema import DOUBLE_ARRAY, INT_ARRAY

from helpers import config, one_line, run_cli, write


@pytest.fixture(scope='module')
def run_files(tmp_path_factory):
    """A 0.05 s fig8b run file (.h5) and an .npz of the same velocity."""
    from squeal_ros.cli import main
    from squeal_ros.io.runfile import open_run
    where = tmp_path_factory.mktemp('runs')
    h5, npz = where / 'run.h5', where / 'run.npz'
    assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.05',
                 '--out', str(h5)]) == 0
    with open_run(h5) as run:
        v = run.velocity[:]
        np.savez(npz, t=run.t0 + run.time_step * np.arange(v.size), velocity=v)
    return h5, npz


# ------------------------------------------------------------------ 1. --topic of run files
@pytest.mark.parametrize('topic', ['/squealing', '/nonsense', '/contact_velocity'])
@pytest.mark.parametrize('which', [0, 1])
def test_a_topic_for_a_run_file_is_refused_naming_what_run_files_allow(capsys, run_files,
                                                                       which, topic):
    path = run_files[which]
    code, out, err = run_cli(capsys, 'analyze', str(path), '--topic', topic)
    assert code == 2 and out == ''
    assert one_line(err) == (
        f'squeal: error: --topic {topic}: {path.name} is a run file, which holds one contact '
        'velocity and no topics; allowed for run files: no --topic (it picks the velocity '
        'topic of a recording: a bag directory or an .mcap file)')
    code, out, _ = run_cli(capsys, 'analyze', str(path), '--json')   # without: the verdict
    assert code == 0 and json.loads(out)['status'] == 'squeal'


# ------------------------------------------------------------ 2. missing and unknown inputs
ALLOWED = ('allowed: a run file (.h5 or .hdf5 from squeal simulate --out, or an older .npz) '
           'or a rosbag2 MCAP recording (its directory or an .mcap file in it)')


@pytest.mark.parametrize('name', ['nope.h5', 'nope.npz', 'nope.mcap', 'nope_bag'])
def test_analyze_of_a_missing_path_says_it_does_not_exist(capsys, tmp_path, name):
    path = tmp_path / name
    code, out, err = run_cli(capsys, 'analyze', str(path))
    assert code == 2 and out == ''
    assert one_line(err) == f'squeal: error: {path}: no such file or directory; {ALLOWED}'


def test_open_run_of_a_missing_file_says_it_does_not_exist(tmp_path):
    from squeal_ros.io.runfile import open_run
    with pytest.raises(ValueError) as err:
        open_run(tmp_path / 'nope.h5')
    assert str(err.value) == f'{tmp_path / "nope.h5"}: no such file or directory'


@pytest.mark.parametrize('name', ['run.png', 'run.txt', 'run'])
def test_analyze_of_a_file_it_does_not_read_says_what_it_reads(capsys, tmp_path, name):
    path = tmp_path / name
    path.write_bytes(b'\x89PNG\r\n\x1a\n' + bytes(64))
    code, out, err = run_cli(capsys, 'analyze', str(path))
    assert code == 2 and out == ''
    assert one_line(err) == f'squeal: error: {path}: not a run file or recording; {ALLOWED}'


def test_analyze_of_a_directory_without_a_recording_says_what_it_reads(capsys, tmp_path):
    code, out, err = run_cli(capsys, 'analyze', str(tmp_path))
    assert code == 2 and out == ''
    assert one_line(err) == (f'squeal: error: {tmp_path}: no .mcap file; allowed: a rosbag2 '
                             'bag directory (its metadata.yaml and .mcap files) or an .mcap '
                             'file')


# ----------------------------------------------------- 3. a scalar for an array parameter
def test_one_loss_factor_for_all_modes_is_read_as_a_one_element_list(capsys, tmp_path):
    from squeal_ros.model import build_model
    assert resolve([config('fig8b.yaml')], ['modes.loss_factor:=0.01'])[
        'modes.loss_factor'] == [0.01]
    f = write(tmp_path, 'eta.yaml', '/**:\n  ros__parameters:\n    modes:\n'
              '      loss_factor: 0.01\n')
    values = resolve([config('fig8b.yaml'), f])
    assert values['modes.loss_factor'] == [0.01]
    assert np.all(build_model(values).modes.loss_factor == 0.01)       # every mode
    runs = {}
    for value in ('0.01', '[0.01]', '[0.01,0.01,0.01,0.01,0.01]'):
        code, out, err = run_cli(capsys, 'stability', '--params-file', config('fig8b.yaml'),
                                 '-p', f'modes.loss_factor:={value}', '--json')
        assert code == 0, err
        runs[value] = json.loads(out)['modes']
    assert runs['0.01'] == runs['[0.01]'] == runs['[0.01,0.01,0.01,0.01,0.01]']
    code, out, _ = run_cli(capsys, 'stability', '--params-file', config('fig8b.yaml'),
                           '--json')
    assert json.loads(out)['modes'] != runs['0.01']       # fig8b's own eta differ
    code, _, err = run_cli(capsys, 'stability', '-p', 'modes.loss_factor:=1.5')
    assert code == 2 and one_line(err) == ('squeal: error: modes.loss_factor: 1.5 is out of '
                                           'range; allowed: list of values in [0, 1)')


def test_a_single_number_for_any_array_is_what_the_nodes_read_a_one_element_list():
    """The CLI's schema check and the nodes' conversion (nodes/ros_params.py) agree on
    every array parameter: one number is a one-element list."""
    from rclpy.parameter import Parameter

    from squeal_ros.nodes.ros_params import conform
    arrays = [s for s in SPEC_BY_NAME.values() if s.kind in (INT_ARRAY, DOUBLE_ARRAY)]
    assert len(arrays) >= 5
    for spec in arrays:
        x = 1 if spec.kind == INT_ARRAY else 0.01       # in every array's range
        assert spec.coerce(x) == [x] == spec.coerce([x]), spec.name
        assert conform(spec, Parameter(spec.name, value=x)).value == [x], spec.name
    with pytest.raises(ParameterError, match='1.5 is not an int array'):
        SPEC_BY_NAME['modes.m'].coerce(1.5)


def test_a_single_observer_radius_is_one_observer(capsys):
    code, out, _ = run_cli(capsys, 'stability', '-p', 'observers.radius:=0.03',
                           '-p', 'observers.angle:=1.0', '--json')
    assert code == 0
    code, same, _ = run_cli(capsys, 'stability', '-p', 'observers.radius:=[0.03]',
                            '-p', 'observers.angle:=[1.0]', '--json')
    assert code == 0 and json.loads(out) == json.loads(same)


# --------------------------------------------------------- 4. negative values with units
@pytest.mark.parametrize('option,value,want', [
    ('--radius', '-25m', "--radius: '-25m'; allowed: > 0 (inf: straight)"),
    ('--radius', '-1e-3km', "--radius: '-1e-3km'; allowed: > 0 (inf: straight)"),
    ('--speed', '-15km/h', "--speed: '-15km/h'; allowed: > 0"),
])
def test_a_negative_value_with_a_unit_reaches_the_real_refusal(capsys, option, value, want):
    args = {'--radius': '25m', '--speed': '15km/h', option: value}
    code, out, err = run_cli(capsys, 'assess', config('vehicles/tram_example.yaml'),
                             *[x for kv in args.items() for x in kv])
    assert code == 2 and out == ''
    assert one_line(err) == f'squeal: error: {want}'


def test_a_negative_grid_reaches_the_real_refusal(capsys):
    code, _, err = run_cli(capsys, 'stability', '--map', '--delays', '-1e-4:0:3')
    assert code == 2 and one_line(err) == 'squeal: error: --delays: allowed: delays >= 0 s'


# ------------------------------------------------------- 5. options a subcommand lacks
@pytest.mark.parametrize('args,want', [
    (['stability', '--params-file', config('fig8b.yaml'), '--duration', '0.3'],
     'stability: unknown option --duration (an option of simulate); '
     'see squeal stability --help'),
    (['stability', '--metod', 'discrete'],
     'stability: unknown option --metod; did you mean --method? (see squeal stability --help)'),
    (['stability', '--metod=discrete'],
     'stability: unknown option --metod; did you mean --method? (see squeal stability --help)'),
    (['modes', '--jsn'],
     'modes: unknown option --jsn; did you mean --json? (see squeal modes --help)'),
    (['curving', '--frobnicate'], 'curving: unknown option --frobnicate; '
     'see squeal curving --help'),
    (['analyze', 'a.h5', 'b.h5'], "analyze: unexpected argument 'b.h5'; "
     'see squeal analyze --help'),
])
def test_an_unknown_option_names_the_subcommand_and_its_help(capsys, args, want):
    code, out, err = run_cli(capsys, *args)
    assert code == 2 and out == ''
    assert one_line(err) == f'squeal: error: {want}'

