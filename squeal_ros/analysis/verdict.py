"""The verdict of a whole run: squeal or not, frequency, mode, level, growth, status."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from squeal_ros.thresholds import MIN_LEVEL_DB, ON_PROMINENCE_DB
from .checks import as_signal, check_positive, sample_interval
from .modal_fit import leading_growth_rate
from .tonal import (MAX_DECAY_DB, analyze_frame, half_change_db, match_mode, mode_index,
                    ring_down_db, tone_decays)
from .transients import band_component_envelope, fit_growth_rate, onset_time

# --------------------------------------------------------------------------- offline verdict

@dataclass(frozen=True)
class RunVerdict:
    """What :func:`analyze_run` concludes about a simulated (or recorded) run.

    Attributes
    ----------
    squeal : True when the final window holds a prominent, loud tone that does not decay.
    frequency_hz : dominant frequency of the final window, refined between bins [Hz].
    level_db : overall velocity level of the final window [dB re 1e-9 m/s].
    tone_level_db : level of the dominant tone in the final window [dB re 1e-9 m/s].
    prominence_db : its one-third-octave prominence [dB] (:func:`tonal_prominence`).
    mode : (m, n) of the matched disc mode, or None (also when the level of the final
        window is below ``min_level_db``: a peak in round-off noise names no mode).
    onset_time_s : first time the dominant component's envelope reaches
        ``onset_fraction`` (default 50 %) of its final level [s]; None without squeal.
    growth_rate_per_s : growth rate of the dominant mode over the growth stage [1/s]:
        the matrix-pencil pole at the dominant frequency (:mod:`.modal_fit`), or the
        slope of the envelope (:func:`fit_growth_rate`) when the pencil finds none;
        None when there is no growth stage.
    growth_window_s : (start, end) of the growth stage [s], or None.
    final_amplitude : amplitude √2 · rms of the dominant (band-passed) component
        over the final window [m/s] - the limit-cycle amplitude of that component.
    final_peak_velocity : max |v| over the final window [m/s].
    run_peak_velocity : max |v| over the whole run [m/s] (the growth may overshoot the
        limit cycle).
    run_peak_time_s : when |v| reached ``run_peak_velocity`` [s].
    mean_friction_force : mean friction force over the final window [N], or None.
    final_window_s : (start, end) of the final window [s].
    growth_method : 'matrix_pencil' or 'envelope' (how the growth rate was found).
    tone_change_db : level of the dominant (band-passed) component in the second half
        of the final window minus its first half [dB] (:func:`half_change_db`): about
        0 for a limit cycle, > 0 while it grows, < 0 for a ring-down; None when silent.
    decaying : the tone falls by more than ``max_decay_db`` between the halves: the
        ring-down of a stable mode, which is no squeal however loud and tonal.
    """

    squeal: bool
    frequency_hz: float
    level_db: float
    tone_level_db: float
    prominence_db: float
    mode: tuple[int, int] | None
    onset_time_s: float | None
    growth_rate_per_s: float | None
    growth_window_s: tuple[float, float] | None
    final_amplitude: float
    final_peak_velocity: float
    run_peak_velocity: float
    run_peak_time_s: float
    mean_friction_force: float | None
    final_window_s: tuple[float, float]
    growth_method: str | None = None
    tone_change_db: float | None = None
    decaying: bool = False
    ring_down_db: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-serialisable dict (tuples become lists, non-finite floats None)."""
        def clean(value: Any) -> Any:
            if isinstance(value, (tuple, list)):
                return [clean(v) for v in value]
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            if isinstance(value, (float, np.floating)):
                return float(value) if math.isfinite(value) else None
            if isinstance(value, np.integer):
                return int(value)
            return value
        return {k: clean(v) for k, v in asdict(self).items()}


def _none_if_nan(value: float) -> float | None:
    return None if not math.isfinite(value) else float(value)


def analyze_run(t: Any, velocity: Any, friction_force: Any = None, modes: Any = None, *,
                final_duration: float = 0.1, segment_duration: float = 0.02,
                fmin: float = 100.0, fmax: float = 20000.0,
                prominence_threshold_db: float = ON_PROMINENCE_DB,
                min_level_db: float = MIN_LEVEL_DB,
                onset_fraction: float = 0.5, growth_fractions: tuple[float, float] = (0.01, 0.3),
                relative_bandwidth: float = 0.2, mode_tolerance: float = 0.05,
                max_decay_db: float = MAX_DECAY_DB, mode_growth_rates: Any = None
                ) -> RunVerdict:
    """Offline verdict on a run: squeal or not, frequency, level, mode, onset and growth.

    Steps

    1. *Final window*: the last ``final_duration`` s, at most the second half of
       the run.  Its Welch spectrum gives the dominant frequency
       (:func:`dominant_peak`), the levels and the tonal prominence
       (:func:`tonal_prominence`, mean of adjacent bands).  ``squeal`` is
       prominence >= ``prominence_threshold_db`` and level >= ``min_level_db``, and
       the tone does not decay (step 2).
    2. *Envelope*: Hilbert envelope of the velocity band-passed around the
       dominant frequency (:func:`band_component`, :func:`hilbert_envelope`);
       the final amplitude is √2 times the rms of that component over the final
       window.  Its level in the second half of the final window minus the first
       half is ``tone_change_db``; below ``-max_decay_db`` the tone decays (a stable
       mode ringing down at its decay rate δ < 0 falls by 8.69 |δ| T/2 dB over a
       window of T) and the run is no squeal.  With ``mode_growth_rates`` (the linear
       stability analysis), a tone of a mode that analysis finds decaying is a decay
       once it falls by half its own ring-down 4.34 δT dB (``ring_down_db``): a lightly
       damped wheel mode rings down for seconds, by a fraction of a dB per window;
       a tone of a mode it finds growing is no ring-down (:func:`tone_decays`, the
       judgement the route timeline makes too).
    3. *Onset*: first time the envelope reaches ``onset_fraction`` of the final
       amplitude (:func:`onset_time`), i.e. the end of the growth stage and the
       approach to the limit cycle.  (For a run that grows without bound, e.g.
       the linear law, there is no limit cycle and the onset merely marks half
       the mean amplitude of the final window.)
    4. *Growth rate*: least-squares slope of ln(envelope) over the growth stage,
       from the last time it was below ``growth_fractions[0]`` to the first
       time it reached ``growth_fractions[1]`` of the largest envelope value
       (which is the limit-cycle amplitude, or the last amplitude of a run that
       grows without bound); the first three periods are skipped.  Over that
       stage the matrix-pencil method fits the velocity samples with a sum of
       modal exponentials and the growth rate is that of the pole at the
       dominant frequency: the other modes, still ringing at the start, and the
       filter's start-up do not bias it (:func:`leading_growth_rate`).  The
       envelope slope is kept when no pole lies within 10 % of the frequency or
       the pole's rate is more than 25 % away from the slope (not a modal stage).

    Parameters
    ----------
    t : array_like
        Uniform sample times [s], at least 0.01 s worth.
    velocity : array_like
        Contact velocity [m/s].
    friction_force : array_like, optional
        Friction force [N], for the mean over the final window.
    modes : optional
        Anything with ``frequency_hz`` and ``labels`` (a
        :class:`~squeal_ros.model.system.ModalSet`) to name the mode.
    final_duration : float
        Length of the final window [s].
    segment_duration : float
        Welch segment length [s] (clipped to the final window).
    fmin, fmax : float
        Frequency range [Hz] for the peak search and the bands.
    prominence_threshold_db, min_level_db : float
        Squeal criterion [dB], [dB re 1e-9 m/s].
    onset_fraction : float
        Onset level relative to the final amplitude, in (0, 1].
    growth_fractions : (float, float)
        Growth-fit window relative to the largest envelope value.
    relative_bandwidth : float
        Band-pass width relative to the dominant frequency.
    mode_tolerance : float
        Relative tolerance of :func:`match_mode`.
    max_decay_db : float
        Largest fall [dB] of the tone between the halves of the final window that is
        still judged steady (:data:`~squeal_ros.analysis.tonal.MAX_DECAY_DB`).
    mode_growth_rates : array_like, optional
        Linear growth rate δ [1/s] of each mode of ``modes`` (their order), e.g. from
        :func:`squeal_ros.model.stability.mode_stability`; see step 2.
    """
    v = as_signal('velocity', velocity, min_length=64)
    t = np.asarray(t, dtype=float)
    if t.shape != v.shape:
        raise ValueError(f't and velocity must have the same length, got {t.size} and {v.size}')
    dt = sample_interval(t)
    fs = 1.0 / dt
    final_duration = check_positive('final_duration', final_duration)
    n_final = max(32, min(int(round(final_duration / dt)), v.size // 2))
    final = slice(v.size - n_final, v.size)
    frame = analyze_frame(v[final], fs, segment_duration=min(segment_duration, n_final * dt),
                          fmin=fmin, fmax=fmax)
    tonal = bool(frame.prominence_db >= prominence_threshold_db
                 and frame.level_db >= min_level_db)
    mode = None
    if modes is not None and frame.level_db >= min_level_db:
        mode = match_mode(frame.frequency_hz, modes.frequency_hz, modes.labels, mode_tolerance)
    if math.isfinite(frame.frequency_hz):
        component, env = band_component_envelope(v, fs, frame.frequency_hz,
                                                  relative_bandwidth)
        final_amplitude = math.sqrt(2.0 * float(np.mean(component[final] ** 2)))
        change = half_change_db(component[final])
    else:                               # silent: no tone to follow
        env, final_amplitude, change = np.zeros_like(v), 0.0, math.nan
    growth = None
    j = mode_index(mode, modes.labels) if modes is not None else None
    if j is not None and mode_growth_rates is not None:
        growth = float(np.asarray(mode_growth_rates, float)[j])
    ring = ring_down_db(growth, n_final * dt)
    decays = tone_decays(change, growth, n_final * dt, max_decay_db)
    squeal = tonal and not decays
    onset = math.nan
    growth, g_start, g_end = math.nan, math.nan, math.nan
    method = None
    if squeal and final_amplitude > 0:
        onset = onset_time(t, env, final_amplitude, onset_fraction)
        growth, g_start, g_end = fit_growth_rate(
            t, env, float(np.max(env)), low_fraction=growth_fractions[0],
            high_fraction=growth_fractions[1], skip=3.0 / frame.frequency_hz)
        growth, method = refine_growth(t, v, dt, frame.frequency_hz, growth, g_start, g_end)
    peak = int(np.argmax(np.abs(v)))
    mean_force = None
    if friction_force is not None:
        force = as_signal('friction_force', friction_force)
        if force.shape != v.shape:
            raise ValueError('friction_force must have the same length as velocity')
        mean_force = float(np.mean(force[final]))
    return RunVerdict(
        squeal=squeal, frequency_hz=frame.frequency_hz, level_db=frame.level_db,
        tone_level_db=frame.tone_level_db, prominence_db=frame.prominence_db, mode=mode,
        onset_time_s=_none_if_nan(onset), growth_rate_per_s=_none_if_nan(growth),
        growth_window_s=None if not math.isfinite(growth) else (g_start, g_end),
        final_amplitude=final_amplitude, final_peak_velocity=float(np.max(np.abs(v[final]))),
        run_peak_velocity=float(abs(v[peak])), run_peak_time_s=float(t[peak]),
        mean_friction_force=mean_force, final_window_s=(float(t[final][0]), float(t[-1])),
        growth_method=method, tone_change_db=_none_if_nan(change), decaying=decays,
        ring_down_db=_none_if_nan(ring))


def refine_growth(t: np.ndarray, v: np.ndarray, dt: float, frequency_hz: float, growth: float,
                  g_start: float, g_end: float) -> tuple[float, str | None]:
    """(growth rate, method): the matrix-pencil pole at ``frequency_hz`` over the growth
    stage [g_start, g_end] of ``v`` when it agrees with the envelope slope ``growth``
    within 25 %, else the envelope slope ('envelope'); (NaN, None) without a stage."""
    if not math.isfinite(growth):
        return growth, None
    stage = v[int(np.searchsorted(t, g_start)):int(np.searchsorted(t, g_end)) + 1]
    if stage.size >= 16:
        modal, _, _ = leading_growth_rate(stage, dt, frequency_hz)
        if math.isfinite(modal) and abs(modal - growth) <= 0.25 * abs(growth):
            return modal, 'matrix_pencil'
    return growth, 'envelope'


def run_summary(t, velocity, friction_force, model) -> dict:
    """Verdict of a run as a JSON-ready dict (see :func:`squeal_ros.analysis.analyze_run`)."""
    verdict = analyze_run(t, velocity, friction_force, modes=model.modes if model else None)
    out = verdict.to_dict()
    out['dominant_frequency_hz'] = out.get('frequency_hz')
    out['duration_s'] = float(t[-1] - t[0]) if len(t) else 0.0
    out['samples'] = int(len(t))
    return out


#: levels below this [dB] mean no vibration or sound at all: a disc at rest (exact zeros,
#: -inf) or rung down to 1e-67 m/s (-1209 dB) is silent, and its "tone" means nothing;
#: the spectrum node floors its levels here too
SILENCE_DB = -300.0
_TONE_KEYS = ('frequency_hz', 'dominant_frequency_hz', 'prominence_db', 'mode')
_SOUND_KEYS = ('sound_power_level_db', 'sound_pressure_level_db', 'sound_level_dba')


def silence(summary: dict) -> dict:
    """``summary`` with the levels of a silent run as None, each with a note.

    A velocity level below :data:`SILENCE_DB` (or -inf, which the verdict's dict already
    holds as None) becomes None, and so do the final window's tone fields (frequency,
    prominence, mode), with ``level_note``; sound levels below it become None with
    ``sound_note``.
    """
    out = dict(summary)

    def silent(key):
        value = out.get(key)
        return isinstance(value, (float, np.floating)) and not value >= SILENCE_DB

    judged = out.get('final_window_s') is not None
    if silent('level_db') or (judged and 'level_db' in out and out['level_db'] is None):
        for key in ('level_db', 'tone_level_db') + _TONE_KEYS:
            if key in out:
                out[key] = None
        out['level_note'] = (f'silent: the final window is below {SILENCE_DB:g} dB re 1e-9 '
                             'm/s (no vibration to name a tone)')
    if any(silent(k) for k in _SOUND_KEYS):
        for key in _SOUND_KEYS:
            if key in out:
                out[key] = None
        out.setdefault('sound_note', f'no sound: below {SILENCE_DB:g} dB at the receiver')
    return out


def finite_or_none(value):
    """``value`` with every NaN/inf float replaced by None (strict JSON has neither)."""
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value
