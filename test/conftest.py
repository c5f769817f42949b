"""Test set-up: keep DDS on this machine and give every ROS test its own domain.

The environment variables are set before anything imports rclpy (pytest loads
this file first), so Fast DDS never multicasts onto the network.
"""
import gc
import itertools
import os
import sys

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('RCUTILS_LOGGING_BUFFERED_STREAM', '1')
# topics over UDP loopback (the profile squeal_ros.nodes sets too), before rclpy loads
os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'squeal_ros', 'nodes',
    'fastdds_loopback.xml'))

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

import pytest  # noqa: E402


def _domain_range() -> range:
    """Domain ids for this suite: SQUEAL_TEST_DOMAINS=lo-hi (so that suites run side by
    side on one machine never share a domain), else 1..100; under pytest-xdist, worker k
    of n takes every n-th id of it, so that two workers never share one either."""
    text = os.environ.get('SQUEAL_TEST_DOMAINS', '')
    if text:
        lo, _, hi = text.partition('-')
        ids = range(int(lo), int(hi or lo) + 1)
    else:
        ids = range(1, 101)
    worker = os.environ.get('PYTEST_XDIST_WORKER', '')
    if worker.startswith('gw'):
        count = int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1'))
        ids = ids[int(worker[2:]) % count::count]
    return ids


_RANGE = _domain_range()
# cycle through the range, starting at an offset by pid so two suites rarely meet
_DOMAINS = itertools.cycle(_RANGE)
for _ in range(os.getpid() % len(_RANGE)):
    next(_DOMAINS)


def pytest_collection_finish(session):
    """Move what import and collection made (modules, test items) out of the garbage
    collector's sight, as the nodes' entry points do: its passes, which the in-process
    nodes wait on, then scan only what the tests make."""
    gc.freeze()


def pytest_collection_modifyitems(items):
    """The system tier (processes: the CLI end to end, colcon, Ctrl-C, DDS kill) is slow.

    Under pytest-xdist the ros tier's tests, which mostly wait on the nodes' real time,
    are spread evenly among the unit tier's, which compute: so that one worker computes
    while the other waits, rather than both waiting at the end.
    """
    system = os.path.join(ROOT, 'test', 'system') + os.sep
    for item in items:
        if str(item.path).startswith(system):
            item.add_marker(pytest.mark.slow)
    if os.environ.get('PYTEST_XDIST_WORKER'):
        ros = os.path.join(ROOT, 'test', 'ros') + os.sep
        waiting = [i for i in items if str(i.path).startswith(ros)]
        others = [i for i in items if not str(i.path).startswith(ros)]
        if waiting and others:
            step = len(others) / len(waiting)
            keyed = [(float(k), item) for k, item in enumerate(others)]
            keyed += [((k + 0.5) * step, item) for k, item in enumerate(waiting)]
            items[:] = [item for _, item in sorted(keyed, key=lambda pair: pair[0])]


def next_domain_id() -> int:
    """A domain id not used by the most recent earlier tests of this session."""
    return next(_DOMAINS)


@pytest.fixture
def ros_context():
    """A fresh rclpy Context on its own domain; shut down after the test."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    yield ctx
    # finalize this test's unreferenced nodes now: a node named like a later test's
    # (e.g. 'wheel') unregisters that name's /rosout publisher when it is finalized,
    # and a garbage collection during the later test would silence its /rosout
    gc.collect()
    rclpy.try_shutdown(context=ctx)


@pytest.fixture
def held_rig(ros_context):
    """A wheel without control watchdog spun on a thread, and a node to publish from."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from squeal_ros.nodes.wheel import WheelNode

    from helpers import Spinner
    # no watchdog: the held force must stay at the burst's last value
    wheel = WheelNode(context=ros_context,
                      parameter_overrides=[Parameter('control_watchdog', value=0.0)])
    pub_node = Node('held_publisher', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(wheel)
    sp = Spinner(ex)
    yield wheel, pub_node
    sp.close()
    wheel.destroy_node()
    pub_node.destroy_node()
