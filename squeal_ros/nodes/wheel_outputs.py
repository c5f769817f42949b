"""The wheel's outputs: its publishers and what it says about the graph (messages out).

:class:`WheelOutputs` is created by :class:`~squeal_ros.nodes.wheel.WheelNode` on
configure and holds every publisher of a configured wheel: the block streams
(``contact_velocity``, ``friction_force``, ``sound_pressure``, ``observer_velocity``
with observers, ``feedback_force`` only while built-in feedback is on), ``/clock``
only while ``publish_clock`` is true, and ``/diagnostics``; and the two
:class:`~squeal_ros.nodes.publisher_watch.PublisherWatch` of the conflicts it can see.
The publishers are removed by the node's teardown.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from .blocks import BlockMessage
from .publisher_watch import PublisherWatch
from .qos import BLOCK_QOS, CLOCK_QOS, OUTPUT_QOS


class WheelOutputs:
    """The publishers of one configured wheel (see the module docstring)."""

    def __init__(self, node, model, publish_clock: bool):
        self.node = node
        # every topic name literal: test/unit/test_record_topics.py reads them
        self.pub_v = node.create_publisher(Float64MultiArray, 'contact_velocity', BLOCK_QOS)
        self.pub_f = node.create_publisher(Float64MultiArray, 'friction_force', BLOCK_QOS)
        self.pub_fb = None
        self.sync_feedback(model)
        self.sound = SimpleNamespace(pub=node.create_publisher(Float64MultiArray,
                                                               'sound_pressure', BLOCK_QOS))
        self.pub_obs = None
        self.ensure_observers(model)
        # one reused message per stream (nodes/blocks.py)
        self._msg = {k: BlockMessage() for k in ('v', 'f', 'p', 'obs', 'fb')}
        self.pub_clock = node.create_publisher(Clock, '/clock', CLOCK_QOS) if publish_clock \
            else None
        self.pub_diag = node.create_publisher(DiagnosticArray, '/diagnostics', OUTPUT_QOS)
        self.watch_v = PublisherWatch(
            node, 'contact_velocity', 'another wheel streams in this namespace and the blocks '
            'interleave; give each wheel its own namespace (--ros-args -r __ns:=/NAME)')
        self.watch_clock = PublisherWatch(
            node, '/clock', 'another node publishes the simulation clock too, so /clock steps '
            'back; set publish_clock false on all wheels but one')

    def ensure_observers(self, model) -> None:
        """Advertise observer_velocity once the model has observer points."""
        if model.modes.g_observers.shape[0] and self.pub_obs is None:
            self.pub_obs = self.node.create_publisher(Float64MultiArray, 'observer_velocity',
                                                      BLOCK_QOS)

    def sync_feedback(self, model) -> None:
        """Advertise feedback_force only while the model has built-in feedback."""
        if model.feedback is not None and self.pub_fb is None:
            self.pub_fb = self.node.create_publisher(Float64MultiArray, 'feedback_force',
                                                     BLOCK_QOS)
        elif model.feedback is None and self.pub_fb is not None:
            pub, self.pub_fb = self.pub_fb, None
            self.node.destroy_publisher(pub)

    def switch_clock(self, on: bool) -> None:
        """Advertise /clock only while publish_clock is true (pacing thread)."""
        if on:
            self.pub_clock = self.node.create_publisher(Clock, '/clock', CLOCK_QOS)
        else:
            pub, self.pub_clock = self.pub_clock, None
            self.node.destroy_publisher(pub)

    def publish(self, core, blk) -> None:
        """One block on every stream (v and F first: the control path), then /clock."""
        if len(blk.t):
            m = self._msg
            t = np.ascontiguousarray(blk.t, dtype=np.float64).tobytes()   # once per block
            self.pub_v.publish(m['v'].fill(t, blk.velocity))
            self.pub_f.publish(m['f'].fill(t, blk.friction_force))
            p = core.pressure(blk)           # sound_pressure, after v and F
            if p is not None:
                self.sound.pub.publish(m['p'].fill(t, p))
            if self.pub_obs is not None and blk.observer_velocity.shape[0]:
                self.pub_obs.publish(m['obs'].fill(t, *blk.observer_velocity))
            if self.pub_fb is not None and core.sim.model.feedback is not None:
                self.pub_fb.publish(m['fb'].fill(t, blk.feedback_force))
        if self.pub_clock is not None:
            ns = int(round(core.sim.sample * core.dt * 1e9))
            self.pub_clock.publish(Clock(clock=Time(sec=ns // 10**9, nanosec=ns % 10**9)))

    def check_graph(self, now: float) -> None:
        """Count the publishers of contact_velocity (and /clock when published here)."""
        self.watch_v.check(now)
        if self.pub_clock is not None:
            self.watch_clock.check(now)

    def publish_diagnostics(self, status) -> None:
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.pub_diag.publish(msg)
