"""Every use of rclpy's private API, in one place, against the pinned rclpy 7.1.6 (Jazzy).

No other squeal_ros module touches a private rclpy name
(``test/unit/test_rclpy_private_names.py`` greps for them); each function here says why no
public API does the job and which rclpy release would let it go.

* :func:`guard_lifecycle_transitions`: rclpy issue #1209 - a ``ChangeState``
  request with a transition id that is not valid in the current state raises
  ``RCLError: Transition is not registered`` inside the service callback, which
  ends the executor's spin and the node.  Fixed upstream by rclpy PR #1319, not in
  7.1.6.  The guard answers such a request ``success: false`` and logs one line.
* :func:`lifecycle_state_label`: ``LifecycleNode`` has no public getter of the
  current state (only the ``~/get_state`` service).
* :func:`parameter_overrides`: the overrides (``-p``, params files) a node was
  started with, read before any declaration so that a typo is refused by name
  (rclpy ignores an override no declaration asks for); no public API exists.
* :data:`RCLError`, :data:`WaitSet`: the rcl error type that ``rclpy.init``
  raises, and the rcl wait set (the mechanism of ``rclpy.wait_for_message``) that
  :mod:`~squeal_ros.nodes.take_thread` waits on; rclpy exports neither.
"""
from __future__ import annotations

from typing import Any

from rclpy.impl.implementation_singleton import rclpy_implementation as _impl

#: the exception rcl calls raise (``rclpy._rclpy_pybind11.RCLError``)
RCLError = _impl.RCLError
#: the rcl wait set (``rclpy._rclpy_pybind11.WaitSet``)
WaitSet = _impl.WaitSet

#: where each private name lives, for the tests that check this module against rclpy
PRIVATE_NAMES = ('_state_machine', '_service_change_state', '_parameter_overrides')


def parameter_overrides(node) -> dict[str, Any]:
    """The node's parameter overrides by name (the dict itself: an entry removed or
    replaced here changes what the next ``declare_parameter`` takes)."""
    return node._parameter_overrides


def lifecycle_state_label(node) -> str:
    """Label of a LifecycleNode's current state ('unconfigured', 'inactive', ...)."""
    return node._state_machine.current_state[1]


def valid_transition_ids(node) -> set[int]:
    """Ids of the transitions valid in the node's current state."""
    return {t[0] for t in node._state_machine.available_transitions}


def guard_lifecycle_transitions(node, on_refused=None) -> None:
    """Answer a ``~/change_state`` request that is invalid in the current state with
    ``success: false`` instead of letting rcl's error end the node (rclpy#1209).

    A request by label is resolved among the current state's transitions by rclpy
    already (an unknown label gets ``success: false``); a request by id is checked
    here against the same list.  ``on_refused(text)`` gets one line per refusal.
    """
    service = node._service_change_state
    plain = service.callback

    def change_state(req, resp):
        tid = req.transition.id
        if not req.transition.label and tid not in valid_transition_ids(node):
            if on_refused is not None:
                on_refused(f'change_state refused: transition id {tid} is not valid in state '
                           f'{lifecycle_state_label(node)}; allowed: '
                           f'{sorted(valid_transition_ids(node))}')
            resp.success = False
            return resp
        try:
            return plain(req, resp)
        except RCLError as err:     # a transition that became invalid meanwhile
            if on_refused is not None:
                on_refused(f'change_state refused: {err}'.split(', at ')[0])
            resp.success = False
            return resp

    service.callback = change_state
