"""Schema specs as ROS parameters: declaration with descriptors, validated changes.

Shared by the nodes so that every node turns :mod:`squeal_ros.params` specs into
ROS parameters the same way: a descriptor with unit and allowed range, lossless
type conversion of what ``ros2 param set`` sends (``20000`` for a double), and a
refusal with the spec's one-line reason.
"""
from __future__ import annotations

from typing import Any, Callable, Iterable

from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..params import DOUBLE_ARRAY, INT_ARRAY, ParameterError, Spec
from .wheel import _PTYPE, _typed_default, conform, descriptor_for

__all__ = ['declare_specs', 'watch_specs', 'conform', 'descriptor_for']


def declare_specs(node: Node, specs: Iterable[Spec]) -> dict[str, Any]:
    """Declare every spec on ``node``; return the coerced values (overrides applied).

    Raises
    ------
    ParameterError
        When an override (``-p``, params file) is invalid.
    """
    overrides = getattr(node, '_parameter_overrides', {})
    values: dict[str, Any] = {}
    for spec in specs:
        if spec.name in overrides:
            overrides[spec.name] = conform(spec, overrides[spec.name])
            spec.coerce(overrides[spec.name].value)
        desc = descriptor_for(spec)
        try:
            if spec.kind in (INT_ARRAY, DOUBLE_ARRAY) and not spec.default:
                p = node.declare_parameter(spec.name, _PTYPE[spec.kind], desc)
                if p.type_ == Parameter.Type.NOT_SET:
                    node.set_parameters([Parameter(spec.name, _PTYPE[spec.kind], [])])
            else:
                node.declare_parameter(spec.name, _typed_default(spec), desc)
        except ParameterException as err:
            raise ParameterError(spec.name, str(err).replace('\n', ' ')) from None
        values[spec.name] = spec.coerce(node.get_parameter(spec.name).value)
    return values


def watch_specs(node: Node, specs: Iterable[Spec],
                accept: Callable[[dict[str, Any]], str | None]) -> None:
    """Validate runtime changes of ``specs`` on ``node``.

    ``accept(updates)`` gets the coerced new values; it returns None to accept
    (and applies them) or a one-line reason to refuse.
    """
    by_name = {s.name: s for s in specs}

    def pre_set(params: list[Parameter]) -> list[Parameter]:
        return [conform(by_name[p.name], p) if p.name in by_name else p for p in params]

    def on_set(params: list[Parameter]) -> SetParametersResult:
        updates = {}
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            try:
                updates[p.name] = spec.coerce(p.value)
            except ParameterError as err:
                return _refuse(node, str(err))
        reason = accept(updates) if updates else None
        if reason:
            return _refuse(node, reason)
        return SetParametersResult(successful=True)

    node.add_pre_set_parameters_callback(pre_set)
    node.add_on_set_parameters_callback(on_set)


def _refuse(node: Node, reason: str) -> SetParametersResult:
    node.get_logger().warning(f'parameter change refused: {reason}')
    return SetParametersResult(successful=False, reason=reason)
