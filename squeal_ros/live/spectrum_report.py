"""The spectrum node's analysis of one window and its diagnostics, without ROS.

:func:`velocity_window` turns a contact-velocity window into what the node publishes
(spectrum, bands, frequency, tone level, squealing, mode); :func:`diagnostics` turns the
node's counters of one report period into the level, message and key/value pairs of
its ``/diagnostics`` status.  The node (:mod:`squeal_ros.nodes.spectrum`) only wraps
them in messages.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from squeal_ros.analysis import SquealDetector, match_mode, spectrum_level_db, welch_psd
from squeal_ros.analysis.weighting import a_weighted_level_db
from squeal_ros.params import ParameterError
from .spectrum_stream import INVALID_KINDS, OTHER_KINDS, RESET_KINDS, STREAMS, Settings, \
    check_settings, floor_levels, modal_names, modal_set_from
from .wheel_judge import mode_text


@dataclass(frozen=True)
class VelocityWindow:
    """What one contact-velocity window gives: the outputs of the node."""

    frame: Any                 #: the :class:`~squeal_ros.analysis.tonal.FrameAnalysis`
    fmax: float                #: the upper frequency used [Hz]
    spectrum: tuple[np.ndarray, np.ndarray]     #: (f [Hz], level [dB re 1e-9 m/s])
    bands: tuple[np.ndarray, np.ndarray]        #: (mid [Hz], level [dB re 1e-9 m/s])
    frequency_hz: float        #: the peak frequency, nan without a peak
    tone_level_db: float       #: floored tone level [dB re 1e-9 m/s]
    was_squealing: bool
    squealing: bool
    mode: tuple[int, int] | None


def velocity_window(frame, t_end: float, s: Settings, modes, detector: SquealDetector,
                    fmax: float, judge=None) -> VelocityWindow:
    """What the node publishes for the analysed window ``frame``
    (:func:`~squeal_ros.analysis.analyze_frame`) ending at ``t_end``, up to ``fmax`` [Hz];
    updates ``detector``.  ``judge`` (a :class:`~squeal_ros.live.wheel_judge.Judge`)
    decides whether the tone rings down (its mode's growth rate, or the fixed 1 dB);
    None: the detector's own ``max_decay_db`` test."""
    sel = (frame.f >= s.fmin) & (frame.f <= fmax)
    freq = frame.frequency_hz if frame.peak_psd > 0 else math.nan
    mode = None
    if math.isfinite(freq) and len(modes):
        mode = match_mode(freq, modes.frequency_hz, modes.labels, s.mode_tolerance)
    was = detector.squealing
    decays = None if judge is None else judge.decays(
        frame.level_change_db, mode, s.window_duration, detector.max_decay_db)
    try:
        squealing = detector.update(t_end, frame.prominence_db, frame.level_db,
                                    frame.level_change_db, decays)
    except ValueError:                 # time went backwards: start afresh
        detector.reset()
        squealing = detector.update(t_end, frame.prominence_db, frame.level_db,
                                    frame.level_change_db, decays)
    return VelocityWindow(
        frame, fmax, (frame.f[sel], floor_levels(spectrum_level_db(frame.psd[sel]))),
        (frame.bands.mid_hz, floor_levels(frame.bands.level_db)), float(freq),
        float(floor_levels(frame.tone_level_db)), was, squealing,
        mode if isinstance(mode, tuple) else None)


def friction_rows(x: np.ndarray, dt: float, s: Settings, clip_fmax
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(f [Hz], level [dB re 1 N^2/Hz]) of a friction-force window, up to
    ``clip_fmax(f_top)``; raises ValueError when it cannot be analysed."""
    f, psd = welch_psd(x, 1.0 / dt, segment_duration=s.segment_duration,
                       overlap=s.segment_overlap, window=s.welch_window)
    fmax = clip_fmax(float(f[-1]))
    sel = (f >= s.fmin) & (f <= fmax)
    with np.errstate(divide='ignore'):
        level = 10.0 * np.log10(psd[sel])       # dB re 1 N^2/Hz
    return f[sel], floor_levels(level)


def sound_level_a(x: np.ndarray, dt: float, s: Settings) -> float:
    """A-weighted level (IEC 61672-1) of a sound-pressure window, all frequencies, floored;
    raises ValueError when it cannot be analysed."""
    f, psd = welch_psd(x, 1.0 / dt, segment_duration=s.segment_duration,
                       overlap=s.segment_overlap, window=s.welch_window)
    return float(floor_levels(a_weighted_level_db(f, psd)))


def stream_counts(own: dict[str, int], streams: dict) -> dict[str, int]:
    """The node's problem counts and each stream's ('contact_velocity.gap', ...)."""
    out = dict(own)
    for st in streams.values():
        out.update({f'{st.name}.{k}': v for k, v in st.counts.items()})
        out[f'{st.name}.taken'] = st.taken
        out[f'{st.name}.blocks'] = st.blocks
        out[f'{st.name}.analyses'] = st.analyses
        out[f'{st.name}.skipped'] = st.skipped
    return out


def check_update(values: dict[str, Any], updates: dict[str, Any]
                 ) -> tuple[str | None, dict[str, Any], Any]:
    """(one-line refusal or None, the merged values, the new modal set or None) of a
    parameter change ``updates`` to the node's ``values``."""
    if 'stream_thread' in updates and updates['stream_thread'] != values['stream_thread']:
        return ('stream_thread: read only while running; allowed: set it at start-up',
                values, None)
    merged = {**values, **updates}
    reason = check_settings(merged)
    if reason:
        return reason, values, None
    modes = None
    if any(k in updates for k in modal_names()):
        try:
            modes = modal_set_from(merged)
        except ParameterError as err:
            return str(err), values, None
        except Exception as err:  # e.g. a disc whose modes cannot be computed
            return (f'{", ".join(updates)}: cannot build the modal set: '
                    f'{type(err).__name__}: {err}'.replace('\n', ' ')), values, None
    return None, merged, modes


def new_period(counts: dict[str, int]) -> dict[str, Any]:
    """Counters of a fresh report period (analysis times, blocks per stream)."""
    return {'n': 0, 'sum': 0.0, 'max': 0.0, 'fn': 0, 'fsum': 0.0,
            'start': time.monotonic(), 'counts': counts,
            'blocks': {name: 0 for name in STREAMS}}


def diagnostics(counts: dict[str, int], period: dict[str, Any], streams: dict, frames,
                squealing: bool, fmax_used: float, modes_source: str, judge,
                threaded: bool) -> tuple[str, str, list[tuple[str, str]]]:
    """('stale' | 'warn' | 'ok', message, key/value pairs) of one report period;
    ``judge`` the :class:`~squeal_ros.live.wheel_judge.Judge` in force."""
    now = time.monotonic()
    p = period
    wall = max(now - p['start'], 1e-9)
    new = {k: v - p['counts'].get(k, 0) for k, v in counts.items()}
    fresh = {name: streams[name].blocks - p['blocks'][name] for name in STREAMS}
    problems = []
    if any(new.get(f'{n}.{k}', 0) for n in STREAMS for k in INVALID_KINDS):
        problems.append('invalid blocks')
    if any(new.get(f'{n}.{k}', 0) for n in STREAMS for k in RESET_KINDS):
        problems.append('window reset (gap or sample interval change)')
    for k in ('analysis_error', 'wheel_node.invalid', 'internal_error'):
        if new.get(k, 0):
            problems.append(k.replace('_', ' '))
    if not fresh['contact_velocity']:
        level, message = 'stale', 'no contact_velocity blocks'
    elif problems:
        level, message = 'warn', ', '.join(problems)
    else:
        level, message = 'ok', 'analysing'
    last = frames[-1] if frames else None
    mean_ms = p['sum'] / p['n'] * 1e3 if p['n'] else 0.0
    values = [
        ('squealing', str(squealing).lower()),
        ('squeal frequency [Hz]', f'{last.frequency_hz:.6g}' if last else ''),
        ('squeal level [dB re 1e-9 m/s]', f'{last.tone_level_db:.4g}' if last else ''),
        ('prominence [dB]', f'{last.prominence_db:.4g}' if last else ''),
        ('window level [dB re 1e-9 m/s]', f'{last.level_db:.4g}' if last else ''),
        ('squeal mode', str(last.mode) if last and last.mode else 'none'),
        ('last window [s]', f'{last.t_start:.9g} - {last.t_end:.9g}' if last else ''),
        ('analyses in period', str(p['n'])),
        ('analysis time mean [ms]', f'{mean_ms:.4g}'),
        ('analysis time max [ms]', f'{p["max"] * 1e3:.4g}'),
        ('friction analysis time mean [ms]',
         f'{(p["fsum"] / p["fn"] * 1e3) if p["fn"] else 0:.4g}'),
        ('analysis CPU share [%]', f'{(p["sum"] + p["fsum"]) / wall * 100:.3g}'),
        ('fmax used [Hz]', f'{fmax_used:.6g}'),
        ('modal set', modes_source),
        ('modes', mode_text(judge.modes)),
        ('decay judged by', judge.rule),
        ('block input', 'stream thread' if threaded else 'executor'),
    ]
    for name in STREAMS:
        st = streams[name]
        w = st.window
        values += [
            (f'{name} blocks', str(st.blocks)),
            (f'{name} blocks in period', str(fresh[name])),
            (f'{name} samples', str(st.samples)),
            (f'{name} sample interval [s]', f'{w.dt:.6g}' if w.dt else ''),
            (f'{name} window fill', f'{w.filled}/{w.capacity}'),
            (f'{name} gaps', str(st.counts['gap'])),
            (f'{name} resets', str(sum(st.counts[k] for k in RESET_KINDS))),
            (f'{name} analyses', str(st.analyses)),
            (f'{name} analyses skipped (max_analysis_rate)', str(st.skipped)),
        ]
    values += [(k, str(v)) for k, v in counts.items()
               if k.split('.')[-1] in INVALID_KINDS + RESET_KINDS or k in OTHER_KINDS]
    return level, message, values
