"""The inputs a ROS user sends the wheel: held scalar inputs from RELIABLE and
BEST_EFFORT publishers, parameter refusals in one format, absurd control block times,
the optional /clock and feedback_force topics."""
import time
import warnings

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Float64

from squeal_ros.nodes.blocks import make_block, make_rows
from squeal_ros.nodes.wheel import BLOCK_QOS, WheelNode

from helpers import HELD, Spinner, wait

# ---------------------------------------------------------------- held scalar inputs


# --------------------------------------------------------------- 4. inputs a ROS user sends
@pytest.fixture
def wheel_probe(ros_context):
    made = []

    def make(**params):
        wheel = WheelNode(context=ros_context, parameter_overrides=[
            Parameter(k.replace('__', '.'), value=v) for k, v in params.items()])
        probe = Node('probe', context=ros_context)
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(wheel)
        ex.add_node(probe)
        made.append((Spinner(ex), wheel, probe))
        return wheel, probe

    yield make
    for spin, wheel, probe in made:
        spin.close()
        wheel.destroy_node()
        probe.destroy_node()


def test_best_effort_scalar_inputs_are_taken_and_the_parameter_follows_v(wheel_probe):
    wheel, probe = wheel_probe(control_watchdog=0.0)      # the held force stays
    pub_V = probe.create_publisher(Float64, 'crabbing_speed', qos_profile_sensor_data)
    pub_u = probe.create_publisher(Float64, 'control_force', qos_profile_sensor_data)
    wait(lambda: pub_V.get_subscription_count() and pub_u.get_subscription_count(), 10,
         'BEST_EFFORT publishers matched')

    def param():
        return wheel.get_parameter('crabbing_speed').value

    pub_u.publish(Float64(data=0.25))
    pub_V.publish(Float64(data=2.5e-5))
    wait(lambda: wheel.crabbing_speed == 2.5e-5 and param() == 2.5e-5, 10, 'V from topic')
    wait(lambda: wheel.held_control_force == 0.25, 5, 'control force from a BEST_EFFORT publisher')
    # the later of parameter and topic wins; the parameter always reads the V in use
    (res,) = wheel.set_parameters([Parameter('crabbing_speed', value=3e-5)])
    assert res.successful
    wait(lambda: wheel.crabbing_speed == 3e-5, 5, 'V from the parameter')
    pub_V.publish(Float64(data=1e-5))
    wait(lambda: wheel.crabbing_speed == 1e-5 and param() == 1e-5, 10, 'V from topic again')
    # a refused topic value changes neither
    pub_V.publish(Float64(data=-1.0))
    time.sleep(0.3)
    assert wheel.crabbing_speed == 1e-5 and param() == 1e-5
    # a V stream at 200 Hz sets the parameter at most every 50 ms, ending at the last V
    from rcl_interfaces.msg import ParameterEvent
    events = []
    probe.create_subscription(
        ParameterEvent, '/parameter_events',
        lambda m: events.extend(p for p in m.changed_parameters
                                if m.node == '/wheel' and p.name == 'crabbing_speed'), 100)
    pub_V.publish(Float64(data=2e-5))                  # the event stream is live once it
    wait(lambda: events, 10, 'a parameter event')      # shows a change
    time.sleep(0.1)
    events.clear()
    t0 = time.monotonic()
    for i in range(100):
        pub_V.publish(Float64(data=(20 + i) * 1e-6))
        time.sleep(0.005)
    span = time.monotonic() - t0
    last = (20 + 99) * 1e-6
    wait(lambda: param() == last, 5, 'the last V mirrored')
    time.sleep(0.2)
    assert wheel.crabbing_speed == last
    assert 2 <= len(events) <= span / 0.05 + 3, (len(events), span)


def test_every_refusal_names_the_parameter_in_one_format(wheel_probe, ros_context):
    from rclpy.parameter_client import AsyncParameterClient

    from squeal_ros.nodes.controller import ControllerNode
    wheel, probe = wheel_probe()
    client = AsyncParameterClient(probe, 'wheel')
    assert client.wait_for_services(timeout_sec=10.0)

    def call(params):
        fut = client.set_parameters(params)
        wait(fut.done, 15, 'set_parameters')
        return fut.result().results

    cases = [
        (Parameter('crabbing_speed', value=20.0),
         'crabbing_speed: 20 is out of range; allowed: [0, 10] m/s'),
        (Parameter('modes.m', value=[100]),
         'modes.m: 100 is out of range; allowed: list of values in [0, 60]'),
        (Parameter('frction.gamma', value=1.0),
         'frction.gamma: no parameter of node /wheel; did you mean friction.gamma?'),
        (Parameter('window_duration', value=0.2),
         'window_duration: a parameter of the spectrum node, not of node /wheel'),
        (Parameter('time_step', value=1e-6), 'time_step: read-only while the node runs'),
        (Parameter('friction.law', value=3), 'friction.law: 3 is not a string; allowed: '),
        (Parameter('', value=1.0), "'': an empty parameter name"),
    ]
    for param, want in cases:
        (res,) = call([param])
        assert not res.successful and res.reason.startswith(want), (param.name, res.reason)
        assert '\n' not in res.reason
    assert '' not in wheel._parameters and not wheel.has_parameter('frction.gamma')
    # in-process calls and other nodes get the same
    (res,) = wheel.set_parameters([Parameter('', value=1.0)])
    assert not res.successful and '' not in wheel._parameters
    ctl = ControllerNode(context=ros_context)
    try:
        (res,) = ctl.set_parameters([Parameter('force_limit', value=1e5)])
        assert res.reason == 'force_limit: 100000 is out of range; allowed: (0, 10000] N'
        res = ctl.set_parameters_atomically([Parameter('strategy', value='magic')])
        assert res.reason.startswith("strategy: 'magic' is not allowed; allowed: one of")
    finally:
        ctl.destroy_node()


def test_publish_clock_false_advertises_no_clock(wheel_probe):
    from rosgraph_msgs.msg import Clock
    wheel, probe = wheel_probe(publish_clock=False)
    ticks = []
    probe.create_subscription(Clock, '/clock', ticks.append, 10)
    from std_msgs.msg import Float64MultiArray
    blocks = []
    probe.create_subscription(Float64MultiArray, 'contact_velocity', blocks.append, BLOCK_QOS)
    wait(lambda: len(blocks) >= 20, 20, 'blocks')         # discovery is long done
    assert probe.count_publishers('/clock') == 0 and not ticks
    (res,) = wheel.set_parameters([Parameter('publish_clock', value=True)])
    assert res.successful
    wait(lambda: probe.count_publishers('/clock') == 1 and ticks, 10, '/clock on')
    wheel.set_parameters([Parameter('publish_clock', value=False)])
    wait(lambda: probe.count_publishers('/clock') == 0, 10, '/clock off')


# --------------------------------------------------------------- 8. absurd block times
def test_absurd_control_block_times_are_refused_without_numpy_warnings(wheel_probe):
    wheel, _ = wheel_probe()
    before = wheel.counts()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        wheel._on_control_block(make_block(np.array([1e308, 1.5e308]), np.zeros(2)))
        wheel._on_control_block(make_block(np.array([-1.7e308, 1.7e308]), np.zeros(2)))
        wheel._on_control_block(make_block(np.array([-1.7e308, -1e308]), np.zeros(2)))
        wheel._on_control_block(make_rows((np.array([0.0, 1e308]), np.array([1e308, 0.0]))))
    assert [str(w.message) for w in caught] == []
    after = wheel.counts()
    assert after['control_force_block.out_of_horizon'] - \
        before['control_force_block.out_of_horizon'] == 2
    assert after['control_force_block.late'] - before['control_force_block.late'] == 1
    assert after['control_force_block.absurd'] - before['control_force_block.absurd'] == 1


def test_feedback_force_is_advertised_only_with_feedback_on(ros_context):
    wheel = WheelNode(context=ros_context)
    other = Node('graph_probe', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(wheel)
    sp = Spinner(ex)
    try:
        count = lambda: other.count_publishers('/feedback_force')  # noqa: E731
        wait(lambda: other.count_publishers('/contact_velocity') == 1, 10, 'discovery')
        time.sleep(0.5)
        assert count() == 0, 'feedback_force advertised with feedback off'
        res = wheel.set_parameters_atomically([Parameter('feedback.enabled', value=True),
                                               Parameter('feedback.gain', value=1.0)])
        assert res.successful, res.reason
        wait(lambda: count() == 1, 10, 'feedback_force advertised with feedback on')
        res = wheel.set_parameters([Parameter('feedback.enabled', value=False)])[0]
        assert res.successful, res.reason
        wait(lambda: count() == 0, 10, 'feedback_force withdrawn with feedback off')
    finally:
        sp.close()
        wheel.destroy_node()
        other.destroy_node()


@pytest.mark.parametrize('topic', list(HELD))
def test_a_best_effort_publisher_is_heard(held_rig, topic):
    wheel, node = held_rig
    value, in_force = HELD[topic]
    pub = node.create_publisher(Float64, topic, qos_profile_sensor_data)
    wait(lambda: pub.get_subscription_count() >= 1, 10, f'a BEST_EFFORT match on {topic}')
    want = value(4321)
    end = time.monotonic() + 10
    while time.monotonic() < end and in_force(wheel) != want:
        pub.publish(Float64(data=want))
        time.sleep(0.1)
    assert in_force(wheel) == want, f'{topic}: a BEST_EFFORT publisher is not heard'
