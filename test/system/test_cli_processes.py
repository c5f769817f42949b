"""``squeal`` commands in processes of their own: the installed console script, a sweep's
refusals, a wheel's refused time step, the warning for an absurd duration, output into a
closed pipe."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT
from helpers import config, run_cli
from processes import PY, squeal_env, squeal_process


def test_installed_console_script_runs():
    exe = os.path.join(os.path.dirname(sys.executable), 'squeal')
    if not os.path.exists(exe):
        pytest.skip('package not installed in this interpreter')
    res = subprocess.run([exe, 'modes', '--json', '-p', 'modes.m:=[3]', '-p', 'modes.n:=[1]',
                          '-p', 'modes.loss_factor:=[0.004]'], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)['modes'][0]['m'] == 3


SWEEP = """axes:
  friction.gamma: [0.0, 20000.0]
  modes.loss_factor(3,1): [0.002, 0.02]
compute:
  stability: {critical: [{parameter: friction.gamma, mode: [3, 1], bracket: [0.0, 50000.0]}]}
"""


def _sweep(capsys, spec, *args):
    return run_cli(capsys, 'sweep', str(spec), '--workers', '1', '--json', *map(str, args))


def test_sweep_refuses_an_existing_plot_and_a_foreign_table_unless_force(capsys, tmp_path):
    spec = tmp_path / 'study.yaml'
    spec.write_text(f'base: [{config("fig8b.yaml")}]\n' + SWEEP)
    table, png = tmp_path / 't.csv', tmp_path / 'map.png'
    png.write_bytes(b'precious')
    code, _, err = _sweep(capsys, spec, '--out', table, '--plot', png)
    assert code == 2 and f'--plot: {png} exists' in err and png.read_bytes() == b'precious'
    assert not table.exists()
    code, out, _ = _sweep(capsys, spec, '--out', table, '--plot', png, '--force')
    assert code == 0 and json.loads(out)['computed'] == 4 and png.read_bytes() != b'precious'
    # a table of this study resumes, --force or not
    for extra in ((), ('--force',)):
        code, out, _ = _sweep(capsys, spec, '--out', table, *extra)
        assert code == 0 and json.loads(out)['computed'] == 0
    foreign = tmp_path / 'notes.csv'
    foreign.write_text('a,b\n1,2\n')
    code, _, err = _sweep(capsys, spec, '--out', foreign)
    assert code == 2 and '--force' in err and foreign.read_text() == 'a,b\n1,2\n'
    code, out, _ = _sweep(capsys, spec, '--out', foreign, '--force')
    assert code == 0 and json.loads(out)['computed'] == 4


def test_a_refused_time_step_at_wheel_start_up_is_one_line():
    proc = squeal_process(['wheel', '--ros-args', '-p', 'time_step:=1e-3'])
    out, _ = proc.communicate(timeout=60)
    lines = out.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, out
    assert lines[0].startswith('wheel: invalid parameter: time_step: 0.001 s is too large')


def test_an_absurd_duration_is_warned_with_its_wall_time():
    proc = squeal_process(['simulate', '--params-file', config('fig8b.yaml'),
                         '--duration', '1e9', '--json'])
    try:
        deadline, line = time.monotonic() + 60, ''
        while time.monotonic() < deadline and 'warning' not in line:
            line = proc.stdout.readline()
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert line.startswith('squeal: warning: simulating 1e+09 s will take about ')
    assert line.split('about ')[1].split(' of wall')[0].endswith('days')
    assert proc.returncode == 130 and 'interrupted (Ctrl-C)' in rest


def test_params_into_a_closed_pipe_is_silent_and_succeeds():
    proc = subprocess.Popen([PY, '-m', 'squeal_ros.cli', 'params'], cwd=ROOT, env=squeal_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()                      # as `| head` does once it has its lines
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and err == ''
