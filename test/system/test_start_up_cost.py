"""What starting costs: ``import squeal_ros`` loads no heavy module, the live core no ROS,
each command only what it uses, and the numba kernel loads from its cache."""
import os
import subprocess
import sys

import pytest

from helpers import ROOT
from processes import squeal_exe


def test_import_squeal_ros_is_light():
    """``import squeal_ros`` (and its public names, lazily) loads no numba, matplotlib, rclpy."""
    code = ('import sys, squeal_ros; import squeal_ros.params; '
            'heavy = [m for m in ("numba", "matplotlib", "rclpy", "rosbags") if m in sys.modules]; '
            'print(heavy); from squeal_ros import build_model, simulate, __version__; '
            'assert callable(build_model) and callable(simulate) and __version__')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == '[]'


def test_the_live_package_imports_no_ros():
    code = ('import sys, squeal_ros.live.wheel_core, squeal_ros.live.wheel_config, '
            'squeal_ros.live.held, squeal_ros.live.block_format, '
            'squeal_ros.live.control_schedule, squeal_ros.live.spectrum_stream; '
            'print(sorted(m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "std_msgs", "rcl_interfaces", "diagnostic_msgs", "rosgraph_msgs")))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == '[]'


@pytest.mark.parametrize('argv,absent', [
    (['modes'], ('numba', 'matplotlib', 'rosbags', 'rclpy', 'scipy.signal', 'h5py',
                 'distributed', 'squeal_ros.model.kernel', 'scipy.optimize')),
    (['simulate', '--duration', '0.01'], ('matplotlib', 'rosbags', 'rclpy', 'h5py',
                                          'distributed', 'dask')),
])
def test_start_up_imports_only_what_the_command_uses(argv, absent):
    code = ('import sys; from squeal_ros.cli import main; import contextlib, io\n'
            f'with contextlib.redirect_stdout(io.StringIO()): rc = main({argv!r})\n'
            f'print(rc, [m for m in {absent!r} if m in sys.modules])')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout.strip()
    assert out == '0 []'


def test_the_numba_kernel_loads_from_its_cache():
    exe = squeal_exe()
    env = dict(os.environ, NUMBA_DEBUG_CACHE='1')
    runs = [subprocess.run([exe, 'simulate', '--duration', '0.01'], capture_output=True,
                           text=True, env=env, timeout=300) for _ in range(2)]
    log = runs[1].stdout + runs[1].stderr          # the first run may have compiled it
    assert runs[1].returncode == 0
    assert 'data loaded from' in log and '_advance_jit' in log and 'data saved' not in log
