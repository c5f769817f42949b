"""Outputs are never overwritten unless ``--force``, and two outputs never share a file."""
import pytest

from helpers import config, run_cli


@pytest.mark.parametrize('option, name', [('--out', 'run.h5'), ('--plot', 'run.png'),
                                          ('--wav', 'run.wav')])
def test_simulate_refuses_an_existing_output_unless_force(capsys, tmp_path, option, name):
    path = tmp_path / name
    path.write_bytes(b'precious')
    args = ('simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.05',
            option, str(path))
    code, out, err = run_cli(capsys, *args)
    assert code == 2 and out == ''
    assert err.strip().splitlines() == [f'squeal: error: {option}: {path} exists; allowed: '
                                        'a new file name, or --force to overwrite it']
    assert path.read_bytes() == b'precious'              # nothing lost
    code, _, _ = run_cli(capsys, *args, '--force')
    assert code == 0 and path.read_bytes() != b'precious'


def test_simulate_refuses_two_outputs_on_one_file(capsys, tmp_path):
    code, _, err = run_cli(capsys, 'simulate', '--params-file', config('fig8b.yaml'),
                           '--duration', '0.05', '--plot', str(tmp_path / 'a.png'),
                           '--wav', str(tmp_path / 'a.png'))
    assert code == 2 and 'same file' in err


def test_demo_and_wheel_modes_refuse_an_existing_plot_unless_force(capsys, tmp_path):
    from squeal_ros.nodes.demo import _parser, check_options
    from squeal_ros.params import ParameterError
    path = tmp_path / 'run.png'
    path.write_bytes(b'precious')
    with pytest.raises(ParameterError, match='exists; allowed: a new file name, or --force'):
        check_options(_parser().parse_args(['--plot', str(path)]))
    check_options(_parser().parse_args(['--plot', str(path), '--force']))
    code, _, err = run_cli(capsys, 'wheel-modes', config('wheels/paper_disc.yaml'),
                           '--plot', str(path))
    assert code == 2 and len(err.strip().splitlines()) == 1 and '--force' in err
    assert path.read_bytes() == b'precious'
