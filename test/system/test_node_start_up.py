"""Nodes started as users start them (``python -m squeal_ros.cli <node>``, a node's
``main``): unknown names refused with the closest one, params files shared by several
nodes, broken files in one line, help, bad parameters with status 2."""
import re
import signal
import subprocess
import threading
import time

import pytest

from conftest import ROOT
from helpers import one_line, write
from processes import PY, squeal, squeal_env


class Started:
    """``squeal ARGS`` in the background, its merged output collected line by line."""

    def __init__(self, *args, env=None):
        self.proc = subprocess.Popen([PY, '-m', 'squeal_ros.cli', *args], cwd=ROOT,
                                     env=env or squeal_env(), stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self.lines = []
        self.reader = threading.Thread(target=lambda: self.lines.extend(self.proc.stdout),
                                       daemon=True)
        self.reader.start()

    def wait_for(self, text, timeout=60):
        end = time.monotonic() + timeout
        while time.monotonic() < end and self.proc.poll() is None:
            if any(text in ln for ln in self.lines):
                return
            time.sleep(0.05)
        raise AssertionError(f'no {text!r} in: {self.text()}')

    def interrupt(self, timeout=30):
        self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
            self.reader.join(5)

    def text(self):
        return ''.join(self.lines)


# --------------------------------------------------------------- 1. no silent defaults
@pytest.mark.parametrize('how', ['file', '-p'])
def test_unknown_name_is_refused_at_start_with_the_closest_name(tmp_path, how):
    if how == 'file':
        f = write(tmp_path, 'typo.yaml', '/**:\n  ros__parameters:\n    friction:\n'
                  '      gamaa: 2000.0\n')
        code, out, err = squeal('wheel', '--ros-args', '--params-file', f)
        name = 'friction.gamaa'
    else:
        code, out, err = squeal('wheel', '--ros-args', '-p', 'frction.gamma:=2000.0')
        name = 'frction.gamma'
    line = one_line(err)
    assert code == 2 and name in line and 'did you mean friction.gamma?' in line, err
    assert 'blocks of' not in out + err            # never started


def test_other_nodes_refuse_unknown_names_too():
    code, _, err = squeal('spectrum', '--ros-args', '-p', 'window_duraton:=0.2')
    assert code == 2 and 'did you mean window_duration?' in one_line(err)


def test_shared_file_starts_and_a_file_for_other_nodes_is_warned(tmp_path):
    other = write(tmp_path, 'spectrum_only.yaml',
                  'spectrum:\n  ros__parameters:\n    window_duration: 0.2\n')
    shared = write(tmp_path, 'shared.yaml', '/**:\n  ros__parameters:\n    window_duration: '
                   '0.2\n    strategy: dither\n    friction:\n      gamma: 14000.0\n')
    run = Started('wheel', '--ros-args', '--params-file', other, '--params-file', shared)
    try:
        run.wait_for('blocks of 1667 samples')
        run.wait_for('spectrum_only.yaml', timeout=5)
    finally:
        code = run.interrupt()
    text = run.text()
    assert code == 0 and 'Traceback' not in text, text
    warned = [ln for ln in run.lines if 'sets no parameter of /wheel' in ln]
    assert len(warned) == 1 and 'spectrum_only.yaml' in warned[0], text
    # the start-up line says what runs: law, gamma, V and the leading mode with its growth
    start = next(ln for ln in run.lines if 'blocks of' in ln)
    assert re.search(r'law stick_slip, gamma 14000 N s/m, V 5e-05 m/s; leading unstable '
                     r'mode \(3,1\) 645\d\.\d Hz, growth \+4\d\d\.\d 1/s', start), start


def test_broken_params_file_end_to_end_has_no_rcl_traceback(tmp_path):
    f = write(tmp_path, 'b.yaml', '/**:\n  ros__parameters:\n    friction: [gamma: 1\n')
    code, _, err = squeal('wheel', '--ros-args', '--params-file', f)
    assert code == 2 and 'not valid YAML' in one_line(err)


@pytest.mark.parametrize('args, name', [
    (['-p', 'topics:=[]'], 'topics'),
    (['-p', 'topics:=contact_velocity'], 'topics'),
    (['-p', 'output:=FILE/bag'], 'output'),
])
def test_record_refuses_bad_topics_and_output_before_work(tmp_path, args, name):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    args = [a.replace('FILE', str(blocker)) for a in args]
    code, out, err = squeal('record', '--ros-args', *args)
    line = one_line(err)
    assert code == 2 and line.startswith(f'record: invalid parameter: {name}:'), err
    assert 'recording' not in out


@pytest.mark.parametrize('node', ['wheel', 'spectrum', 'controller', 'record'])
def test_node_commands_print_help(node):
    code, out, err = squeal(node, '--help', timeout=60)
    assert code == 0 and out.startswith(f'usage: squeal {node}'), err
    assert '--ros-args' in out and 'Traceback' not in err
    if node == 'wheel':
        assert 'friction.gamma' in out and 'crabbing_speed' in out


@pytest.mark.parametrize('node, setting, named', [
    ('wheel', 'disc.inner_radius:=0.05', 'disc.inner_radius'),
    ('spectrum', 'window_duration:=0.01', 'segment_duration')])
def test_node_main_refuses_bad_parameters_with_status_2(node, setting, named):
    """A node's ``main`` (what ``ros2 run`` and ``squeal <node>`` call) refuses a bad
    parameter at start-up: status 2, the parameter named, no traceback."""
    code = f'import sys; from squeal_ros.nodes.{node} import main; sys.exit(main(sys.argv))'
    res = subprocess.run([PY, '-c', code, '--ros-args', '-p', setting], cwd=ROOT,
                         env=squeal_env(), capture_output=True, text=True, timeout=60)
    out = res.stdout + res.stderr
    assert res.returncode == 2, out
    assert named in out and 'Traceback' not in out, out
