"""Every ChangeState request the wheel cannot take is answered ``success: false``
(rclpy#1209: rclpy 7.1.6 lets such a request by id end the node).

A manager calls ``/wheel/change_state`` with every transition id 0-99 and 255 and
with every transition label of the graph (and two that are none), in each primary
state; the invalid ones must be refused, the state unchanged and the wheel
answering; the valid ones are then taken to reach the next state.
"""
import threading

import pytest
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetAvailableTransitions, GetState
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from squeal_ros.nodes.wheel import WheelNode

from helpers import Spinner

IDS = list(range(100)) + [255]


class Client:
    def __init__(self, ctx):
        self.node = Node('lifecycle_client', context=ctx)
        n = self.node
        self.change = n.create_client(ChangeState, '/wheel/change_state')
        self.get = n.create_client(GetState, '/wheel/get_state')
        self.graph = n.create_client(GetAvailableTransitions, '/wheel/get_transition_graph')
        self.avail = n.create_client(GetAvailableTransitions,
                                     '/wheel/get_available_transitions')
        for c in (self.change, self.get, self.graph, self.avail):
            assert c.wait_for_service(timeout_sec=10)

    def call(self, client, req, timeout=5.0):
        done = threading.Event()
        fut = client.call_async(req)
        fut.add_done_callback(lambda _: done.set())
        assert done.wait(timeout), f'the wheel did not answer {req} (did it die?)'
        return fut.result()

    def state(self):
        return self.call(self.get, GetState.Request()).current_state.label

    def by_id(self, tid):
        return self.call(self.change, ChangeState.Request(transition=Transition(id=tid))).success

    def by_label(self, label):
        return self.call(self.change, ChangeState.Request(
            transition=Transition(label=label))).success

    def valid(self):
        res = self.call(self.avail, GetAvailableTransitions.Request())
        return {(d.transition.id, d.transition.label) for d in res.available_transitions}

    def labels(self):
        res = self.call(self.graph, GetAvailableTransitions.Request())
        return sorted({d.transition.label for d in res.available_transitions})


@pytest.fixture
def wheel_and_client(ros_context):
    wheel = WheelNode(context=ros_context,
                      parameter_overrides=[Parameter('autostart', value=False)])
    client = Client(ros_context)
    spinners = []
    for node in (wheel, client.node):
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(node)
        spinners.append(Spinner(ex))
    yield wheel, client
    for sp in spinners:
        sp.close()
    wheel.destroy_node()
    client.node.destroy_node()


def test_every_invalid_transition_is_refused_in_every_primary_state(wheel_and_client):
    wheel, c = wheel_and_client
    labels = c.labels() + ['no_such_transition', '']
    assert {'configure', 'activate', 'deactivate', 'cleanup', 'shutdown'} <= set(labels)
    # unconfigured -(configure)-> inactive -(activate)-> active
    for state, step in (('unconfigured', 'configure'), ('inactive', 'activate'),
                        ('active', None)):
        assert c.state() == state
        valid = c.valid()
        valid_ids = {i for i, _ in valid}
        valid_labels = {lab for _, lab in valid}
        assert valid_ids, state
        for tid in IDS:
            if tid in valid_ids:
                continue
            assert c.by_id(tid) is False, f'id {tid} in {state}'
        for label in labels:
            if label in valid_labels:
                continue
            assert c.by_label(label) is False, f'label {label!r} in {state}'
        assert c.state() == state, 'a refused request changed the state'
        assert wheel.context.ok()
        if step:
            assert c.by_label(step)
    # the wheel still streams and still takes a valid request
    assert c.by_id(Transition.TRANSITION_DEACTIVATE)
    assert c.state() == 'inactive'
    assert c.by_id(Transition.TRANSITION_ACTIVATE)
    assert c.state() == 'active'
