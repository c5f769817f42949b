"""Importing the nodes changes nothing in the process: the entry
points set the Fast DDS profile and the BLAS threads themselves."""
import os
import subprocess
import sys

import pytest

from helpers import ROOT

CHECK = """
import os, pkgutil, importlib, json
before = dict(os.environ)
import squeal_ros.nodes
names = [m.name for m in pkgutil.iter_modules(squeal_ros.nodes.__path__)]
for name in names:
    importlib.import_module('squeal_ros.nodes.' + name)
import squeal_ros.live
changed = {k: os.environ.get(k) for k in set(before) | set(os.environ)
           if before.get(k) != os.environ.get(k)}
print(json.dumps([len(names), changed]))
"""


CHECK_ALL = """
import os, pkgutil, importlib, json
before = dict(os.environ)
import squeal_ros
names = [m.name for m in pkgutil.walk_packages(squeal_ros.__path__, 'squeal_ros.')
         if not m.name.endswith('.__main__')]          # the entry point of python -m
for name in names:
    importlib.import_module(name)
changed = {k: os.environ.get(k) for k in set(before) | set(os.environ)
           if before.get(k) != os.environ.get(k)}
print(json.dumps([len(names), sorted({n.split('.')[1] for n in names if n.count('.') > 1}),
                  changed]))
"""


def _clean_env():
    env = {k: v for k, v in os.environ.items()
           if k not in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'OPENBLAS_NUM_THREADS')}
    env['PYTHONPATH'] = ROOT
    return env


def test_importing_every_node_module_leaves_the_environment_unchanged():
    out = subprocess.run([sys.executable, '-c', CHECK], capture_output=True, text=True,
                         env=_clean_env(), cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    import json
    n, changed = json.loads(out.stdout.strip().splitlines()[-1])
    assert n >= 20 and changed == {}


@pytest.mark.parametrize('call', [
    'from squeal_ros.nodes.dds_profile import use_loopback_profile as f; f()',
    'from squeal_ros.nodes import entry; entry.init_rclpy(["x"], "x")',
])
def test_the_entry_points_set_the_profile_before_rclpy_starts(call):
    code = ('import os; ' + call + '; '
            'from squeal_ros.nodes.dds_profile import PROFILE; '
            'print(os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE") == str(PROFILE))')
    env = {**_clean_env(), 'ROS_DOMAIN_ID': '171', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         env=env, cwd=ROOT, timeout=120)
    assert out.stdout.strip().splitlines()[-1] == 'True', out.stderr[-2000:]


def test_importing_every_module_of_the_package_leaves_the_environment_unchanged():
    """``import squeal_ros``, every subpackage and every module but ``cli/__main__``: the
    environment (BLAS threads, DDS profile, anything) is as before."""
    out = subprocess.run([sys.executable, '-c', CHECK_ALL], capture_output=True, text=True,
                         env=_clean_env(), cwd=ROOT, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    import json
    n, subpackages, changed = json.loads(out.stdout.strip().splitlines()[-1])
    assert subpackages == ['analysis', 'cli', 'io', 'live', 'model', 'nodes', 'params',
                           'runs', 'studies']
    assert n >= 120 and changed == {}


def test_importing_the_cli_leaves_the_environment_alone():
    """Only the console script (squeal_ros.cli.entry) sets OPENBLAS_NUM_THREADS."""
    import subprocess
    import sys
    code = ('import os; os.environ.pop("OPENBLAS_NUM_THREADS", None); '
            'before = dict(os.environ); import squeal_ros.cli as c, importlib; '
            '[importlib.import_module(f"squeal_ros.cli.{m}") for m in set(c.COMMANDS.values())]; '
            'c._parser(); print(dict(os.environ) == before); c.entry.__call__ and None; '
            'import sys; sys.argv = ["squeal", "params", "--group", "view"]; '
            'import contextlib, io; f = io.StringIO(); '
            'contextlib.redirect_stdout(f).__enter__(); c.entry(); '
            'sys.__stdout__.write(os.environ.get("OPENBLAS_NUM_THREADS", "unset"))')
    res = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == ['True', '1']

