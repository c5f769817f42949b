"""The wheel's parameters without ROS: which specs, and the checks of a configure or a change.

A change is validated by building the candidate model
(:func:`squeal_ros.model.system.build_model`); a refusal is a
:class:`~squeal_ros.params.ParameterError` with the one-line reason, and nothing
is applied.  The node (:mod:`squeal_ros.nodes.wheel`) calls these from its
lifecycle and parameter callbacks.
"""
from __future__ import annotations

from typing import Any

from squeal_ros.model.system import Model, build_model
from squeal_ros.params import SPEC_BY_NAME, ParameterError, Spec
from .wheel_core import warm_up

GROUPS = ('model', 'wheel')
#: parameter prefixes whose change can put V out of the friction law's range (a bare
#: crabbing_speed change - a route in lockstep sets one per block - is not probed)
LAW_GROUPS = ('friction.', 'operation.')


def node_specs() -> list[Spec]:
    """The specs the wheel declares as ROS parameters (groups model and wheel)."""
    return [s for s in SPEC_BY_NAME.values() if s.group in GROUPS]


def model_values(values: dict[str, Any]) -> dict[str, Any]:
    """The model-group part of ``values``."""
    return {k: v for k, v in values.items() if SPEC_BY_NAME[k].group == 'model'}


def wheel_values(values: dict[str, Any]) -> dict[str, Any]:
    """The wheel-group part of ``values`` (the stream's settings)."""
    return {s.name: values[s.name] for s in node_specs() if s.group == 'wheel'}


def wheel_model(values: dict[str, Any]) -> Model:
    """The model of the model-group part of ``values``.

    Raises
    ------
    ParameterError
        The one-line reason no model can be built.
    """
    try:
        return build_model(model_values(values))
    except ParameterError:
        raise
    except Exception as e:  # e.g. a disc whose modes cannot be computed
        raise ParameterError('model', f'cannot build the model: {type(e).__name__}: '
                             f'{e}'.replace('\n', ' ')) from None


def configure_model(values: dict[str, Any]) -> Model:
    """The model a configure builds from ``values``.

    Raises
    ------
    ParameterError
        The one-line reason the values cannot be streamed.
    """
    model = wheel_model(values)
    if round(values['block_duration'] / model.time_step) < 1:
        raise ParameterError('block_duration', 'shorter than one time step')
    return model


def coerce_updates(raw: dict[str, Any]) -> dict[str, Any]:
    """The values of ``raw`` (name -> value) that are wheel parameters, coerced.

    Raises
    ------
    ParameterError
        On a value its spec refuses.
    """
    updates = {}
    for name, value in raw.items():
        spec = SPEC_BY_NAME.get(name)
        if spec is None or spec.group not in GROUPS:
            continue  # e.g. use_sim_time
        updates[name] = spec.coerce(value)
    return updates


def check_change(values: dict[str, Any], updates: dict[str, Any], mirrored: bool
                 ) -> Model | None:
    """The candidate model of a change of a running wheel (None: no model rebuild).

    ``mirrored``: the change is the node writing back the V a topic set, accepted
    without a model build.  A change of ``integration`` compiles the new scheme's
    kernel here, off the stream.

    Raises
    ------
    ParameterError
        The one-line reason of the refusal.
    """
    merged = {**values, **updates}
    model = None
    if not mirrored and any(SPEC_BY_NAME[k].group == 'model' for k in updates):
        try:
            model = build_model(model_values(merged))
        except ParameterError:
            raise
        except Exception as err:  # e.g. a disc whose modes cannot be computed
            raise ParameterError(', '.join(updates), f'cannot build the model: '
                                 f'{type(err).__name__}: {err}'.replace('\n', ' ')) from None
        if model.integration != values['integration']:
            warm_up(model)        # compile the other kernel off the stream
    if round(merged['block_duration'] / merged['time_step']) < 1:
        raise ParameterError('block_duration', 'shorter than one time step')
    return model
