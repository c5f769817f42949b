"""The ``route`` node: a train on a route (or the turn-table rig) drives a wheel.

A thin adapter around :mod:`squeal_ros.model.route`: it reads the route file
(``route_file``) and, for every simulation time the wheel publishes on
``/clock``, publishes the crabbing speed V (and the rolling speed U of the
``creep_curve`` law) that the route gives at that time::

    squeal wheel --ros-args -p crabbing_speed:=0.0 &
    squeal route --ros-args -p route_file:=config/route_tight_curve.yaml

Topics (relative names, so a namespace pairs it with one wheel)
---------------------------------------------------------------
=====================  ==============================  ===========================================
topic                  type                            content
=====================  ==============================  ===========================================
``/clock``       (in)  rosgraph_msgs/Clock             the wheel's simulation time
``crabbing_speed``     std_msgs/Float64                V(t) [m/s] (out)
``rolling_speed``      std_msgs/Float64                U(t) [m/s] (out, ``publish_rolling_speed``)
``route_state``        std_msgs/Float64MultiArray      [t s, position m, curvature 1/m, speed
                                                       m/s, angle of attack rad, V m/s, creepage]
=====================  ==============================  ===========================================

The route is a pure function of simulation time, so the node holds no state
that a wheel restart could spoil: when ``/clock`` jumps back (a restarted
wheel starts again at t = 0) it logs the jump and simply follows the new time.
Until the first clock message, and while none arrives, it repeats the value of
the last known time once per second of steady time, so a wheel started later
still gets its V.  The wheel applies a V from its next sample, i.e. the value
for the clock at the end of block k acts on block k+1 - exactly what ``squeal
simulate --route`` does (V held per block), so live and offline runs agree.
Start the wheel with ``crabbing_speed`` equal to the route's first value (0
for both shipped routes), or its first block runs at its own V.

Lockstep (``route_lockstep``)
-----------------------------
Topics give no order between two inputs of the wheel, so a live run is only as
repeatable as message timing.  For bit-for-bit runs start the wheel with
``lockstep: true`` and the route node with ``route_lockstep: true`` (and no
controller): for the clock at the end of block k the node sets the wheel's
``crabbing_speed`` (and ``friction.rolling_speed`` when the wheel's own
``friction.law``, asked once per wheel start, is ``creep_curve`` or ``polach``, and
for ``polach`` also the longitudinal creepage ``friction.longitudinal_creepage``, h/R
of a rigid axle, 0 for independent wheels: :mod:`squeal_ros.model.curving`) through
the wheel's parameter service and, once the wheel has accepted it, publishes
``control_force`` 0, which releases block k+1.  Block k+1 then runs with V(t_k)
whatever the timing, exactly as ``squeal simulate --route`` (a test checks the
live blocks against the offline run bit for bit).

Vehicle (``vehicle.file``): the route starts from the parameters the vehicle file sets
(its bogie, half gauge, law), as the wheel node does with the same parameter; the route
file's own ``parameters`` apply over them.  Without lockstep, s_x does not reach the
wheel (topics carry V and U only).

QoS: ``/clock`` in as the wheel publishes it (RELIABLE, KEEP_LAST 1);
outputs RELIABLE, KEEP_LAST 10.
"""
from __future__ import annotations

import math
import sys
import threading

from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from squeal_ros.params.vehicle import vehicle_values
from squeal_ros.model.law_validity import law_validity_note
from squeal_ros.model.route import ROLLING_LAWS, load_route
from squeal_ros.model.system import build_model
from squeal_ros.params import SPEC_BY_NAME, ParameterError, defaults
from .entry import spin_node
from .qos import CLOCK_QOS, OUTPUT_QOS
from .ros_params import declare_specs

#: fields of ``route_state``, in order
STATE_FIELDS = ('time', 'position', 'curvature', 'speed', 'angle_of_attack', 'crabbing_speed',
                'creepage')
#: steady seconds without a clock after which the last value is repeated
REPEAT_PERIOD = 1.0


class RouteNode(Node):
    """Publishes V(t), U(t) of a route for the wheel's simulation time (module docstring).

    Raises
    ------
    ParameterError
        When ``route_file`` is unset or the route is invalid (one line).
    """

    def __init__(self, node_name: str = 'route', **kwargs):
        super().__init__(node_name, **kwargs)
        try:
            values = declare_specs(self, [s for s in SPEC_BY_NAME.values()
                                          if s.group == 'route']
                                   + [SPEC_BY_NAME['vehicle.file']])
            if not values['route_file']:
                raise ParameterError('route_file', 'is empty; allowed: a route YAML file, e.g. '
                                     'config/route_tight_curve.yaml')
            base = {**defaults('model'), **vehicle_values(values)}
            self.route = load_route(values['route_file'], base, 'route_file')
        except ParameterError:
            super().destroy_node()
            raise
        self._with_u = bool(values['publish_rolling_speed'])
        self._lockstep = bool(values['route_lockstep'])
        self._wheel_law: str | None = None    # the wheel's friction.law, asked in lockstep
        self._client = AsyncParameterClient(self, values['target_wheel']) \
            if self._lockstep else None
        self._pub_u = self.create_publisher(Float64, 'control_force', OUTPUT_QOS) \
            if self._lockstep else None
        self._pub_V = self.create_publisher(Float64, 'crabbing_speed', OUTPUT_QOS)
        self._pub_U = self.create_publisher(Float64, 'rolling_speed', OUTPUT_QOS)
        self._pub_state = self.create_publisher(Float64MultiArray, 'route_state', OUTPUT_QOS)
        self.create_subscription(Clock, '/clock', self._on_clock, CLOCK_QOS)
        self.sim_time = 0.0
        self.clock_messages = 0
        self.jumps_back = 0
        self._last_clock_wall = -math.inf
        self.create_timer(REPEAT_PERIOD, self._repeat)
        self.get_logger().info(f'{self.route.kind} route from {values["route_file"]}'
                               + (f', {self.route.length:g} m of track'
                                  if self.route.kind == 'track' else ''))
        self._publish(0.0)
        # the check builds the route's disc model and runs a probe (about 0.5 s): off the
        # start-up, so the executor serves /clock at once
        threading.Thread(target=self._warn_law_validity, name='route-law-check',
                         daemon=True).start()

    def _warn_law_validity(self) -> None:
        """Warn when the route's law (its own parameters) is not meant for its largest V."""
        t, V = self.route.peak_crabbing_speed()
        model = build_model({**self.route.values, 'operation.mode': 'none'})   # V from the route
        note = law_validity_note(model, V)
        if note:
            self.get_logger().warning(f'the route reaches V = {V:.3g} m/s at t = {t:.3g} s '
                                      f'(route parameters, friction.law '
                                      f'{self.route.values["friction.law"]}): {note}')

    def _on_clock(self, msg: Clock) -> None:
        t = msg.clock.sec + msg.clock.nanosec * 1e-9
        if self.clock_messages and t < self.sim_time:
            self.jumps_back += 1
            self.get_logger().info(f'/clock jumped back from {self.sim_time:.6g} s to '
                                   f'{t:.6g} s (wheel restarted?); following the new time')
            self._wheel_law = None       # a restarted wheel may run another law
        self.clock_messages += 1
        self._last_clock_wall = self.get_clock().now().nanoseconds * 1e-9
        st = self._publish(t)
        if self._lockstep:
            self._set_and_release(st)

    def _set_and_release(self, st) -> None:
        """Set V (and U, when the wheel runs ``creep_curve``) on the wheel; release its next
        block once it has accepted them.  The wheel's law is asked first (once)."""
        if self._wheel_law is not None:
            self._send(st)
            return

        def got(fut) -> None:
            try:
                self._wheel_law = fut.result().values[0].string_value
            except Exception:  # the wheel went away mid-call: the route's own law
                self._wheel_law = self.route.values['friction.law']
            self._send(st)
        self._client.get_parameters(['friction.law']).add_done_callback(got)

    def _send(self, st) -> None:
        params = [Parameter('crabbing_speed', value=float(st.crabbing_speed))]
        if self._wheel_law in ROLLING_LAWS:
            params.append(Parameter('friction.rolling_speed', value=float(st.rolling_speed)))
        if self._wheel_law == 'polach':
            params.append(Parameter('friction.longitudinal_creepage',
                                    value=float(st.longitudinal_creepage)))
        future = self._client.set_parameters(params)

        def done(fut) -> None:
            try:
                results = fut.result().results
            except Exception as err:  # the wheel went away mid-call
                self.get_logger().warning(f'wheel parameter call failed: {err}',
                                          throttle_duration_sec=5.0)
                return
            refused = [r.reason for r in results if not r.successful]
            if refused:
                self.get_logger().warning(f'wheel refused: {refused[0]}',
                                          throttle_duration_sec=5.0)
            self._pub_u.publish(Float64(data=0.0))
        future.add_done_callback(done)

    def _repeat(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        if now - self._last_clock_wall >= REPEAT_PERIOD:
            self._publish(self.sim_time)

    def _publish(self, t: float):
        self.sim_time = t
        st = self.route.state(t)
        if not self._lockstep:   # in lockstep V goes through the parameter service only
            self._pub_V.publish(Float64(data=st.crabbing_speed))
            if self._with_u:
                self._pub_U.publish(Float64(data=st.rolling_speed))
        curvature = 0.0 if math.isinf(st.radius) else 1.0 / st.radius
        msg = Float64MultiArray(data=[t, st.position, curvature, st.speed, st.angle_of_attack,
                                      st.crabbing_speed, st.creepage])
        msg.layout.dim = [MultiArrayDimension(label=','.join(STATE_FIELDS),
                                              size=len(STATE_FIELDS), stride=len(STATE_FIELDS))]
        self._pub_state.publish(msg)
        return st


def main(args: list[str] | None = None) -> int:
    """Entry point of ``route`` (``squeal route``, ``ros2 run squeal_ros route``)."""
    return spin_node(RouteNode, 'route', args)


if __name__ == '__main__':
    sys.exit(main())
