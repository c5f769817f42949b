"""``squeal sweep`` on a Dask LocalCluster (loopback): the distributed sweep equals the
serial one, and a killed worker costs only its running case."""
import os
import signal
import threading
import time

from squeal_ros.studies.table import read_table

from sweep_specs import GRID, sweep, write_spec


def _rows(path):
    return {r['case_id']: r for r in read_table(path)}


def test_distributed_sweep_on_a_local_cluster_equals_the_serial_one(capsys, tmp_path):
    """20 cases on a LocalCluster of 2 processes started here, on 127.0.0.1 only."""
    import psutil
    from distributed import Client

    from squeal_ros.studies.engine import local_cluster
    spec = write_spec(tmp_path, GRID)
    serial, dist = tmp_path / 'serial.csv', tmp_path / 'dist.csv'
    code, stats, _ = sweep(capsys, spec, '--workers', 1, '--out', serial)
    assert code == 0 and stats['computed'] == 20 and stats['failed'] == 0
    cluster = local_cluster(2)
    try:
        assert cluster.scheduler_address.startswith('tcp://127.0.0.1:')
        with Client(cluster) as client:
            workers = client.scheduler_info()['workers']
            assert len(workers) == 2 and all(w.startswith('tcp://127.0.0.1:') for w in workers)
            pids = set(client.run(os.getpid).values()) | {os.getpid()}
            # glibc keeps its dynamic mmap threshold (Dask's MALLOC_TRIM_THRESHOLD_ would
            # switch it off: every chunk array a fresh mmap); BLAS on one thread
            env = client.run(lambda: (os.environ.get('MALLOC_TRIM_THRESHOLD_'),
                                      os.environ.get('OPENBLAS_NUM_THREADS')))
            assert set(env.values()) == {(os.environ.get('MALLOC_TRIM_THRESHOLD_'), '1')}
            # the workers run with the cluster's settings (no profiler, slow housekeeping)
            from squeal_ros.studies.engine import CLUSTER_CONFIG
            keys = [k for k in CLUSTER_CONFIG if 'pre-spawn' not in k]
            got = client.run(lambda: [__import__('dask').config.get(k) for k in keys])
            assert all(v == [CLUSTER_CONFIG[k] for k in keys] for v in got.values()), got
        # nothing listens beyond loopback: no dashboard, no worker or scheduler port
        for pid in pids:
            for conn in psutil.Process(pid).net_connections(kind='inet'):
                if conn.status == psutil.CONN_LISTEN:
                    assert conn.laddr.ip in ('127.0.0.1', '::1'), conn
        code, stats, _ = sweep(capsys, spec, '--scheduler', cluster.scheduler_address,
                               '--out', dist)
        # a second study right after on the same cluster (its scatter must not collide
        # with the first one's, still being released)
        again = sweep(capsys, spec, '--scheduler', cluster.scheduler_address, '--out',
                      tmp_path / 'again.csv')[1]
    finally:
        cluster.close()
    assert code == 0 and stats['computed'] == 20 and stats['workers'] == 2
    assert again['computed'] == 20 and again['failed'] == 0
    a, b = _rows(serial), _rows(dist)
    assert a.keys() == b.keys() and len(a) == 20
    skip = {'run_time_s', 'worker_pid'}
    for cid in a:
        assert {k: v for k, v in a[cid].items() if k not in skip} == \
            {k: v for k, v in b[cid].items() if k not in skip}
    assert len({r['worker_pid'] for r in b.values()}) == 2        # both workers worked


def test_a_worker_killed_mid_sweep_costs_only_its_running_case(capsys, tmp_path):
    from distributed import Client

    from squeal_ros.studies.engine import local_cluster
    spec = write_spec(tmp_path, 'axes:\n  crabbing_speed: {linspace: [3.0e-5, 6.0e-5, 8]}\n'
                      'compute: {simulate: {duration: 0.6}}\n')
    table = tmp_path / 'k.csv'
    cluster = local_cluster(2)
    try:
        with Client(cluster) as client:
            victim = list(client.run(os.getpid).values())[0]

        killed = []

        def kill_after_first_row():
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                if table.exists() and len(table.read_text().splitlines()) >= 2:
                    os.kill(victim, signal.SIGKILL)        # the worker is busy with a case
                    killed.append(len(table.read_text().splitlines()) - 1)
                    return
                time.sleep(0.05)
        killer = threading.Thread(target=kill_after_first_row)
        killer.start()
        code, stats, _ = sweep(capsys, spec, '--scheduler', cluster.scheduler_address,
                               '--out', table)
        killer.join()
    finally:
        cluster.close()
    assert killed and killed[0] < 8                     # it died mid-sweep
    assert code == 0 and stats['computed'] == 8 and stats['failed'] == 0
    rows = read_table(table)
    assert len(rows) == 8 and all(r['status'] == 'ok' for r in rows)
    assert all(r['sim_status'] == 'squeal' for r in rows)
    assert len({r['case_id'] for r in rows}) == 8
