"""One subscriber killed with SIGKILL must not cost the other subscribers blocks.

Cause (Fast DDS 2.14, shared-memory transport): a killed reader's port keeps references
into the writer's 512 KiB segment; the wheel's segment fragments and whole sends to every
shared-memory reader are dropped without an error, for longer than RELIABLE can repair
from its 100-block history.  Remedy: squeal_ros processes receive topics over UDP
loopback (squeal_ros/nodes/fastdds_loopback.xml) - see the README, QoS.
"""
import os
import random
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

from helpers import ROOT, Spinner

#: a third-party subscriber process: three participants (as a launch of three nodes in
#: one process), each taking the wheel's blocks, /clock and /diagnostics; says 'ready'
#: once blocks flow.  It knows nothing of the squeal_ros profile.
VICTIM = r'''
import sys, rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray
from rosgraph_msgs.msg import Clock
from diagnostic_msgs.msg import DiagnosticArray
qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
got = []
execs = []
for k in range(3):
    ctx = Context(); rclpy.init(context=ctx)
    node = rclpy.create_node(f'victim{k}', context=ctx)
    for name, kind in (('contact_velocity', Float64MultiArray), ('friction_force',
                       Float64MultiArray), ('/clock', Clock), ('/diagnostics', DiagnosticArray)):
        node.create_subscription(kind, name, lambda m, n=name: got.append(n), qos, raw=True)
    e = SingleThreadedExecutor(context=ctx); e.add_node(node); execs.append(e)
said = False
while True:
    for e in execs:
        e.spin_once(timeout_sec=0.005)
    if not said and got.count('contact_velocity') >= 3:
        print('ready', flush=True); said = True
'''


class BlockCounter:
    """Counts contact_velocity blocks and the samples missing between them."""

    def __init__(self):
        self.blocks = 0
        self.missing = 0
        self.holes = []
        self._next = None
        self._lock = threading.Lock()

    def __call__(self, msg):
        n = msg.layout.dim[1].size
        t = np.frombuffer(msg.data, dtype=np.float64)[:n]
        dt = t[1] - t[0]
        first = int(round(t[0] / dt))
        with self._lock:
            if self._next is not None and first != self._next:
                self.missing += first - self._next
                self.holes.append((float(t[0]), (first - self._next) * dt))
            self._next = first + n
            self.blocks += 1


def _env(domain):
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONPATH=ROOT,
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def _wait_for(proc, text, timeout):
    lines = []
    end = time.monotonic() + timeout
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    while time.monotonic() < end and proc.poll() is None:
        if any(text in ln for ln in lines):
            return True
        time.sleep(0.05)
    return False


def test_sigkilled_subscribers_cost_the_other_subscriber_no_blocks(ros_context):
    domain = ros_context.get_domain_id()
    env = _env(domain)
    wheel = subprocess.Popen(
        [sys.executable, '-c', 'import sys; from squeal_ros.nodes.wheel import main; '
         'sys.exit(main(sys.argv))'], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    victim_env = dict(env)
    victim_env.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)     # a third party's process
    counter = BlockCounter()
    node = rclpy.create_node('block_counter', context=ros_context)
    node.create_subscription(Float64MultiArray, 'contact_velocity', counter, QoSProfile(
        depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE))
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    spinner = Spinner(ex)
    rng = random.Random(9)
    kills = 0
    try:
        end = time.monotonic() + 30
        while counter.blocks < 50 and time.monotonic() < end:
            time.sleep(0.1)
        assert counter.blocks >= 50, 'no blocks from the wheel'
        for _ in range(10):
            victim = subprocess.Popen([sys.executable, '-c', VICTIM], env=victim_env,
                                      stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                      text=True)
            try:
                ready = _wait_for(victim, 'ready', 20)
                time.sleep(rng.uniform(0.5, 1.5))
            finally:
                victim.send_signal(signal.SIGKILL)
                victim.wait(timeout=10)
            assert ready, 'victim never received blocks'
            kills += 1
            time.sleep(0.5)
        before = counter.blocks
        end = time.monotonic() + 10
        while counter.blocks < before + 150 and time.monotonic() < end:
            time.sleep(0.1)                      # repairs, and blocks after the last kill
    finally:
        spinner.close()
        node.destroy_node()
        wheel.send_signal(signal.SIGINT)
        try:
            wheel.wait(timeout=20)
        except subprocess.TimeoutExpired:
            wheel.kill()
    assert kills == 10
    assert counter.missing == 0, f'holes (t [s], length [s]): {counter.holes}'
    assert counter.blocks > 1000
