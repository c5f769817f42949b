"""The run file of a killed ``squeal simulate`` reads up to its last complete block."""
import subprocess
import time

import numpy as np

from squeal_ros.io.runfile import open_run

from helpers import config
from processes import squeal_exe


def test_file_of_a_killed_writer_reads_up_to_its_last_block(tmp_path):
    exe = squeal_exe()
    path = tmp_path / 'killed.h5'
    proc = subprocess.Popen([exe, 'simulate', '--params-file', config('fig8b.yaml'),
                             '--duration', '3600', '--out', str(path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (path.exists() and
                                                   path.stat().st_size > 4_000_000):
            time.sleep(0.3)
    finally:
        proc.kill()
        proc.wait(timeout=30)
    with open_run(path) as run:
        assert run.status == 'running' and run.samples > 0
        assert np.all(np.isfinite(run.velocity[:run.samples]))
