"""The compat module against the pinned rclpy: the private names it relies on exist
and behave as it assumes (so an rclpy upgrade that moves them fails here first)."""
import importlib.metadata

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.lifecycle import LifecycleNode
from rclpy.parameter import Parameter

from squeal_ros.nodes import rclpy_compat

# ------------------------------------------------------------ no private rclpy elsewhere


def test_pinned_rclpy_has_what_the_compat_module_reads(ros_context):
    assert importlib.metadata.version('ros-jazzy-rclpy') == '7.1.6'
    node = LifecycleNode('compat_probe', context=ros_context,
                         parameter_overrides=[Parameter('x', value=2.0)])
    try:
        for name in rclpy_compat.PRIVATE_NAMES:
            assert hasattr(node, name), name
        assert set(rclpy_compat.parameter_overrides(node)) == {'x'}
        assert rclpy_compat.lifecycle_state_label(node) == 'unconfigured'
        assert rclpy_compat.valid_transition_ids(node) == {
            Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_UNCONFIGURED_SHUTDOWN}
        refused = []
        rclpy_compat.guard_lifecycle_transitions(node, refused.append)
        cb = node._service_change_state.callback
        resp = cb(ChangeState.Request(transition=Transition(id=Transition.TRANSITION_ACTIVATE)),
                  ChangeState.Response())
        assert resp.success is False and len(refused) == 1 and 'id 3' in refused[0]
        assert rclpy_compat.lifecycle_state_label(node) == 'unconfigured'
        resp = cb(ChangeState.Request(transition=Transition(id=Transition.TRANSITION_CONFIGURE)),
                  ChangeState.Response())
        assert resp.success is True
        assert rclpy_compat.lifecycle_state_label(node) == 'inactive'
        assert issubclass(rclpy_compat.RCLError, Exception)
        assert callable(rclpy_compat.WaitSet)
    finally:
        node.destroy_node()
