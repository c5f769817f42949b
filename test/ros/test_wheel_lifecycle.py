"""The wheel as a managed node, driven only through the standard lifecycle interfaces.

A manager node calls ``/wheel/change_state`` and ``/wheel/get_state``
(lifecycle_msgs) and listens to ``/wheel/transition_event`` and ``/rosout``, as a
lifecycle manager would; a probe records the blocks.  The wheel runs on its own
executor thread, started with ``autostart:=false`` so that it waits unconfigured.
"""
import threading
import time

import numpy as np
import pytest
from lifecycle_msgs.msg import State, Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetState
from rcl_interfaces.msg import Log
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

from squeal_ros.model.iteration import Simulator
from squeal_ros.model.system import build_model
from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.wheel import BLOCK_QOS, WheelNode

import helpers
from helpers import Spinner

DT = 6e-6


class Manager:
    """The lifecycle manager's side: services, transition events, rosout, blocks."""

    def __init__(self, ctx, wheel):
        self.node = Node('manager', context=ctx)
        n = self.node
        self.lock = threading.Lock()
        self.blocks, self.events, self.logs = [], [], []
        self.change = n.create_client(ChangeState, '/wheel/change_state')
        self.get = n.create_client(GetState, '/wheel/get_state')
        self.setp = n.create_client(SetParameters, '/wheel/set_parameters')
        n.create_subscription(TransitionEvent, '/wheel/transition_event',
                              lambda m: self._add(self.events, m), 10)
        # /rosout is TRANSIENT_LOCAL: a subscriber that matches late still gets the line
        rosout_qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                durability=DurabilityPolicy.TRANSIENT_LOCAL)
        n.create_subscription(Log, '/rosout', lambda m: self._add(self.logs, m), rosout_qos)
        n.create_subscription(Float64MultiArray, 'contact_velocity', self._block, BLOCK_QOS)
        self.spinners = []
        for node in (wheel, n):
            ex = SingleThreadedExecutor(context=ctx)
            ex.add_node(node)
            self.spinners.append(Spinner(ex))
        self.wheel = wheel
        for c in (self.change, self.get, self.setp):
            assert c.wait_for_service(timeout_sec=10)

    def _add(self, where, msg):
        with self.lock:
            where.append(msg)

    def _block(self, msg):
        t, x = read_block(msg)
        self._add(self.blocks, (t.copy(), x.copy()))

    def _call(self, client, req):
        done = threading.Event()
        fut = client.call_async(req)
        fut.add_done_callback(lambda _: done.set())
        assert done.wait(30), 'no answer'
        return fut.result()

    def transition(self, tid: int) -> bool:
        return self._call(self.change, ChangeState.Request(
            transition=Transition(id=tid))).success

    def state(self) -> str:
        return self._call(self.get, GetState.Request()).current_state.label

    def n_blocks(self):
        with self.lock:
            return len(self.blocks)

    def wait(self, pred, timeout, what):
        helpers.wait(pred, timeout, what, period=0.01)

    def close(self):
        for sp in self.spinners:
            sp.close()
        self.wheel.destroy_node()
        self.node.destroy_node()


@pytest.fixture
def manager(ros_context):
    made = []

    def make(**kw):
        wheel = WheelNode(context=ros_context, **kw)
        m = Manager(ros_context, wheel)
        made.append(m)
        return m
    yield make
    for m in made:
        m.close()


def test_every_transition_through_the_services_and_the_pause_keeps_the_modal_state(manager):
    m = manager(parameter_overrides=[Parameter('autostart', value=False)])
    assert m.state() == 'unconfigured'
    time.sleep(0.3)
    assert m.n_blocks() == 0 and m.wheel._sim is None
    assert m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.state() == 'inactive'
    time.sleep(0.5)
    assert m.n_blocks() == 0, 'no blocks while inactive'
    assert m.transition(Transition.TRANSITION_ACTIVATE)
    assert m.state() == 'active'
    m.wait(lambda: m.n_blocks() >= 30, 20, '30 blocks')
    assert m.transition(Transition.TRANSITION_DEACTIVATE)
    assert m.state() == 'inactive'
    time.sleep(0.3)                                   # blocks already sent arrive
    paused = m.n_blocks()
    time.sleep(1.0)
    assert m.n_blocks() == paused, 'a block was published while inactive'
    assert m.transition(Transition.TRANSITION_ACTIVATE)
    m.wait(lambda: m.n_blocks() >= paused + 30, 20, '30 blocks after reactivation')
    assert m.transition(Transition.TRANSITION_DEACTIVATE)
    time.sleep(0.3)
    with m.lock:
        blocks = list(m.blocks)
    # one stream across the pause: the next block starts at the next sample ...
    t = np.concatenate([b[0] for b in blocks])
    v = np.concatenate([b[1] for b in blocks])
    k = np.rint(t / DT).astype(np.int64)
    assert k[0] == 0 and np.array_equal(k, np.arange(k.size)), 'gap or overlap in time'
    # ... and the same modal state: v equals the uninterrupted offline run, bit for bit
    ref = Simulator(build_model({})).advance(k.size)
    assert np.array_equal(v, ref.velocity)
    assert m.transition(Transition.TRANSITION_CLEANUP)
    assert m.state() == 'unconfigured'
    m.wait(lambda: m.node.count_publishers('/contact_velocity') == 0, 10, 'topics removed')
    assert m.transition(Transition.TRANSITION_CONFIGURE)       # configurable again
    assert m.transition(Transition.TRANSITION_INACTIVE_SHUTDOWN)
    assert m.state() == 'finalized'
    S = State
    pairs = {'configure': (S.PRIMARY_STATE_UNCONFIGURED, S.TRANSITION_STATE_CONFIGURING,
                           S.PRIMARY_STATE_INACTIVE),
             'activate': (S.PRIMARY_STATE_INACTIVE, S.TRANSITION_STATE_ACTIVATING,
                          S.PRIMARY_STATE_ACTIVE),
             'deactivate': (S.PRIMARY_STATE_ACTIVE, S.TRANSITION_STATE_DEACTIVATING,
                            S.PRIMARY_STATE_INACTIVE),
             'cleanup': (S.PRIMARY_STATE_INACTIVE, S.TRANSITION_STATE_CLEANINGUP,
                         S.PRIMARY_STATE_UNCONFIGURED),
             'shutdown': (S.PRIMARY_STATE_INACTIVE, S.TRANSITION_STATE_SHUTTINGDOWN,
                          S.PRIMARY_STATE_FINALIZED)}
    expected = []
    for name in ('configure', 'activate', 'deactivate', 'activate', 'deactivate', 'cleanup',
                 'configure', 'shutdown'):
        a, via, b = pairs[name]
        expected += [(a, via), (via, b)]
    m.wait(lambda: len(m.events) >= len(expected), 10, 'transition events')
    with m.lock:
        seen = [(e.start_state.id, e.goal_state.id) for e in m.events]
    assert seen == expected


def test_configure_with_a_bad_params_file_fails_with_the_reason(manager, tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('wheel:\n  ros__parameters:\n    autostart: false\n'
                    '    friction.stick_slope: 5000.0\n')
    m = manager(cli_args=['--ros-args', '--params-file', str(path)])
    assert m.state() == 'unconfigured'
    assert not m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.state() == 'unconfigured'
    reason = m.wheel.transition_reason
    assert reason.startswith('friction.stick_slope:') and 'allowed' in reason
    assert '\n' not in reason
    m.wait(lambda: any('configure refused: friction.stick_slope' in log.msg
                       for log in list(m.logs)), 20, 'the reason on /rosout')
    assert m.n_blocks() == 0
    # corrected through the parameter service, configure succeeds
    res = m._call(m.setp, SetParameters.Request(parameters=[
        Parameter('friction.stick_slope', value=-1e5).to_parameter_msg()]))
    assert res.results[0].successful
    assert m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.transition(Transition.TRANSITION_ACTIVATE)
    m.wait(lambda: m.n_blocks() >= 5, 20, 'blocks')


def test_an_inconsistent_model_is_refused_at_configure(manager):
    # each value is in its range, together they are not: Δt too coarse for the modes
    m = manager(parameter_overrides=[Parameter('autostart', value=False),
                                     Parameter('time_step', value=0.001)])
    assert not m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.state() == 'unconfigured'
    assert m.wheel.transition_reason.startswith('time_step:')
    assert 'too large for the highest mode' in m.wheel.transition_reason


def test_autostart_streams_at_once_and_the_python_api_still_starts_and_stops(manager):
    m = manager()
    assert m.state() == 'active'
    m.wait(lambda: m.n_blocks() >= 5, 20, 'blocks at once')
    m.wheel.stop()
    assert m.state() == 'inactive'
    n = m.n_blocks()
    time.sleep(0.5)
    assert m.n_blocks() <= n + 1


def _pacing_threads():
    return [t for t in threading.enumerate() if t.name == 'wheel-pacing' and t.is_alive()]


def _events(m):
    time.sleep(0.2)                                   # none beyond those awaited
    with m.lock:
        return [(e.start_state.id, e.goal_state.id) for e in m.events]


def test_shutdown_from_active_ends_the_stream_and_removes_the_topics(manager):
    m = manager(parameter_overrides=[Parameter('autostart', value=False)])
    assert m.transition(Transition.TRANSITION_CONFIGURE)
    assert m.transition(Transition.TRANSITION_ACTIVATE)
    m.wait(lambda: m.n_blocks() >= 10, 20, '10 blocks')
    assert m.transition(Transition.TRANSITION_ACTIVE_SHUTDOWN)
    assert m.state() == 'finalized'
    time.sleep(0.3)                                   # blocks already sent arrive
    n = m.n_blocks()
    time.sleep(1.0)
    assert m.n_blocks() == n, 'a block was published after shutdown'
    m.wait(lambda: m.node.count_publishers('/contact_velocity') == 0, 10, 'topics removed')
    assert _pacing_threads() == [] and m.wheel._sim is None
    S = State
    m.wait(lambda: len(m.events) >= 6, 10, 'transition events')
    assert _events(m) == [
        (S.PRIMARY_STATE_UNCONFIGURED, S.TRANSITION_STATE_CONFIGURING),
        (S.TRANSITION_STATE_CONFIGURING, S.PRIMARY_STATE_INACTIVE),
        (S.PRIMARY_STATE_INACTIVE, S.TRANSITION_STATE_ACTIVATING),
        (S.TRANSITION_STATE_ACTIVATING, S.PRIMARY_STATE_ACTIVE),
        (S.PRIMARY_STATE_ACTIVE, S.TRANSITION_STATE_SHUTTINGDOWN),
        (S.TRANSITION_STATE_SHUTTINGDOWN, S.PRIMARY_STATE_FINALIZED)]


def test_shutdown_from_unconfigured_finalizes_without_a_stream(manager):
    m = manager(parameter_overrides=[Parameter('autostart', value=False)])
    assert m.state() == 'unconfigured'
    assert m.transition(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
    assert m.state() == 'finalized'
    time.sleep(0.5)
    assert m.n_blocks() == 0 and m.node.count_publishers('/contact_velocity') == 0
    assert _pacing_threads() == [] and m.wheel._sim is None
    S = State
    m.wait(lambda: len(m.events) >= 2, 10, 'transition events')
    assert _events(m) == [(S.PRIMARY_STATE_UNCONFIGURED, S.TRANSITION_STATE_SHUTTINGDOWN),
                    (S.TRANSITION_STATE_SHUTTINGDOWN, S.PRIMARY_STATE_FINALIZED)]
