"""Where in a run the wheel squeals: the tonal verdict of consecutive windows, as intervals.

A run whose conditions change (a route, the rig's misalignment sweep) squeals in
some stretches and not in others; the run's verdict judges only its final window.
:class:`SquealTimeline` takes the blocks of a run as they are simulated, judges every
window of ``window`` s with the same criterion as the verdict
(:func:`~squeal_ros.analysis.verdict.analyze_run`: tonal prominence >= 10 dB and
level >= 40 dB re 1e-9 m/s, :func:`~squeal_ros.analysis.tonal.analyze_frame`, and a tone
that does not ring down, :func:`~squeal_ros.analysis.tonal.tone_decays`) and joins
consecutive squealing windows into intervals.  Memory: one window and the intervals,
whatever the run's length.

The ring-down is judged against the stability analysis of the operating point in force:
``growth_rates(t)`` gives each mode's linear growth rate δ at the conditions a block
starting at ``t`` runs under (a route's V, U, s_x: :func:`squeal_ros.runs.pipeline.
route_growth_rates`), and the largest growth rate of any eigenvalue there; a window takes
the largest of each over its blocks, so that it counts as a ring-down of a mode only where
that mode decays throughout it.  A tone that names no mode (or whose mode the analysis
cannot pair) is judged by the slowest decay of the point when every eigenvalue decays:
each component of the motion then falls at least that fast.

A window in which the iteration diverged (a block's ``divergences``: |v| exceeded the
velocity limit and the policy reset or stopped it) is no squeal, as in the verdict ("a
blow-up is no squeal").  Consecutive windows that are tonal or diverged form one episode;
an episode with a divergence in it is a blow-up (:attr:`SquealTimeline.blow_ups`), not a
squeal interval, from its first window to its last.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any
from collections.abc import Callable, Sequence

import numpy as np

from squeal_ros.thresholds import MIN_LEVEL_DB
from squeal_ros.thresholds import ON_PROMINENCE_DB as PROMINENCE_THRESHOLD_DB
from .tonal import MAX_DECAY_DB, analyze_frame, match_mode, mode_index, tone_decays

#: reference velocity of the levels [m/s] (ISO 1683)
V_REF = 1e-9
#: windows this far below MIN_LEVEL_DB in plain mean square skip the spectrum [dB]
SCREEN_MARGIN_DB = 10.0


@dataclass
class SquealInterval:
    """One stretch of consecutive squealing windows.

    ``start_s``/``end_s`` are the first window's start and the last window's end;
    ``level_db`` (re 1e-9 m/s), ``frequency_hz`` and ``mode`` are the loudest window's
    (NaN, NaN and None for a blow-up); ``divergences``: how many times the iteration
    diverged within (0 for squeal).
    """
    start_s: float
    end_s: float
    level_db: float
    frequency_hz: float
    mode: tuple[int, int] | None
    windows: int = 1
    divergences: int = 0

    def as_dict(self) -> dict[str, Any]:
        return {'start_s': self.start_s, 'end_s': self.end_s, 'level_db': self.level_db,
                'frequency_hz': self.frequency_hz,
                'mode': list(self.mode) if self.mode is not None else None,
                'windows': self.windows, 'divergences': self.divergences}


@dataclass
class SquealTimeline:
    """Judge a run window by window as its blocks arrive (``append(block)``).

    Parameters
    ----------
    dt : time step Δt [s].
    modes : anything with ``frequency_hz`` and ``labels`` to name the mode, or None.
    window : window length [s]; at least two 20 ms Welch segments (default 0.05 s).
    growth_rates : ``growth_rates(t)`` -> (rates, largest): the linear growth rate δ
        [1/s] of each mode of ``modes`` at the operating point in force from time ``t``
        [s] (a block's start), and the largest growth rate of any eigenvalue there, each
        None where the stability analysis has no answer; None (default): no stability
        analysis, no ring-down judged (prominence and level only).
    max_decay_db : the decay threshold of :func:`~squeal_ros.analysis.tonal.tone_decays`.

    ``intervals`` are the squeal intervals, ``blow_ups`` the episodes with a divergence
    (see the module docstring).  A trailing part shorter than a window is not judged.
    """
    dt: float
    modes: Any = None
    window: float = 0.05
    growth_rates: Callable[[float], Sequence[float] | None] | None = None
    max_decay_db: float = MAX_DECAY_DB
    intervals: list[SquealInterval] = field(default_factory=list)
    blow_ups: list[SquealInterval] = field(default_factory=list)
    judged: int = 0

    def __post_init__(self):
        if not (math.isfinite(self.window) and self.window >= 0.04):
            raise ValueError(f'window must be >= 0.04 s (two 20 ms segments), got {self.window}')
        self._n = int(round(self.window / self.dt))
        self._buf = np.empty(self._n)
        self._fill = 0
        self._open: str | None = None   # the episode the last window ended in: 'squeal',
        #                                 'blow_up' or None (a quiet window)
        self._divergences: list[int] = []   # sample indices not yet judged
        self._rates: np.ndarray | None = None    # largest δ per mode over the window
        self._largest: float | None = None        # largest δ of any eigenvalue
        self._unpaired = self._unbounded = False  # a block of the window had no answer

    def append(self, block) -> None:
        x = np.asarray(block.velocity, dtype=float)
        self._divergences.extend(getattr(block, 'divergences', ()))
        point = (None, None)
        if self.growth_rates is not None and x.size:
            point = self.growth_rates(float(np.asarray(block.t)[0]))
        while x.size:
            if self.growth_rates is not None:
                self._hold(*point)
            take = min(self._n - self._fill, x.size)
            self._buf[self._fill:self._fill + take] = x[:take]
            self._fill += take
            x = x[take:]
            if self._fill == self._n:
                self._judge()
                self._fill = 0
                self._rates, self._largest = None, None
                self._unpaired = self._unbounded = False

    def _hold(self, rates, largest) -> None:
        """Take a block's growth rates into the window's largest ones."""
        if rates is None:
            self._unpaired = True
        else:
            r = np.asarray(rates, dtype=float)
            self._rates = r if self._rates is None else np.maximum(self._rates, r)
        if largest is None:
            self._unbounded = True
        else:
            self._largest = largest if self._largest is None else max(self._largest, largest)

    def _growth(self, mode) -> float | None:
        """The window's largest δ [1/s] of ``mode``; for a tone of no paired mode the
        largest δ of any eigenvalue when that decays; else None (no answer)."""
        j = None if self.modes is None else mode_index(mode, self.modes.labels)
        if j is not None and not self._unpaired and self._rates is not None:
            return float(self._rates[j])
        if not self._unbounded and self._largest is not None and self._largest < 0:
            return self._largest
        return None

    def _judge(self) -> None:
        start = self.judged * self._n * self.dt
        end = start + self._n * self.dt
        self.judged += 1
        k_end = self.judged * self._n
        diverged = sum(1 for k in self._divergences if k < k_end)
        if diverged:
            self._divergences = [k for k in self._divergences if k >= k_end]
            self._blow_up(start, end, diverged)
            return
        # a window can squeal only if its level reaches MIN_LEVEL_DB; the Welch estimate
        # of that level exceeds the plain mean square by at most the Hann window's 4.3 dB
        # (a burst at a segment's centre), so 10 dB below it no spectrum is needed
        power = float(np.dot(self._buf, self._buf)) / self._n
        if not power >= V_REF ** 2 * 10 ** ((MIN_LEVEL_DB - SCREEN_MARGIN_DB) / 10):
            self._open = None
            return
        frame = analyze_frame(self._buf, 1.0 / self.dt)
        squeal = (frame.prominence_db >= PROMINENCE_THRESHOLD_DB
                  and frame.level_db >= MIN_LEVEL_DB)
        mode = None
        if squeal and self.modes is not None:
            mode = match_mode(frame.frequency_hz, self.modes.frequency_hz, self.modes.labels,
                              0.05)
        if squeal and self.growth_rates is not None:
            squeal = not tone_decays(frame.level_change_db, self._growth(mode),
                                     self.window, self.max_decay_db)
        if not squeal:
            self._open = None
            return
        if self._open == 'blow_up':           # a tonal window of a blow-up episode
            self._blow_up(start, end, 0)
        elif self._open == 'squeal':
            iv = self.intervals[-1]
            iv.end_s = end
            iv.windows += 1
            if frame.level_db > iv.level_db:
                iv.level_db, iv.frequency_hz, iv.mode = frame.level_db, frame.frequency_hz, mode
        else:
            self.intervals.append(SquealInterval(start, end, frame.level_db,
                                                 frame.frequency_hz, mode))
            self._open = 'squeal'

    def _blow_up(self, start: float, end: float, divergences: int) -> None:
        """Window [start, end) in a blow-up episode: the open squeal interval joins it."""
        if self._open == 'squeal':
            iv = self.intervals.pop()
            self.blow_ups.append(SquealInterval(iv.start_s, end, math.nan, math.nan, None,
                                                iv.windows + 1, divergences))
        elif self._open == 'blow_up':
            iv = self.blow_ups[-1]
            iv.end_s = end
            iv.windows += 1
            iv.divergences += divergences
        else:
            self.blow_ups.append(SquealInterval(start, end, math.nan, math.nan, None, 1,
                                                divergences))
        self._open = 'blow_up'
