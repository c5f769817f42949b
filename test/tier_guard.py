"""What a test tier may start: the unit tier neither an rclpy context nor a process, the
ros tier no process (the system tier anything).

The tier's conftest turns the guard on around each test's set-up, call and tear-down, so
a fixture that starts a process counts too.  A process started by a library for its own
purposes (``platform`` asking ``uname -p``) is not the test's: only processes started
from this repository's code (the tests, their helpers, ``squeal_ros``) count.
"""
import contextlib
import multiprocessing.process
import os
import subprocess
import sys

import pytest

_REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
_OURS = (_REPO + 'test' + os.sep, _REPO + 'squeal_ros' + os.sep)
_forbidden: set[str] = set()
_seen: list[str] = []


def _caller_is_ours() -> bool:
    frame = sys._getframe(2)
    while frame is not None and frame.f_code.co_filename.endswith(
            (os.sep + 'subprocess.py', os.sep + 'tier_guard.py')):
        frame = frame.f_back
    return frame is not None and frame.f_code.co_filename.startswith(_OURS)


def _patch():
    popen_init = subprocess.Popen.__init__
    process_start = multiprocessing.process.BaseProcess.start

    def guarded_popen(self, *args, **kwargs):
        if 'process' in _forbidden and _caller_is_ours():
            _seen.append(f'a process ({(args or [kwargs.get("args")])[0]!r})')
        popen_init(self, *args, **kwargs)

    def guarded_start(self):
        if 'process' in _forbidden:
            _seen.append(f'a process ({type(self).__name__})')
        process_start(self)

    subprocess.Popen.__init__ = guarded_popen
    multiprocessing.process.BaseProcess.start = guarded_start
    import rclpy.context
    context_init = rclpy.context.Context.init

    def guarded_init(self, *args, **kwargs):
        if 'rclpy' in _forbidden:
            _seen.append('an rclpy context')
        return context_init(self, *args, **kwargs)

    rclpy.context.Context.init = guarded_init


_patch()


@contextlib.contextmanager
def forbid(tier: str, what: set[str]):
    """Record what the test starts of ``what`` ({'process', 'rclpy'}) and fail it after."""
    _forbidden.clear()
    _forbidden.update(what)
    _seen.clear()
    try:
        yield
    finally:
        _forbidden.clear()
    if _seen:
        where = 'test/ros' if set(_seen) == {'an rclpy context'} else 'test/system'
        pytest.fail(f'the {tier} tier starts no {" and no ".join(sorted(what))}, but this '
                    f'test started {", ".join(sorted(set(_seen)))}: it belongs in {where}',
                    pytrace=False)


def guard_hooks(tier: str, what: set[str]):
    """The three runtest hook wrappers of a tier's conftest."""

    @pytest.hookimpl(wrapper=True)
    def hook(item):
        with forbid(tier, what):
            return (yield)

    return hook, hook, hook
