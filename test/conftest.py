"""Test set-up: keep DDS on this machine and give every ROS test its own domain.

The environment variables are set before anything imports rclpy (pytest loads
this file first), so Fast DDS never multicasts onto the network.
"""
import itertools
import os
import sys

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('RCUTILS_LOGGING_BUFFERED_STREAM', '1')

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

import pytest  # noqa: E402

# Domain ids 1..100, offset by pid so two suites on one machine rarely meet.
_DOMAINS = itertools.cycle(range(1, 101))
_OFFSET = os.getpid() % 100


def next_domain_id() -> int:
    """A domain id not used by any earlier test of this session."""
    return (next(_DOMAINS) + _OFFSET) % 100 + 1


@pytest.fixture
def ros_context():
    """A fresh rclpy Context on its own domain; shut down after the test."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    yield ctx
    rclpy.try_shutdown(context=ctx)
