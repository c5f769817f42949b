"""The modal set of another node (the wheel), read through its parameter services.

The spectrum node matches squeal peaks against the wheel's modes and judges a falling
tone by their growth rates.  With ``wheel_node`` set it reads the parameters that fix the
wheel's model (every model-group one and ``vehicle.file``,
:func:`~squeal_ros.live.wheel_judge.judged_names`) from that node: asynchronously
(never blocking the stream), retried every second until it answers, and again whenever
``/parameter_events`` shows one of them changed there (a new ``crabbing_speed`` too,
which the wheel mirrors at most every 50 ms); one request is in flight at a time.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from rcl_interfaces.msg import ParameterEvent
from rcl_interfaces.srv import GetParameters, ListParameters
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from rclpy.qos import qos_profile_parameter_events

from squeal_ros.params import SPEC_BY_NAME, ParameterError
from squeal_ros.live.spectrum_stream import modal_set_from
from squeal_ros.live.wheel_judge import judged_names

#: steady seconds after which an unanswered request is abandoned
SERVICE_TIMEOUT = 5.0


class ModesFromNode:
    """Fetch the modal set of node ``name`` for ``node`` (callbacks on its executor).

    Parameters
    ----------
    node : the node that owns the clients, subscription and timer.
    name : the other node's name, resolved like a service name (``wheel``,
        ``/bogie1/wheel_l``).
    on_modes : called with (``build(values)``, resolved node name) for every valid answer.
    on_problem : called with (kind, detail[, log level]) for ``wheel_node.unavailable``
        and ``wheel_node.invalid``.
    build : turns the fetched values (name -> coerced value) into what ``on_modes``
        takes (default the modal set); an exception refuses the answer.

    Raises
    ------
    Exception
        rclpy's error when ``name`` is not a valid node name.
    """

    def __init__(self, node: Node, name: str, on_modes: Callable[[Any, str], None],
                 on_problem: Callable[..., None], build: Callable[[dict], Any] = modal_set_from):
        self._node = node
        self._build = build
        self._on_modes = on_modes
        self._problem = on_problem
        self.node_name = node.resolve_service_name(
            f'{name}/get_parameters')[:-len('/get_parameters')]
        self._clients = (node.create_client(ListParameters, f'{self.node_name}/list_parameters'),
                         node.create_client(GetParameters, f'{self.node_name}/get_parameters'))
        self._events = node.create_subscription(ParameterEvent, '/parameter_events',
                                                self._on_parameter_event,
                                                qos_profile_parameter_events)
        self._future = None
        self._future_at = 0.0
        self._want = True
        self._gen = 0          # bumped by every relevant parameter event
        self._timer = node.create_timer(1.0, self._fetch_modes)

    def destroy(self) -> None:
        """Remove the clients, the subscription and the timer from the node."""
        self._want = False
        self._node.destroy_timer(self._timer)
        self._node.destroy_subscription(self._events)
        for client in self._clients:
            self._node.destroy_client(client)

    def _on_parameter_event(self, msg: ParameterEvent) -> None:
        if msg.node != self.node_name:
            return
        names = set(judged_names())
        if any(p.name in names for p in (*msg.new_parameters, *msg.changed_parameters,
                                         *msg.deleted_parameters)):
            self._gen += 1
            self._want = True
            self._fetch_modes()

    def _fetch_modes(self) -> None:
        """Ask the modes node which modal parameters it has (executor; never blocks).

        Two asynchronous calls: ``list_parameters`` (all names), then
        ``get_parameters`` of the judged names it lists (a node answers
        ``get_parameters`` with nothing when one name is not declared).
        """
        if not self._want:
            return
        if self._future is not None:
            if not self._future.done() and time.monotonic() - self._future_at < SERVICE_TIMEOUT:
                return
            if not self._future.done():
                for client in self._clients:
                    client.remove_pending_request(self._future)
                self._future.cancel()
            self._future = None
        lister, getter = self._clients
        if not (lister.service_is_ready() and getter.service_is_ready()):
            self._problem('wheel_node.unavailable', f'{self.node_name} parameter services not '
                          'available; using own parameters meanwhile, retrying every 1 s',
                          'info')
            return
        gen = self._gen
        self._future = lister.call_async(ListParameters.Request(prefixes=[], depth=0))
        self._future_at = time.monotonic()
        self._future.add_done_callback(lambda f: self._on_modes_listed(f, gen))

    def _on_modes_listed(self, future, gen: int) -> None:
        if future is not self._future or future.cancelled():
            return
        try:
            listed = set(future.result().result.names)
        except Exception as err:
            self._future = None
            self._problem('wheel_node.unavailable', f'list_parameters failed: {err}')
            return
        names = [n for n in judged_names() if n in listed]
        if not names:
            self._future = None
            self._want = self._gen != gen
            self._problem('wheel_node.invalid', f'{self.node_name} declares none of the model '
                          'parameters (disc.*, modes.*, ...); keeping the current modal set')
            return
        self._future = self._clients[1].call_async(GetParameters.Request(names=names))
        self._future_at = time.monotonic()
        self._future.add_done_callback(lambda f: self._on_modes_response(f, names, gen))

    def _on_modes_response(self, future, names: list[str], gen: int) -> None:
        if future is not self._future or future.cancelled():
            return
        self._future = None
        try:
            values = list(future.result().values)
        except Exception as err:
            self._problem('wheel_node.unavailable', f'get_parameters failed: {err}')
            return
        self._want = self._gen != gen         # a change during the calls: read again
        fetched = {}
        try:
            if len(values) != len(names):
                raise ParameterError('wheel_node', f'answered {len(values)} values for '
                                     f'{len(names)} names (parameters undeclared meanwhile?)')
            for name, value in zip(names, values, strict=False):
                py = parameter_value_to_python(value)
                if py is None:
                    continue                        # not set there: default
                if not isinstance(py, (str, bool, int, float)):
                    py = list(py)
                fetched[name] = SPEC_BY_NAME[name].coerce(py)
            built = self._build(fetched)
        except Exception as err:
            self._problem('wheel_node.invalid', f'modal parameters of {self.node_name} '
                          f'refused ({err}); keeping the current modal set')
            return
        self._on_modes(built, self.node_name)
