"""The ros tier: nodes in this process, no other process (test/tier_guard.py)."""
import pytest

from tier_guard import guard_hooks
from wheel_probe import Probe, overrides

pytest_runtest_setup, pytest_runtest_call, pytest_runtest_teardown = \
    guard_hooks('ros', {'process'})


@pytest.fixture
def harness(ros_context):
    """``harness(**params)``: a wheel with these parameters and its probe
    (test/wheel_probe.py; ``block_depth``: the probe's block history), closed after the
    test."""
    from squeal_ros.nodes.wheel import WheelNode
    made = []

    def make(autostart=True, cli_args=None, on_block=None, block_depth=None, **params):
        wheel = WheelNode(context=ros_context, autostart=autostart, cli_args=cli_args,
                          parameter_overrides=overrides(**params))
        probe = Probe(ros_context, wheel, on_block, block_depth)
        made.append(probe)
        return wheel, probe

    yield make
    for p in made:
        p.close()
