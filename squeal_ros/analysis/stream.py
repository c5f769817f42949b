"""The verdict of a run fed chunk by chunk, in memory that does not grow with the run.

:class:`StreamAnalyzer` takes the blocks of a run as they are simulated (or read
back from a file) and keeps only

* the *head*: the first ``head_duration`` s (default 1 s), where onset and growth are
  measured - the paper's runs reach their limit cycle within about 10-100 ms
  (growth rates of hundreds per second);
* the *tail*: the last 2 · ``final_duration`` s, whose second half is the final
  window of the spectrum verdict (the first half keeps the band-pass filter's
  start-up transient out of it);
* running maxima: the whole-run peak |v| and when it occurred.

A run no longer than the head is held whole and judged by
:func:`~squeal_ros.analysis.verdict.analyze_run` itself, so the streamed verdict
of such a run equals the in-memory one exactly.  A longer run is judged by the
same steps on the head and the tail: frequency, levels, prominence and mode from
the final window (the same numbers as in memory); the final amplitude from the
band-passed tail; onset and growth from the band-passed head (None when the run
has not grown within the head).

:func:`run_status` turns a verdict and the run's divergences into the one status
that ``simulate``, ``analyze`` and the plots all report.
"""
from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np

from squeal_ros.thresholds import MIN_LEVEL_DB, ON_PROMINENCE_DB
from .tonal import (MAX_DECAY_DB, analyze_frame, half_change_db, match_mode, mode_index,
                    ring_down_db, tone_decays)
from .transients import band_component_envelope, fit_growth_rate, onset_time
from .verdict import RunVerdict, analyze_run, refine_growth

#: the shortest record the verdict can be computed on [samples] (analyze_run's minimum)
MIN_SAMPLES = 64
#: default length of the head, where onset and growth are measured [s]; its analysis is
#: a fixed cost per run (about 40 ms of CPU at Δt = 6 µs), small against a long run
HEAD_DURATION = 1.0


def run_status(verdict: dict, divergences: int = 0,
               segment_duration: float = 0.02) -> tuple[str, str]:
    """(status, reason) of a run: 'diverged', 'too short', 'squeal' or 'quiet'.

    A run with divergences is 'diverged' whatever its spectrum says (a blow-up, or a
    reset after one, is no limit cycle).  A run whose final window is shorter than
    one Welch segment (``segment_duration``, which sets the 50 Hz bins) is 'too
    short' to judge.  Otherwise the verdict's ``squeal`` decides.
    """
    if divergences:
        first = verdict.get('first_divergence_s')
        at = f' (first at t = {first:.6g} s)' if first is not None else ''
        return 'diverged', (f'{divergences} divergence(s){at}: |v| exceeded velocity_limit; '
                            'a blow-up is no squeal')
    window = verdict.get('final_window_s')
    if verdict.get('squeal') is None or window is None:
        return 'too short', verdict.get('analysis_error', 'no verdict')
    length = window[1] - window[0]
    if length < segment_duration * (1 - 1e-6) - 1e-12:
        return 'too short', (f'the final window is {length * 1e3:.3g} ms, shorter than one '
                             f'{segment_duration * 1e3:g} ms spectrum segment; run at least '
                             f'{2 * segment_duration:g} s')
    if verdict['squeal']:
        return 'squeal', 'a prominent, loud tone in the final window'
    if verdict.get('decaying'):
        change = verdict.get('tone_change_db')
        by = f' by {-change:.3g} dB' if change is not None else ''
        return 'quiet', (f'the tone decays{by} between the halves of the final window: the '
                         'ring-down of a stable mode, not squeal')
    level = verdict.get('level_db')
    if level is None or not level >= verdict.get('min_level_db', MIN_LEVEL_DB):
        return 'quiet', 'the level of the final window is below the detector\'s threshold'
    return 'quiet', 'no tone prominent enough in the final window'


class StreamAnalyzer:
    """Accumulate a run chunk by chunk; :meth:`verdict` judges it at the end.

    Parameters
    ----------
    time_step : Δt [s].
    modes : modal table (``frequency_hz``, ``labels``) to name the mode, or None.
    t0 : time of the first sample [s].
    head_duration : length of the head kept for onset and growth [s].
    keep_overview : also keep per-bucket min/max of v and F for ``buckets`` buckets of
        a run of ``expected_samples`` (what a plot of a long run draws).
    **options : passed on to :func:`~squeal_ros.analysis.verdict.analyze_run`.
    """

    def __init__(self, time_step: float, modes: Any = None, t0: float = 0.0,
                 head_duration: float = HEAD_DURATION, **options):
        self.dt = float(time_step)
        self.t0 = float(t0)
        self.modes = modes
        self.options = options
        final = options.get('final_duration', 0.1)
        self.n_head = max(MIN_SAMPLES, int(round(head_duration / self.dt)))
        self.n_tail = max(MIN_SAMPLES, int(round(2 * final / self.dt)))
        self._head_v = np.empty(self.n_head)
        self._head_F = np.empty(self.n_head)
        self._tail: deque[tuple[np.ndarray, np.ndarray]] = deque()
        self._tail_len = 0
        self.samples = 0
        self.peak = 0.0           # whole-run max |v| [m/s]
        self.peak_sample = -1
        self._cached: tuple[int, RunVerdict] | None = None

    def feed(self, velocity: np.ndarray, friction_force: np.ndarray) -> None:
        """Add the next stretch of the run (v [m/s], F [N], equal lengths)."""
        v = np.asarray(velocity, dtype=float)
        F = np.asarray(friction_force, dtype=float)
        n = v.size
        if n == 0:
            return
        k0 = self.samples
        if k0 < self.n_head:
            take = min(self.n_head - k0, n)
            self._head_v[k0:k0 + take] = v[:take]
            self._head_F[k0:k0 + take] = F[:take]
        i_hi, i_lo = int(np.argmax(v)), int(np.argmin(v))
        i = i_hi if v[i_hi] >= -v[i_lo] else i_lo
        if abs(v[i]) > self.peak or self.peak_sample < 0:
            self.peak, self.peak_sample = float(abs(v[i])), k0 + i
        keep = v[-self.n_tail:], F[-self.n_tail:]
        self._tail.append((keep[0].copy(), keep[1].copy()))
        self._tail_len += keep[0].size
        while self._tail_len - self._tail[0][0].size >= self.n_tail:
            self._tail_len -= self._tail.popleft()[0].size
        self.samples = k0 + n

    @property
    def held_whole(self) -> bool:
        """True while the whole run fits in the head (the verdict is then exact)."""
        return self.samples <= self.n_head

    def record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, v, F) of a run held whole (see :attr:`held_whole`)."""
        if not self.held_whole:
            raise ValueError('the run is longer than the head; only head and tail are kept')
        n = self.samples
        return self.time(0, n), self._head_v[:n], self._head_F[:n]

    def head(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, v, F) of the first min(samples, head) samples."""
        n = min(self.samples, self.n_head)
        return self.time(0, n), self._head_v[:n], self._head_F[:n]

    def tail(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, v, F) of the last min(samples, 2 final windows) samples."""
        if not self._tail:
            return np.empty(0), np.empty(0), np.empty(0)
        v = np.concatenate([c[0] for c in self._tail])[-self.n_tail:]
        F = np.concatenate([c[1] for c in self._tail])[-self.n_tail:]
        return self.time(self.samples - v.size, self.samples), v, F

    def time(self, k0: int, k1: int) -> np.ndarray:
        """t_k = t0 + k Δt for k in [k0, k1) [s]."""
        return self.t0 + self.dt * np.arange(k0, k1)

    def notes(self, verdict: dict) -> dict:
        """What a reader of a long run's verdict must know (empty for a run held whole)."""
        if self.held_whole or not verdict.get('squeal') or verdict.get('onset_time_s') is not None:
            return {}
        return {'onset_note': f'no onset within the first {self.n_head * self.dt:g} s (the '
                              'head where onset and growth are measured)'}

    def summary(self) -> dict:
        """The verdict of what was fed as a JSON-ready dict with its notes and
        ``dominant_frequency_hz``; for fewer than :data:`MIN_SAMPLES` samples, ``squeal``
        None and an ``analysis_error``."""
        if self.samples < MIN_SAMPLES:
            summary = {'squeal': None, 'analysis_error': f'{self.samples} samples are too '
                       f'few to judge (at least {MIN_SAMPLES})'}
        else:
            summary = self.verdict().to_dict()
            summary.update(self.notes(summary))
        summary['dominant_frequency_hz'] = summary.get('frequency_hz')
        return summary

    def verdict(self) -> RunVerdict:
        """The verdict of everything fed so far (ValueError below 64 samples)."""
        if self.samples < MIN_SAMPLES:
            raise ValueError(f'{self.samples} samples are too few to judge; allowed: at least '
                             f'{MIN_SAMPLES} ({MIN_SAMPLES * self.dt:.3g} s)')
        if self._cached is not None and self._cached[0] == self.samples:
            return self._cached[1]          # (the summary and the plot both ask)
        if self.held_whole:
            t, v, F = self.record()
            verdict = analyze_run(t, v, F, self.modes, **self.options)
        else:
            verdict = self._long_verdict(self.t0 + self.dt * self.peak_sample)
        self._cached = (self.samples, verdict)
        return verdict

    def _long_verdict(self, peak_t: float) -> RunVerdict:
        o = dict(final_duration=0.1, segment_duration=0.02, fmin=100.0, fmax=20000.0,
                 prominence_threshold_db=ON_PROMINENCE_DB,
                 min_level_db=MIN_LEVEL_DB, onset_fraction=0.5,
                 growth_fractions=(0.01, 0.3), relative_bandwidth=0.2, mode_tolerance=0.05,
                 max_decay_db=MAX_DECAY_DB, mode_growth_rates=None)
        o.update(self.options)
        dt, fs = self.dt, 1.0 / self.dt
        n_final = max(32, min(int(round(o['final_duration'] / dt)), self.samples // 2))
        t_tail, v_tail, F_tail = self.tail()
        n_final = min(n_final, v_tail.size)
        final = slice(v_tail.size - n_final, v_tail.size)
        frame = analyze_frame(v_tail[final], fs,
                              segment_duration=min(o['segment_duration'], n_final * dt),
                              fmin=o['fmin'], fmax=o['fmax'])
        loud = frame.level_db >= o['min_level_db']
        tonal = bool(frame.prominence_db >= o['prominence_threshold_db'] and loud)
        squeal, change, ring, growth = False, math.nan, math.nan, None
        mode = None
        if self.modes is not None and loud:
            mode = match_mode(frame.frequency_hz, self.modes.frequency_hz, self.modes.labels,
                              o['mode_tolerance'])
        onset = growth = g_start = g_end = math.nan
        method = None
        final_amplitude = 0.0
        if math.isfinite(frame.frequency_hz):
            f0, bw = frame.frequency_hz, o['relative_bandwidth']
            comp_tail, env_tail = band_component_envelope(v_tail, fs, f0, bw)
            final_amplitude = math.sqrt(2.0 * float(np.mean(comp_tail[final] ** 2)))
            change = half_change_db(comp_tail[final])
            j = mode_index(mode, self.modes.labels) if self.modes is not None else None
            if j is not None and o['mode_growth_rates'] is not None:
                growth = float(np.asarray(o['mode_growth_rates'], float)[j])
            ring = ring_down_db(growth, n_final * dt)
            squeal = tonal and not tone_decays(change, growth, n_final * dt,
                                               o['max_decay_db'])
            if squeal and final_amplitude > 0:
                t_head, v_head, _ = self.head()
                env_head = band_component_envelope(v_head, fs, f0, bw)[1]
                reference = max(float(np.max(env_head)), float(np.max(env_tail)))
                onset = onset_time(t_head, env_head, final_amplitude, o['onset_fraction'])
                growth, g_start, g_end = fit_growth_rate(
                    t_head, env_head, reference, low_fraction=o['growth_fractions'][0],
                    high_fraction=o['growth_fractions'][1], skip=3.0 / f0)
                growth, method = refine_growth(t_head, v_head, dt, f0, growth, g_start, g_end)
        return RunVerdict(
            squeal=squeal, frequency_hz=frame.frequency_hz, level_db=frame.level_db,
            tone_level_db=frame.tone_level_db, prominence_db=frame.prominence_db, mode=mode,
            onset_time_s=None if not math.isfinite(onset) else float(onset),
            growth_rate_per_s=None if not math.isfinite(growth) else float(growth),
            growth_window_s=None if not math.isfinite(growth) else (g_start, g_end),
            final_amplitude=final_amplitude,
            final_peak_velocity=float(np.max(np.abs(v_tail[final]))),
            run_peak_velocity=self.peak, run_peak_time_s=peak_t,
            mean_friction_force=float(np.mean(F_tail[final])),
            final_window_s=(float(t_tail[final][0]), float(t_tail[-1])),
            growth_method=method,
            tone_change_db=None if not math.isfinite(change) else float(change),
            decaying=tone_decays(change, growth, n_final * dt, o['max_decay_db']),
            ring_down_db=None if not math.isfinite(ring) else float(ring))
