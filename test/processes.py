"""Helpers of the system tier: ``squeal`` and Python in processes of their own, on a
domain of this suite, with DDS on this machine."""
import os
import subprocess
import sys

import pytest

from conftest import next_domain_id
from helpers import ROOT

PY = sys.executable


def squeal_env(domain: int | None = None) -> dict:
    """The environment of a child process: a domain of this suite, DDS on loopback, the
    repository importable."""
    return dict(os.environ, ROS_DOMAIN_ID=str(next_domain_id() if domain is None else domain),
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONPATH=ROOT,
                PYTHONUNBUFFERED='1')


def squeal(*args, timeout=90, env=None):
    """Run ``squeal ARGS`` to its end: (returncode, stdout, stderr)."""
    res = subprocess.run([PY, '-m', 'squeal_ros.cli', *args], cwd=ROOT, env=env or squeal_env(),
                         capture_output=True, text=True, timeout=timeout)
    return res.returncode, res.stdout, res.stderr


def squeal_process(args) -> subprocess.Popen:
    """``squeal ARGS`` started, stdout and stderr merged into one text pipe."""
    return subprocess.Popen([PY, '-m', 'squeal_ros.cli', *args], cwd=ROOT, env=squeal_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def squeal_exe() -> str:
    """The ``squeal`` console script of this interpreter's environment."""
    exe = os.path.join(os.path.dirname(PY), 'squeal')
    if not os.path.exists(exe):
        pytest.fail(f'{exe} is not installed (make .venv/.installed-stamp)')
    return exe


def install_env(install) -> dict:
    """What sourcing ``install/setup.sh`` gives, on a domain of this suite."""
    env = dict(os.environ)
    prefix = str(install / 'squeal_ros')
    env['AMENT_PREFIX_PATH'] = prefix + os.pathsep + env.get('AMENT_PREFIX_PATH', '')
    site = install / 'squeal_ros' / 'lib' / f'python{sys.version_info[0]}.{sys.version_info[1]}' \
        / 'site-packages'
    env['PYTHONPATH'] = str(site)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(next_domain_id())
    return env
