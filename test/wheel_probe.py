"""The test's side of an in-process wheel: a probe node that records what the wheel
publishes and publishes its inputs, each on an executor thread of its own."""
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Float64MultiArray

from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.qos import BLOCK_QOS

import helpers
from helpers import Spinner

DT = 6e-6


def overrides(**values):
    """rclpy Parameters from keyword arguments; '__' in a name stands for '.'."""
    return [Parameter(k.replace('__', '.'), value=v) for k, v in values.items()]


def sample_index(t):
    """Index k of a block's first sample time t_0 = k Δt."""
    return int(round(t[0] / DT))


class Probe:
    """The test's side: records what the wheel publishes, publishes its inputs.

    ``block_depth`` (default: BLOCK_QOS's) is the history depth of the probe's two block
    subscriptions.  A fast-mode wheel (real_time_factor 0) publishes about 2000 blocks a
    second here, so a probe thread that waits 50 ms for the GIL finds KEEP_LAST 100
    already overwritten; a test that needs every block asks for a deeper history.
    """

    def __init__(self, ctx, wheel, on_block=None, block_depth=None):
        self.wheel = wheel
        self.node = Node('probe', context=ctx)
        self.lock = threading.Lock()
        self.v, self.f, self.diag, self.clock = [], [], [], []
        self.on_block = on_block
        n = self.node
        qos = BLOCK_QOS if block_depth is None else QoSProfile(
            history=BLOCK_QOS.history, depth=block_depth, reliability=BLOCK_QOS.reliability,
            durability=BLOCK_QOS.durability)
        self.sub_v = n.create_subscription(Float64MultiArray, 'contact_velocity', self._v, qos)
        self.sub_f = n.create_subscription(Float64MultiArray, 'friction_force', self._f, qos)
        n.create_subscription(DiagnosticArray, '/diagnostics', self._d, 10)
        n.create_subscription(Clock, '/clock', self._c, 10)
        self.pub_V = n.create_publisher(Float64, 'crabbing_speed', BLOCK_QOS)
        self.pub_u = n.create_publisher(Float64, 'control_force', BLOCK_QOS)
        self.pub_blk = n.create_publisher(Float64MultiArray, 'control_force_block', BLOCK_QOS)
        self.ex_wheel = SingleThreadedExecutor(context=ctx)
        self.ex_wheel.add_node(wheel)
        self.ex_probe = SingleThreadedExecutor(context=ctx)
        self.ex_probe.add_node(n)
        self.spinners = [Spinner(self.ex_wheel), Spinner(self.ex_probe)]

    def _v(self, msg):
        t, x = read_block(msg)
        item = (time.monotonic(), t.copy(), x.copy(), msg)
        with self.lock:
            self.v.append(item)
        if self.on_block is not None:
            self.on_block(t, x)

    def _f(self, msg):
        t, x = read_block(msg)
        with self.lock:
            self.f.append((t.copy(), x.copy()))

    def _d(self, msg):
        with self.lock:
            self.diag.append(msg)

    def _c(self, msg):
        with self.lock:
            self.clock.append(msg.clock.sec + msg.clock.nanosec * 1e-9)

    def wait(self, predicate, timeout, what='condition'):
        helpers.wait(predicate, timeout, what, period=0.01)

    def wait_matched(self, timeout=10.0):
        """Until the wheel's outputs and the probe's inputs are connected both ways: each
        publisher has matched its subscription and each subscription its publisher (a
        reader not yet matched drops what a fast wheel sends first)."""
        w = self.wheel
        self.wait(lambda: w._pub_v.get_subscription_count() >= 1
                  and w._pub_f.get_subscription_count() >= 1
                  and self.sub_v.get_publisher_count() >= 1
                  and self.sub_f.get_publisher_count() >= 1
                  and self.pub_blk.get_subscription_count() >= 1
                  and self.pub_V.get_subscription_count() >= 1
                  and self.pub_u.get_subscription_count() >= 1, timeout, 'discovery')

    def blocks(self):
        with self.lock:
            return list(self.v)

    def last_diag(self):
        with self.lock:
            msg = self.diag[-1] if self.diag else None
        if msg is None:
            return None, {}
        st = msg.status[0]
        return st, {kv.key: kv.value for kv in st.values}

    def close(self):
        for sp in self.spinners:
            sp.close()
        self.wheel.destroy_node()
        self.node.destroy_node()
