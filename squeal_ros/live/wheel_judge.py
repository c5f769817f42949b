"""The wheel's model in the spectrum node: its modes, and their growth rates at the
operating point for the decay judgement (no rclpy here).

The spectrum node builds the model of the wheel whose stream it judges from the wheel's
parameters (fetched through its parameter services) or from its own, with the calls the
wheel node makes at configure: the vehicle file's parameters over the rest
(:func:`~squeal_ros.params.vehicle.vehicle_values`), then
:func:`~squeal_ros.live.wheel_config.configure_model`'s
:func:`~squeal_ros.model.system.build_model`.  The modes of that model name the tone
(an FE wheel's too); the linear growth rate δ_mn of each mode at the model's operating
point (:func:`~squeal_ros.model.stability.mode_stability`, as the offline verdict's
``run_analyzer`` takes them) decides whether a falling tone rings down
(:func:`~squeal_ros.analysis.tonal.tone_decays`).  Where no model can be built, the
modes come from the modal parameters alone (:func:`modal_set_from`, the vehicle file's
over the others) and a tone decays when it falls by more than ``max_decay_db`` (1 dB):
``tone_decays`` without a growth rate.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from squeal_ros.analysis.tonal import MAX_DECAY_DB, mode_index, tone_decays
from squeal_ros.model.stability import mode_stability
from squeal_ros.model.system import ModalSet, Model
from squeal_ros.params import SPEC_BY_NAME, ParameterError, defaults
from squeal_ros.params.vehicle import vehicle_values
from .spectrum_stream import modal_set_from
from .wheel_config import wheel_model as build_wheel_model

#: the wheel's parameter besides the model group that changes its model
VEHICLE_FILE = 'vehicle.file'


def judged_names() -> list[str]:
    """Names of the parameters that fix the wheel's model: every model-group parameter
    and ``vehicle.file`` (what the spectrum node fetches from the wheel)."""
    defaults('wheel')                  # registers vehicle.file
    return [s.name for s in SPEC_BY_NAME.values() if s.group == 'model'] + [VEHICLE_FILE]


def wheel_model(values: dict[str, Any]) -> Model:
    """The model the wheel node builds from ``values`` (defaults for what is missing; a
    ``vehicle.file``'s parameters over the others, as the wheel applies it at configure).

    Raises
    ------
    ParameterError
        The one-line reason no model can be built.
    """
    known = {k: v for k, v in values.items() if k in SPEC_BY_NAME}
    return build_wheel_model({**known, **vehicle_values(values)})


def growth_rates(model: Model) -> tuple[float, ...] | None:
    """δ_mn [1/s] of each mode of ``model`` at its operating point
    (:func:`~squeal_ros.model.stability.mode_stability`, discrete, Section 5.3); None
    where the analysis has no answer (a mode that does not pair, a singular law)."""
    try:
        return tuple(float(ms.growth_rate_per_s) for ms in mode_stability(model))
    except (ArithmeticError, RuntimeError, ValueError):
        return None


@dataclasses.dataclass(frozen=True)
class Judge:
    """The modes a tone is named by and their growth rates (None: the 1 dB rule).

    Attributes
    ----------
    modes : the modal set peaks are matched against.
    rates : δ_mn [1/s] per mode at the operating point, or None.
    model : the wheel's model, or None when it could not be built.
    note : why there are no growth rates ('' when there are).
    values : the parameter values the judge was built from.
    """

    modes: ModalSet
    rates: tuple[float, ...] | None
    model: Model | None
    note: str
    values: dict[str, Any]

    @property
    def rule(self) -> str:
        """How a falling tone is judged, in words (log and diagnostics)."""
        if self.rates is None:
            return f'decay: fixed {MAX_DECAY_DB:g} dB ({self.note})'
        return "decay: each mode's ring-down from the stability analysis at V = " \
            f'{self.model.crabbing_speed:.6g} m/s'

    def growth(self, label) -> float | None:
        """δ [1/s] of mode ``label`` ((m, n) from the mode match), None if unknown."""
        j = mode_index(label, self.modes.labels)
        if j is None or self.rates is None:
            return None
        return self.rates[j]

    def decays(self, change_db: float, label, duration_s: float,
               max_decay_db: float = MAX_DECAY_DB) -> bool:
        """Whether a tone of mode ``label`` that changed by ``change_db`` between the
        halves of a window of ``duration_s`` rings down (:func:`tone_decays`)."""
        return tone_decays(change_db, self.growth(label), duration_s, max_decay_db)


def judge_from(values: dict[str, Any], previous: Judge | None = None) -> Judge:
    """The :class:`Judge` of parameter ``values`` (a wheel's or the node's own).

    A change of ``crabbing_speed`` alone (the wheel mirrors the V its topic sets) keeps
    ``previous``'s model with the new V and only repeats the stability analysis.

    Raises
    ------
    ParameterError, Exception
        When not even the modal set of ``values`` can be built.
    """
    model = None
    if previous is not None and previous.model is not None \
            and 'crabbing_speed' in values and _only_v_differs(previous.values, values):
        model = dataclasses.replace(previous.model, crabbing_speed=float(values['crabbing_speed']))
    if model is None:
        try:
            model = wheel_model(values)
        except ParameterError as err:
            return Judge(modal_set_from(_with_vehicle(values)), None, None, f'no model: {err}',
                         dict(values))
    return _judge_of(model, values)


def _judge_of(model: Model, values: dict[str, Any]) -> Judge:
    """The judge of ``model``'s modes and growth rates."""
    rates = growth_rates(model)
    note = '' if rates is not None else 'the stability analysis has no answer'
    return Judge(model.modes, rates, model, note, dict(values))


def _with_vehicle(values: dict[str, Any]) -> dict[str, Any]:
    """``values`` with its vehicle file's parameters over them (as they are when the file
    cannot be read)."""
    try:
        return {**values, **vehicle_values(values)}
    except ParameterError:
        return values


def _only_v_differs(old: dict[str, Any], new: dict[str, Any]) -> bool:
    keys = set(old) | set(new)
    return all(old.get(k) == new.get(k) for k in keys if k != 'crabbing_speed') \
        and old.get('operation.mode', 'none') == 'none'


def mode_text(modes: ModalSet) -> str:
    """The modes as '(m,n) f Hz, ...' (log and diagnostics)."""
    return ', '.join(f'({m},{n}) {f:.0f} Hz' for (m, n), f in
                     zip(modes.labels, modes.frequency_hz, strict=True))


def given_judge(modes: ModalSet, model: Model | None = None) -> Judge:
    """The judge of a modal set handed over directly, with the growth rates of ``model``
    (its modes; None: the fixed 1 dB)."""
    if model is None:
        return Judge(modes, None, None, 'modes given without a model', {})
    return _judge_of(model, model.params)


def change_lines(old: Judge | None, new: Judge, source: str) -> list[str]:
    """What to log when ``new`` replaces ``old``: the modal set when it changed, the decay
    rule when its kind changed (growth rates or the 1 dB and why) - a refresh of the
    growth rates at a new V alone logs nothing."""
    lines = []
    if old is None or old.modes.labels != new.modes.labels \
            or list(old.modes.frequency_hz) != list(new.modes.frequency_hz):
        lines.append(f'modal set from {source}: {mode_text(new.modes)}')
    if old is None or (old.rates is None) != (new.rates is None) or old.note != new.note:
        lines.append(new.rule)
    return lines
