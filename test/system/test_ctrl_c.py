"""Ctrl-C and SIGTERM end every entry point cleanly (status 0, no traceback): one test per
way in, at start-up, mid-callback and twice.

rclpy's own signal handler shuts the context down at once, under callbacks that are
still running, and the KeyboardInterrupt of Python's default handler can land in rclpy's
C++ message conversion; either gives a traceback and status 1 at random ("RuntimeError:
Unable to convert call argument '0'").  The ways in:

* ``ros2 run squeal_ros <exe>``: the console scripts of a colcon install space;
* ``squeal <node>``: the same nodes through the command line;
* ``squeal simulate``: a run stopped by Ctrl-C keeps its file (status 130);
* a user's consumer script written as the interfaces page shows;
* the stop-signal handling itself, in a node whose callbacks never pause.
"""
import os
import random
import re
import selectors
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor

from squeal_ros.cli import main
from squeal_ros.io.runfile import open_run
from squeal_ros.nodes.wheel import WheelNode

from conftest import next_domain_id
from helpers import ROOT, Spinner, config, write
from processes import PY, install_env, squeal_env, squeal_exe, squeal_process

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'scripts')
EXECUTABLES = ['wheel', 'spectrum', 'controller', 'demo', 'record', 'route', 'view']


def _wait_for_line(proc, word, timeout=60.0):
    """Read lines until one contains ``word``; fail (not hang) after ``timeout`` s."""
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    seen, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        if sel.select(timeout=0.5):
            line = proc.stdout.readline()
            if not line:
                break
            seen.append(line)
            if word in line:
                return
    raise AssertionError(f'no line with {word!r} within {timeout} s: {"".join(seen)[-2000:]}')


def _stop(proc, signals, gap=0.0):
    """Send ``signals`` ``gap`` s apart; (status, all output)."""
    try:
        for i, sig in enumerate(signals):
            if i:
                time.sleep(gap)
            proc.send_signal(sig)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, out


def _assert_clean(code, out, what):
    assert code == 0 and 'Traceback' not in out, f'{what}: status {code}\n{out[-3000:]}'


def _wait_for_numpy(pid, timeout=60.0):
    """Until the process has loaded numpy: past the interpreter's start-up (a signal
    there ends any Python program, the console scripts too) and loading the node's
    modules (rclpy, scipy, the node: about a second more)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with open(f'/proc/{pid}/maps') as f:
            if '_multiarray_umath' in f.read():
                return
        time.sleep(0.005)
    raise AssertionError('numpy was not loaded')


@pytest.mark.parametrize('exe', EXECUTABLES)
def test_ros2_run_executables_stop_cleanly_at_start_up_running_and_on_a_double_ctrl_c(
        install_space, exe, monkeypatch):
    """The path ``ros2 run`` resolves, with ament_index_python: a Ctrl-C while the node
    loads and is built (imports, parameters, kernel), and a double Ctrl-C 20 ms apart (a
    terminal and a launcher both sending one) once it runs; the wheel more often."""
    from ament_index_python.packages import get_package_prefix
    env = install_env(install_space)
    monkeypatch.setenv('AMENT_PREFIX_PATH', env['AMENT_PREFIX_PATH'])
    path = os.path.join(get_package_prefix('squeal_ros'), 'lib', 'squeal_ros', exe)
    share = install_space / 'squeal_ros/share/squeal_ros/config'
    args = [path, '--ros-args', '--params-file', str(share / 'wheel.yaml')]
    if exe == 'route':
        args += ['-p', f'route_file:={share / "rig_sweep.yaml"}']
    if exe == 'view':
        args += ['-p', 'port:=0']        # any free port: suites run in parallel

    def start():
        return subprocess.Popen(args, env=dict(env, ROS_DOMAIN_ID=str(next_domain_id())),
                                cwd=install_space, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)

    rng = random.Random(exe)
    for cycle in range(6 if exe == 'wheel' else 1):   # one signal or two, during start-up
        proc = start()
        time.sleep(rng.uniform(0.1, 2.0))
        code, out = _stop(proc, [signal.SIGINT] * (1 + cycle % 2), gap=0.02)
        _assert_clean(code, out, f'{exe} at start-up, cycle {cycle}')
    for cycle in range(3 if exe == 'wheel' else 1):
        proc = start()
        time.sleep(6.0)
        assert proc.poll() is None, \
            f'{exe} exited early with {proc.returncode}: {proc.stdout.read()[-3000:]}'
        code, out = _stop(proc, [signal.SIGINT, signal.SIGINT], gap=0.02)
        _assert_clean(code, out, f'{exe} running, double Ctrl-C {cycle}')


@pytest.mark.parametrize('node', ['wheel', 'spectrum'])
def test_squeal_node_commands_stop_cleanly_at_start_up_and_running(node):
    """``squeal <node>``: a SIGINT while the node's modules load (0-0.3 s after numpy is
    in), and one once it runs."""
    args = [node] if node == 'spectrum' else [node, '--ros-args', '-p',
                                              'real_time_factor:=5.0']
    rng = random.Random(node)
    for cycle in range(3):
        proc = squeal_process(args)
        try:
            _wait_for_numpy(proc.pid)
            time.sleep(rng.uniform(0.0, 0.3))
        finally:
            code, out = _stop(proc, [signal.SIGINT])
        _assert_clean(code, out, f'squeal {node} at start-up, cycle {cycle}')
    proc = squeal_process(args + ['--ros-args', '--params-file', config('wheel.yaml')]
                          if node == 'spectrum' else args)
    _wait_for_line(proc, 'window 0.1 s' if node == 'spectrum' else 'blocks of 1667 samples')
    time.sleep(0.5)
    code, out = _stop(proc, [signal.SIGINT])
    _assert_clean(code, out, f'squeal {node} running')


def test_squeal_simulate_stopped_by_ctrl_c_keeps_its_run_file_and_says_so(tmp_path):
    path = tmp_path / 'long.h5'
    proc = subprocess.Popen([squeal_exe(), 'simulate', '--params-file', config('fig8b.yaml'),
                             '--duration', '3600', '--out', str(path), '--json'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            time.sleep(0.5)
            if path.exists():
                try:
                    with open_run(path) as run:
                        if run.samples > 100_000:
                            break
                except (ValueError, OSError):
                    pass
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert 'Traceback' not in err and len(err.strip().splitlines()) == 1, err
    assert 'interrupted' in err and str(path) in err
    with open_run(path) as run:
        assert run.status == 'interrupted' and run.samples > 100_000
        assert run.verdict['samples'] == run.samples
        v = run.velocity[-1000:]
        assert np.all(np.isfinite(v)) and np.any(v != 0)
    assert main(['analyze', str(path), '--json']) == 0


def test_the_documented_consumer_ends_cleanly_on_ctrl_c(ros_context, tmp_path):
    """The consumer of the interfaces page (docs/interfaces.md, the block contract), fed
    by a wheel in this process."""
    text = open(os.path.join(ROOT, 'docs', 'interfaces.md'), encoding='utf-8').read()
    code = re.search(r'A consumer in ten lines.*?```python\n(.*?)```', text, re.S).group(1)
    script = write(tmp_path, 'consumer.py', code)
    wheel = WheelNode(context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(wheel)
    spin = Spinner(ex)
    proc = subprocess.Popen([PY, script], env=squeal_env(ros_context.get_domain_id()),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    try:
        end = time.monotonic() + 60
        while time.monotonic() < end and not any('peak |v|' in ln for ln in lines):
            time.sleep(0.05)
        assert any('peak |v|' in ln for ln in lines), ''.join(lines)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0, ''.join(lines)
    finally:
        if proc.poll() is None:
            proc.kill()
        reader.join(5)
        spin.close()
        wheel.destroy_node()
    assert 'Traceback' not in ''.join(lines) and 'KeyboardInterrupt' not in ''.join(lines)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_node_busy_in_its_callbacks_stops_cleanly_on_every_signal(sig):
    """The stop signals of squeal_ros.nodes.stop_signals, at random moments of a node
    whose callbacks never leave the executor idle (test/system/scripts/busy_node.py)."""
    rng = random.Random(sig)
    env = dict(squeal_env(), PYTHONPATH=os.pathsep.join([ROOT, SCRIPTS]))
    for cycle in range(6):
        proc = subprocess.Popen([sys.executable, os.path.join(SCRIPTS, 'busy_node.py')],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
        _wait_for_line(proc, 'busy')
        time.sleep(rng.uniform(0.05, 0.6))
        code, out = _stop(proc, [sig])
        _assert_clean(code, out, f'cycle {cycle}')
