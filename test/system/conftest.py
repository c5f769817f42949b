"""The system tier: the package as users run it, in processes of its own (marked slow by
test/conftest.py)."""
import os
import subprocess
import sys

import pytest

from helpers import ROOT


@pytest.fixture(scope='session')
def install_space(tmp_path_factory):
    """``colcon build`` of this repository into a temporary install space (its path)."""
    colcon = os.path.join(os.path.dirname(sys.executable), 'colcon')
    if not os.path.exists(colcon):
        pytest.fail('colcon is not installed in the test environment (requirements.txt)')
    base = tmp_path_factory.mktemp('colcon')
    res = subprocess.run([colcon, '--log-base', str(base / 'log'), 'build', '--base-paths', ROOT,
                          '--build-base', str(base / 'build'),
                          '--install-base', str(base / 'install')],
                         capture_output=True, text=True, timeout=600, cwd=base)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return base / 'install'
