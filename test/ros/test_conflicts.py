"""Two wheels in one namespace are a conflict the nodes say in one line.

Two wheels publish ``contact_velocity`` (and ``/clock``) in the root namespace; each
wheel and the spectrum node log one warning that counts the publishers; one wheel
alone logs none.
"""
import threading
import time

from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from squeal_ros.nodes.spectrum import SpectrumNode
from squeal_ros.nodes.wheel import WheelNode

from helpers import Spinner


def _lines(logs, lock, needle):
    with lock:
        return [(m.name, m.msg) for m in logs if needle in m.msg]


def test_two_wheels_in_one_namespace_are_counted_and_said(ros_context):
    logs, lock = [], threading.Lock()
    listener = Node('listener', context=ros_context)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)

    def add(m):
        with lock:
            logs.append(m)
    listener.create_subscription(Log, '/rosout', add, qos)
    nodes = [listener, WheelNode(context=ros_context),
             SpectrumNode(context=ros_context)]
    spinners = []
    try:
        for n in nodes:
            ex = SingleThreadedExecutor(context=ros_context)
            ex.add_node(n)
            spinners.append(Spinner(ex))
        time.sleep(3.0)    # one wheel: counted, no warning
        assert _lines(logs, lock, 'publishers on') == []
        second = WheelNode('wheel_b', context=ros_context)
        nodes.append(second)
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(second)
        spinners.append(Spinner(ex))
        end = time.monotonic() + 10
        want = {('wheel', '2 publishers on /contact_velocity'),
                ('wheel_b', '2 publishers on /contact_velocity'),
                ('spectrum', '2 publishers on /contact_velocity'),
                ('wheel', '2 publishers on /clock'), ('wheel_b', '2 publishers on /clock')}
        while time.monotonic() < end:
            got = {(name, text) for name, text in want
                   if any(n == name and text in m for n, m in _lines(logs, lock, text))}
            if got == want:
                break
            time.sleep(0.1)
        assert got == want
        time.sleep(2.5)     # one line each while the count stays
        for name, text in want:
            assert len([1 for n, m in _lines(logs, lock, text) if n == name]) == 1, (name, text)
        line = next(m for n, m in _lines(logs, lock, '/contact_velocity') if n == 'wheel')
        assert 'namespace' in line and '\n' not in line
        assert 'publish_clock' in next(m for n, m in _lines(logs, lock, '/clock'))
    finally:
        for sp in spinners:
            sp.close()
        for n in nodes:
            n.destroy_node()
