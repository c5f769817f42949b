"""The ``wheel`` node: a live, closed-loop squealing wheel on ROS 2 (a managed node).

One :class:`rclpy.lifecycle.LifecycleNode` over the ROS-free live core
(:class:`squeal_ros.live.wheel_core.WheelCore`: pacing, lockstep, the input
schedule and the counters): parameters in, core calls, messages out.  No physics
and no pacing logic live here.  Topics, QoS, control force, lockstep, pacing,
parameters, lifecycle and divergence are described in ``docs/nodes.md``; the QoS
profiles are :mod:`squeal_ros.nodes.qos`, the block format
:mod:`squeal_ros.live.block_format`.

Out: ``contact_velocity``, ``friction_force``, ``sound_pressure``, ``observer_velocity``
(with observers), ``feedback_force`` (with built-in feedback), ``/clock`` (with
``publish_clock``), ``/diagnostics``; in: ``crabbing_speed``, ``control_force``,
``rolling_speed`` (held scalars), ``control_force_block``.

Lifecycle: configure builds and validates the model, activate streams, deactivate
pauses with the modal state kept, cleanup/shutdown remove it; ``autostart``
(default true) configures and activates at start-up.  A ``ChangeState`` that is not
valid in the current state is answered ``success: false`` (rclpy#1209, guarded in
:mod:`~squeal_ros.nodes.rclpy_compat`).
"""
from __future__ import annotations

import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from std_msgs.msg import Float64, Float64MultiArray

from squeal_ros.live.wheel_config import (GROUPS, LAW_GROUPS, check_change, coerce_updates,
                                          configure_model, node_specs, wheel_values)
from squeal_ros.live.wheel_core import (CATCHUP_LIMIT, FLOOD_PER_BLOCK, HELD_TOPICS,  # noqa: F401
                                        KINDS, WheelCore, warm_up)
from squeal_ros.live.pacing_thread import PacingThread
from squeal_ros.model.law_validity import law_validity_note
from squeal_ros.model.margins import describe
from squeal_ros.model.system import Model
from squeal_ros.params import SPEC_BY_NAME, ParameterError
from squeal_ros.params.vehicle import vehicle_values
from .blocks import BlockError, read_block
from .entry import spin_node
from .mirror import ParameterMirror
from .qos import BLOCK_QOS, HELD_QOS
from .rclpy_compat import guard_lifecycle_transitions, lifecycle_state_label
from .reporting import ThrottledLog
from .ros_params import conform, declare_specs, declare_specs_lenient, empty_name_reason
from .wheel_outputs import WheelOutputs

SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE
_LEVEL = {'OK': DiagnosticStatus.OK, 'WARN': DiagnosticStatus.WARN,
          'ERROR': DiagnosticStatus.ERROR}


class WheelNode(LifecycleNode):
    """Streams the friction-driven disc in real time (see the module docstring).

    Parameters
    ----------
    node_name : ROS node name (default ``wheel``).
    autostart : True: configure and activate (stream at once); False: configure only
        (:meth:`start` activates); None (default): the ``autostart`` parameter decides
        (true = active, false = stay unconfigured for a lifecycle manager).
    **kwargs : passed to :class:`rclpy.node.Node` (``context``,
        ``parameter_overrides``, ``cli_args``, ``namespace``, ...).

    Raises
    ------
    ParameterError
        When the initial parameters (overrides, params files) are invalid.
    """

    def __init__(self, node_name: str = 'wheel', *, autostart: bool | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        self._thread: PacingThread | None = None
        self._core: WheelCore | None = None
        self._transition_reason = ''
        self._configure_error: ParameterError | None = None
        self._refusal_raised = False    # True: a refused configure is raised, not logged
        self._set_aside: dict[str, ParameterError] = {}
        self.mirroring = None      # see nodes/mirror.py (set by _setup's ParameterMirror)
        guard_lifecycle_transitions(self, lambda text: self.get_logger().warning(text))
        self._base_entities = set(self.publishers) | set(self.subscriptions) | set(self.timers)
        try:
            auto = declare_specs(self, [SPEC_BY_NAME['autostart']])['autostart']
            mode = ('active' if auto else 'unconfigured') if autostart is None else \
                ('active' if autostart else 'inactive')
            self._values = {'autostart': auto,
                            **self._declare(node_specs(), strict=mode != 'unconfigured')}
        except ParameterError:
            super().destroy_node()
            raise
        self.add_pre_set_parameters_callback(self._pre_set)
        self.add_on_set_parameters_callback(self._on_set)
        self.context.on_shutdown(self._on_context_shutdown)
        if mode == 'unconfigured':
            self.get_logger().info('unconfigured (autostart false): waiting for configure')
            return
        try:
            self._refusal_raised = True     # start-up: the caller prints the one line
            ok = self.trigger_configure() == SUCCESS
            self._refusal_raised = False
            if ok and mode == 'active':
                self.trigger_activate()
        except Exception:
            if self.context.ok():
                raise
            # an external shutdown during start-up, e.g. while the kernel compiles:
            # the transition event cannot be published any more
            self.destroy_node()
            raise ExternalShutdownException() from None
        if not ok:
            err = self._configure_error
            self.destroy_node()
            raise err

    # ------------------------------------------------------------------ parameters
    def _declare(self, specs, strict: bool) -> dict[str, Any]:
        specs = [s for s in specs if s.name != 'autostart']
        if strict:
            return declare_specs(self, specs)
        return declare_specs_lenient(self, specs, self._set_aside)

    def _pre_set(self, params: list[Parameter]) -> list[Parameter]:
        out = []
        for p in params:
            spec = SPEC_BY_NAME.get(p.name)
            out.append(conform(spec, p) if spec is not None and spec.group in GROUPS else p)
        return out

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        """Validate a change by building the candidate model; hand it to the stream."""
        reason = empty_name_reason(params)
        if reason:
            return self._refuse(reason)
        core = self._core
        raw = {p.name: p.value for p in params
               if core is not None or p.name in self._values}
        try:
            updates = coerce_updates(raw)
        except ParameterError as err:
            return self._refuse(str(err))
        if core is None:     # unconfigured: each value checked alone (configure checks all)
            self._values = {**self._values, **updates}
            for name in updates:
                self._set_aside.pop(name, None)
            return SetParametersResult(successful=True)
        if not updates:
            return SetParametersResult(successful=True)
        try:
            model = check_change(self._values, updates,
                                 updates == {'crabbing_speed': self.mirroring})
        except ParameterError as err:
            return self._refuse(str(err))
        if model is not None:
            self._out.ensure_observers(model)
        with core.cv:
            core.values.update(updates)    # the one dict the core reads (self._values)
            core.pending.append((model, updates))
            core.cv.notify_all()
        if model is not None and any(k.startswith(LAW_GROUPS) for k in updates):
            self._warn_law_validity(model)
        return SetParametersResult(successful=True)

    def _warn_law_validity(self, model: Model) -> None:
        """Warn when the law is not meant for the V the parameters give (curving.py)."""
        note = law_validity_note(model, model.crabbing_speed)
        if note:
            self.get_logger().warning(note)

    def _refuse(self, reason: str) -> SetParametersResult:
        self.get_logger().warning(f'parameter change refused: {reason}')
        return SetParametersResult(successful=False, reason=reason)

    # ------------------------------------------------------------------ lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            if self._set_aside:
                raise next(iter(self._set_aside.values()))
            self._apply_vehicle()
            model = configure_model(self._values)
        except ParameterError as err:
            self._configure_error = err
            self._transition_reason = str(err)
            if not self._refusal_raised:
                self.get_logger().error(f'configure refused: {err}')
            return FAILURE
        warm_up(model)
        self._setup(model)
        self._transition_reason = ''
        self._start_thread()
        c = self._core
        self.get_logger().info(
            f'configured: {len(model.modes)} modes {model.modes.labels}, dt '
            f'{model.time_step:g} s, blocks of {c.B} samples '
            f'({c.B * model.time_step * 1e3:.3g} ms), real_time_factor '
            f'{c.cfg["real_time_factor"]:g}, lockstep {c.cfg["lockstep"]}; '
            f'{describe(model)}')
        self._warn_law_validity(model)
        return SUCCESS

    def _apply_vehicle(self) -> None:
        """Load ``vehicle.file`` into the parameters (the ROS ones too, so that
        ``ros2 param get`` shows what runs; read-only ones only into the values)."""
        own = vehicle_values(self._values)
        if not own:
            return
        writable = [Parameter(k, value=v) for k, v in own.items()
                    if not SPEC_BY_NAME[k].read_only and v != []]
        for p, r in zip(writable, self.set_parameters(writable), strict=False):
            if not r.successful:
                raise ParameterError('vehicle.file', f'{p.name}: {r.reason}')
        self._values = {**self._values, **own}
        self.get_logger().info(f"vehicle {self._values['vehicle.file']}: {len(own)} "
                               'parameters applied')

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self._thread is None or not self._thread.is_alive():
            self._start_thread()
        self._core.activate()
        self.get_logger().info(f'active: streaming from t = {self.sample * self._core.dt:.9g} s')
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._core.pause()
        self.get_logger().info(f'inactive: paused at t = {self.sample * self._core.dt:.9g} s')
        return SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._teardown()
        self.get_logger().info('cleaned up: model and topics removed (unconfigured)')
        return SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._teardown()
        self.get_logger().info('shut down (finalized): no stream; the process stays until '
                               'it is stopped (Ctrl-C), as rclpy lifecycle nodes do')
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._teardown()
        return SUCCESS

    def _setup(self, model: Model) -> None:
        """The core and the topics of a configured wheel."""
        self._out = out = WheelOutputs(self, model, self._values['publish_clock'])
        self._core = c = WheelCore(model, self._values, wheel_values(self._values),
                                   log=ThrottledLog(self.get_logger),
                                   on_model=out.sync_feedback, on_clock=out.switch_clock)
        self._V_param = ParameterMirror(self, 'crabbing_speed', lambda: c.V)
        self._subscribe_held('crabbing_speed', self._on_crabbing)
        self._subscribe_held('control_force', lambda msg: c.control_force(msg.data))
        self._subscribe_held('rolling_speed', lambda msg: c.rolling_speed(msg.data))
        self.create_subscription(Float64MultiArray, 'control_force_block',
                                 self._on_control_block, BLOCK_QOS)

    # the publishers, for tests and tools (nodes/wheel_outputs.py)
    _pub_v = property(lambda self: self._out.pub_v)
    _pub_f = property(lambda self: self._out.pub_f)
    _pub_clock = property(lambda self: self._out.pub_clock)
    _pub_diag = property(lambda self: self._out.pub_diag)
    _sound = property(lambda self: self._out.sound)

    def _teardown(self) -> None:
        """Stop the stream, remove the topics and the model (back to unconfigured)."""
        self._stop_thread()
        for pub in [p for p in self.publishers if p not in self._base_entities]:
            self.destroy_publisher(pub)
        for sub in [s for s in self.subscriptions if s not in self._base_entities]:
            self.destroy_subscription(sub)
        for timer in [t for t in self.timers if t not in self._base_entities]:
            self.destroy_timer(timer)
        self._core = None

    # ------------------------------------------------------------------ inputs
    def _subscribe_held(self, topic: str, handler) -> None:
        """Two subscriptions (HELD_QOS) of a held scalar; ``handler(msg)`` gets each message
        once, under the core's lock, and only if it was sent after every one applied
        before (live/held.py)."""
        core = self._core

        def taken(msg, info) -> None:
            with core.cv:
                if not core.held.newer(topic, info['source_timestamp']):
                    return
                changed = handler(msg)
            if changed:
                self._V_param.changed()   # the parameter reads the V in use (mirror.py)
        for qos in HELD_QOS:
            self.create_subscription(Float64, topic, taken, qos)

    def _on_crabbing(self, msg: Float64) -> bool:
        return self._core.crabbing(msg.data)

    def _on_control_block(self, msg: Float64MultiArray) -> None:
        core = self._core
        with core.cv:
            if core.flood('control_force_block'):
                return
        try:
            t, x = read_block(msg, require_time=False)
        except BlockError as err:
            with core.cv:
                kind = err.kind if err.kind in ('malformed', 'non_finite', 'non_monotonic') \
                    else 'malformed'
                core.report(f'control_force_block.{kind}', f'refused: {err}')
            return
        with core.cv:
            core.control_block(t, x)

    # ------------------------------------------------------------------ stream
    def _produce(self, core: WheelCore, job) -> None:
        c0 = time.perf_counter()
        blk = core.advance(job)
        self._out.publish(core, blk)
        core.finish(blk, time.perf_counter() - c0)

    def _after_block(self, now: float) -> None:
        if now >= self._core.next_diag:
            self._out.publish_diagnostics(self.diagnostics_status())
        self._out.check_graph(now)

    def _start_thread(self) -> None:
        core = self._core
        self._thread = PacingThread(core, lambda job: self._produce(core, job),
                                    self._after_block, self.context.ok,
                                    name=f'{self.get_name()}-pacing')

    def _stop_thread(self) -> None:
        if self._thread is not None:
            self._thread.stop()
        self._thread = None

    def _on_context_shutdown(self) -> None:
        if self._thread is not None:
            self._thread.wake()

    # ------------------------------------------------------------------ diagnostics
    def diagnostics_status(self) -> DiagnosticStatus:
        """The current DiagnosticStatus (also published on /diagnostics); resets the period."""
        level, message, values = self._core.status(self.lifecycle_state)
        return DiagnosticStatus(level=_LEVEL[level], name=self.get_fully_qualified_name(),
                                message=message, hardware_id='squeal_ros wheel',
                                values=[KeyValue(key=k, value=v) for k, v in values])

    # ------------------------------------------------------------------ accessors
    @property
    def _sim(self):
        """The Simulator (None while unconfigured)."""
        return None if self._core is None else self._core.sim

    @property
    def model(self) -> Model:
        """The model currently simulated."""
        return self._core.sim.model

    @property
    def block_size(self) -> int:
        """Samples per block."""
        return self._core.B

    @property
    def crabbing_speed(self) -> float:
        """The crabbing speed V in use [m/s] (parameter or topic, whichever came last)."""
        return self._core.V

    @property
    def sample(self) -> int:
        """Index of the next sample to simulate."""
        return self._core.sim.sample

    @property
    def held_control_force(self) -> float:
        """The held control force u [N] (``control_force``; 0 after the watchdog)."""
        return self._core.control.held

    @property
    def halted(self) -> bool:
        """True when the stream stopped after a divergence (policy 'stop')."""
        return self._core.halted

    def counts(self) -> dict[str, int]:
        """Problem counts by kind (as in diagnostics)."""
        with self._core.cv:
            return dict(self._core.counts)

    @property
    def lifecycle_state(self) -> str:
        """'unconfigured', 'inactive', 'active' or 'finalized' (or a transition state)."""
        return lifecycle_state_label(self)

    @property
    def transition_reason(self) -> str:
        """One-line reason of the last refused configure ('' after a success)."""
        return self._transition_reason

    def start(self) -> None:
        """Configure if needed and activate: stream (the pacing clock starts now).

        Raises ParameterError when configure is refused.
        """
        if self.lifecycle_state == 'unconfigured' and self.trigger_configure() != SUCCESS:
            raise self._configure_error
        if self.lifecycle_state == 'inactive':
            self.trigger_activate()

    def stop(self) -> None:
        """Stop streaming (deactivate) and wait for the pacing thread."""
        if self.lifecycle_state == 'active':
            self.trigger_deactivate()
        self._stop_thread()

    def destroy_node(self):
        try:
            self._stop_thread()
        except Exception:
            pass
        return super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``wheel`` (``ros2 run squeal_ros wheel``, ``squeal wheel``).

    args: full argv.
    """
    return spin_node(WheelNode, 'wheel', args)


if __name__ == '__main__':
    sys.exit(main())
