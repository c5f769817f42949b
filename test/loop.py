"""Run a wheel and a controller in-process until a given simulation time.

The test harness of closed loops (``test/ros/test_controller.py``,
``benchmarks/bench_active_latency.py``):
``run_closed_loop(context, 0.3, wheel=[...], controller=[...])`` returns the
contact velocity stream and the wheel's problem counts.
"""
from __future__ import annotations

import time

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray

from squeal_ros.nodes.blocks import read_block
from squeal_ros.nodes.controller import ControllerNode
from squeal_ros.nodes.wheel import WheelNode


def run_closed_loop(context: Context, seconds: float, wheel: list[Parameter] = (),
                    controller: list[Parameter] = (), *, settle: float = 1.0,
                    timeout: float = 120.0) -> tuple[np.ndarray, np.ndarray, dict]:
    """Wheel + controller on one executor until ``seconds`` of simulation time.

    ``wheel`` and ``controller`` are parameter overrides.  Discovery gets ``settle``
    seconds before the wheel starts; the run stops after ``timeout`` wall seconds at
    the latest.  Returns (t, v) of every contact_velocity block received and the
    wheel's counts (late samples, lockstep timeouts, ...).
    """
    w = WheelNode(context=context, autostart=False, parameter_overrides=list(wheel))
    c = ControllerNode(context=context, parameter_overrides=list(controller))
    sink = rclpy.create_node('closed_loop_sink', context=context)
    got: list[tuple[np.ndarray, np.ndarray]] = []
    sink.create_subscription(Float64MultiArray, 'contact_velocity',
                             lambda m: got.append(read_block(m)), 1000)
    ex = SingleThreadedExecutor(context=context)
    nodes = (w, c, sink)
    try:
        for n in nodes:
            ex.add_node(n)
        t0 = time.monotonic()
        while time.monotonic() - t0 < settle:
            ex.spin_once(timeout_sec=0.02)
        w.start()
        deadline = time.monotonic() + timeout
        while (not got or got[-1][0][-1] < seconds) and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.01)
        w.stop()
        counts = w.counts()
    finally:
        ex.shutdown()
        for n in nodes:
            n.destroy_node()
    if not got:
        return np.zeros(0), np.zeros(0), counts
    return (np.concatenate([g[0] for g in got]), np.concatenate([g[1] for g in got]), counts)
