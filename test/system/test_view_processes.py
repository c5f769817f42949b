"""The view in processes of its own: the Foxglove SDK's full-outbox report, a port in
use, and ``squeal demo --view`` serving the run."""
import json
import os
import socket
import subprocess
import sys
import time

from squeal_ros.io.foxglove_log import outbox_full_client

from conftest import next_domain_id
from foxglove_ws_client import FoxgloveClient
from helpers import ROOT

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'scripts')


def test_the_sdk_reports_a_full_outbox_in_the_words_the_view_counts():
    """The view's client_outbox_full_reports rests on foxglove-sdk's wording and throttle:
    one INFO line 'outbox for client <address> full' per process and 30 s, however many
    messages it drops.  An SDK whose report reads otherwise fails here."""
    out = subprocess.run([sys.executable, os.path.join(SCRIPTS, 'sdk_outbox_report.py')],
                         capture_output=True, text=True, timeout=60, cwd=ROOT,
                         env=dict(os.environ, PYTHONPATH=os.path.join(ROOT, 'test')))
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    sdk = f'foxglove-sdk {d["foxglove_sdk"]}'
    reports = [r for r in d['records'] if 'outbox' in r[2]]
    assert reports == [['foxglove.websocket.connected_client.send_lossy', 'INFO',
                        f'outbox for client {d["client"]} full']], (sdk, d['records'])
    assert outbox_full_client(reports[0][2]) == d['client']
    assert d['outbox_full'] == [d['client']] and d['warn'] == [], sdk
    # after the report the client stayed subscribed and could take at most the backlog,
    # what the two sockets' kernel buffers hold and one message in the SDK's writer:
    # the rest was dropped without a second report
    held = d['backlog'] + d['kernel_bytes'] // d['message_bytes'] + 1
    assert d['still_subscribed'] and d['after_report'] - held >= 300, (d, held)
    assert outbox_full_client('outbox for client 127.0.0.1:5 fully drained') is None


def test_port_in_use_gives_one_line_and_a_non_zero_exit():
    blocker = socket.socket()
    blocker.bind(('127.0.0.1', 0))
    blocker.listen(1)
    port = blocker.getsockname()[1]
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain_id()))
    try:
        res = subprocess.run([sys.executable, '-m', 'squeal_ros.cli', 'view', '--ros-args',
                              '-p', f'port:={port}'], capture_output=True, text=True,
                             timeout=60, cwd=ROOT, env=env)
    finally:
        blocker.close()
    assert res.returncode != 0
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, res.stderr
    assert f'127.0.0.1:{port}' in lines[0] and 'in use' in lines[0], lines[0]
    assert 'Traceback' not in res.stderr + res.stdout


def test_demo_with_view_serves_the_run():
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain_id()))
    proc = subprocess.Popen([sys.executable, '-m', 'squeal_ros.cli', 'demo', '--view',
                             '--view-port', str(port), '--duration', '4', '--control-on',
                             '1', '--control-off', '3'], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    client = None
    try:
        deadline = time.monotonic() + 60
        while client is None and time.monotonic() < deadline and proc.poll() is None:
            try:
                client = FoxgloveClient(f'ws://127.0.0.1:{port}', timeout=2)
            except OSError:
                time.sleep(0.2)
        assert client is not None, 'no view server'
        client.subscribe(['/audio', '/squealing'])
        assert client.pump(lambda: len(client.messages.get('/audio', [])) > 20, 60)
        assert client.pump(lambda: client.messages.get('/squealing'), 30)
        client.close()
        client = None
        out, _ = proc.communicate(timeout=90)
    finally:
        if client is not None:
            client.close()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, out[-3000:]
    assert f'ws://127.0.0.1:{port}' in out and 'summary' in out
