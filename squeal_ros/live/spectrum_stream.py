"""Window and stream bookkeeping of the ``spectrum`` node (no rclpy here).

The node (:mod:`squeal_ros.nodes.spectrum`) wires ROS topics to these pieces: the
analysis settings in force (:class:`Settings`), one sliding :class:`Window` and
:class:`StreamState` per input stream, and the :class:`Frame` record of each
analysis.  The parameter names are those of :mod:`squeal_ros.params.spectrum`.

Windowing and timing
--------------------
The time base is **simulation time**, the sample times inside the blocks: an
analysis is due every 1/``publish_rate`` s of stream time, and it runs in the
handling of the first block whose last sample reaches the due time, over the
newest ``window_duration`` s of samples (window end = that sample).  So the
output is deterministic (independent of CPU load and of the wheel's
real_time_factor) and follows the stream: no blocks, no output.  At real time
the node publishes at publish_rate per wall second.  Consecutive windows
overlap by 1 - 1/(publish_rate·window_duration) (0 for the defaults 10 Hz and
0.1 s: back to back; a negative value means stretches between windows are not
analysed).  ``max_analysis_rate`` caps analyses per steady-clock second (a wheel
far faster than real time would otherwise cost publish_rate × its speed-up):
due windows over the cap are skipped and counted, never queued.

Per block the work is O(block): the samples are copied into a ring buffer of
round(window_duration/Δt) samples; the window is made contiguous only when it
is analysed.  The first analysis after a start or reset needs a full window.

Gaps, Δt changes and bad blocks
-------------------------------
Each stream (contact_velocity, friction_force) has its own window.  A block
continues the window when its t_0 is the last sample time plus Δt (within
Δt/4).  Otherwise the window is **reset** (emptied, never zero-filled or
spliced: a spliced window would show the discontinuity as a broadband click and
a wrong prominence), the reason is logged and counted:

* ``gap``: t_0 lies k·Δt later, k >= 2 (k - 1 samples, e.g. a dropped block);
* ``misaligned``: t_0 is later by a non-integer number of samples;
* ``time_jump_back``: t_0 is not after the last sample (the wheel restarted, a
  bag loops); the squeal detector starts afresh too;
* ``dt_change``: the block's Δt = (t_{N-1} - t_0)/(N-1) differs from the
  window's by more than 1e-4 relative: 'sample interval changed from X to Y
  s, window reset' (a block of one sample cannot show its Δt and is judged
  against the window's).

No window ever spans a gap, so every published spectrum is of gap-free data;
after a reset the next output comes one window later (``squealing`` keeps its
value meanwhile).  Block sizes may change from block to block.  Blocks that
break the contract (:func:`~squeal_ros.nodes.blocks.read_block`: ``malformed``,
``no_time``, ``non_finite``, ``non_monotonic``; here also ``non_uniform``, times
not evenly spaced) are dropped, counted per kind and logged at most once per 5
s per kind; the next good block then usually shows a gap.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from squeal_ros.analysis import SquealDetector
from squeal_ros.model.system import ModalSet, build_modal_set
from squeal_ros.params import SPEC_BY_NAME, Spec, defaults
from squeal_ros.params import spectrum as spectrum_params
from .block_format import BlockError

#: the input streams, in the order of the diagnostics
STREAMS = ('contact_velocity', 'friction_force', 'sound_pressure')
#: contract violations counted per stream (read_block's kinds and non_uniform)
INVALID_KINDS = ('malformed', 'no_time', 'non_finite', 'non_monotonic', 'non_uniform')
#: reasons of a window reset, counted per stream
RESET_KINDS = ('gap', 'misaligned', 'time_jump_back', 'dt_change')
#: other problems (not per stream)
OTHER_KINDS = ('analysis_error', 'fmax_clipped', 'wheel_node.unavailable',
               'wheel_node.invalid', 'internal_error')

#: published instead of levels below it (and of -inf)
LEVEL_FLOOR_DB = -300.0
#: relative change of Δt that counts as a new sample interval
DT_RTOL = 1e-4
#: a block continues the window when t_0 - t_last is within this many Δt of Δt
CONTINUITY_TOL = 0.25
#: analyses kept for :meth:`SpectrumNode.frames`
FRAME_HISTORY = 2000


def node_specs() -> list[Spec]:
    """The specs the spectrum node declares: its own, every model-group one (the wheel's
    model: modes and operating point), vehicle.file and diagnostics_period."""
    model = [s for s in SPEC_BY_NAME.values() if s.group == 'model']
    return list(spectrum_params.SPECTRUM_SPECS) + model + [SPEC_BY_NAME['vehicle.file'],
                                                           SPEC_BY_NAME['diagnostics_period']]


def modal_names() -> list[str]:
    """Names of the model parameters that fix the modal set."""
    return [s.name for s in SPEC_BY_NAME.values()
            if s.group == 'model' and s.name.startswith(spectrum_params.MODAL_PREFIXES)]


def modal_set_from(values: dict[str, Any]) -> ModalSet:
    """The modal set of (validated) modal parameters, defaults for the rest."""
    full = defaults('model')
    full.update({k: v for k, v in values.items() if k in full})
    return build_modal_set(full)[0]


def check_settings(values: dict[str, Any]) -> str | None:
    """One-line reason why these spectrum parameters do not fit together, or None."""
    if values['segment_duration'] > values['window_duration']:
        return (f'window_duration: {values["window_duration"]:g} s is shorter than one Welch '
                f'segment (segment_duration {values["segment_duration"]:g} s); allowed: '
                f'>= segment_duration')
    if values['fmax'] <= values['fmin']:
        return (f'fmax: {values["fmax"]:g} Hz is not above fmin ({values["fmin"]:g} Hz); '
                f'allowed: > fmin')
    try:
        SquealDetector(values['detector.on_prominence'], values['detector.off_prominence'],
                       values['detector.min_level'], values['detector.on_hold'],
                       values['detector.off_hold'])
    except ValueError as err:
        return (f'detector.off_prominence: {err}; allowed: <= detector.on_prominence'
                if 'off_threshold' in str(err) else f'detector: {err}')
    return None


@dataclasses.dataclass(frozen=True)
class Settings:
    """The analysis settings in force (an immutable snapshot handed to the stream)."""

    window_duration: float
    hop: float
    segment_duration: float
    segment_overlap: float
    welch_window: str
    fmin: float
    fmax: float
    on_prominence: float
    off_prominence: float
    min_level: float
    on_hold: float
    off_hold: float
    mode_tolerance: float
    max_analysis_rate: float

    @classmethod
    def from_values(cls, v: dict[str, Any]) -> Settings:
        return cls(v['window_duration'], 1.0 / v['publish_rate'], v['segment_duration'],
                   v['segment_overlap'], v['welch_window'], v['fmin'], v['fmax'],
                   v['detector.on_prominence'], v['detector.off_prominence'],
                   v['detector.min_level'], v['detector.on_hold'], v['detector.off_hold'],
                   v['mode_tolerance'], v['max_analysis_rate'])


class Window:
    """Sliding window of one uniformly sampled stream, fed block by block (no ROS).

    A ring buffer of ``round(duration/Δt)`` samples (at least 8).  :meth:`push`
    appends a block in O(block) and resets the window when the block does not
    continue the stream (see the module docstring); :meth:`due` says whether
    an analysis is due, :meth:`data` returns the window in time order.
    """

    def __init__(self, duration: float, hop: float):
        self.duration = float(duration)
        self.hop = float(hop)
        self.dt: float | None = None
        self.t_last: float | None = None
        self.capacity = 0
        self._buf = np.zeros(0)
        self._pos = 0
        self.filled = 0
        self.next_due = math.inf
        self._pending: tuple[float, float] | None = None   # a lone first sample
        self.resets = 0

    # -------------------------------------------------------------- state
    @property
    def t_start(self) -> float:
        """Time of the oldest sample in the window [s] (NaN when empty)."""
        if not self.filled or self.t_last is None or self.dt is None:
            return math.nan
        return self.t_last - (self.filled - 1) * self.dt

    @property
    def full(self) -> bool:
        return self.capacity > 0 and self.filled >= self.capacity

    def _clear(self) -> None:
        self.filled = 0
        self._pos = 0
        self.next_due = math.inf
        self._pending = None

    def _allocate(self) -> None:
        self.capacity = max(8, int(round(self.duration / self.dt)))
        self._buf = np.zeros(self.capacity)
        self._clear()

    def configure(self, duration: float, hop: float) -> None:
        """New window length and hop, keeping the newest samples (no reset)."""
        self.hop = float(hop)
        if duration == self.duration:
            return
        self.duration = float(duration)
        if self.dt is None:
            return
        keep = self.data() if self.filled else np.zeros(0)
        t_last = self.t_last
        self._allocate()
        if keep.size:
            self._write(keep[-self.capacity:])
            self.t_last = t_last
            self._schedule_after_refill()

    def _schedule_after_refill(self) -> None:
        if self.full:
            self.next_due = self.t_last
        else:
            self.next_due = self.t_last + (self.capacity - self.filled) * self.dt

    # -------------------------------------------------------------- feeding
    def push(self, t: np.ndarray, x: np.ndarray) -> list[tuple[str, str]]:
        """Append one block; return the resets it caused as (kind, message) pairs.

        Raises
        ------
        BlockError
            kind ``non_uniform`` when the block's sample times are not evenly
            spaced (the block is then ignored).
        """
        n = int(t.size)
        step = None
        if n >= 2:
            step = float(t[-1] - t[0]) / (n - 1)
            if n > 2:
                dev = float(np.max(np.abs(np.diff(t) - step)))
                if dev > 1e-3 * step:
                    raise BlockError('non_uniform', f'sample steps vary by {dev:.3g} s around '
                                     f'{step:.6g} s')
        t0 = float(t[0])
        events: list[tuple[str, str]] = []
        if self.t_last is not None and t0 <= self.t_last:
            events.append(('time_jump_back', f'block starts at t = {t0:.9g} s, not after the '
                           f'last sample at {self.t_last:.9g} s (stream restarted?); '
                           'window reset'))
            self._clear()
            self.t_last = None
            if step is not None:
                self._set_dt(step)
        elif self.dt is not None and step is not None \
                and abs(step - self.dt) > DT_RTOL * self.dt:
            events.append(('dt_change', f'sample interval changed from {self.dt:.6g} to '
                           f'{step:.6g} s, window reset'))
            self._set_dt(step)
            self.t_last = None
        elif self.dt is not None and self.t_last is not None:
            steps = (t0 - self.t_last) / self.dt
            if abs(steps - 1.0) > CONTINUITY_TOL:
                k = int(round(steps))
                if abs(steps - k) <= CONTINUITY_TOL:
                    events.append(('gap', f'gap of {k - 1} samples '
                                   f'({(k - 1) * self.dt:.6g} s) before t = {t0:.9g} s; '
                                   'window reset'))
                else:
                    events.append(('misaligned', f'block starts {t0 - self.t_last:.6g} s '
                                   f'after the last sample, not a whole number of '
                                   f'dt = {self.dt:.6g} s; window reset'))
                self._clear()
                self.t_last = None
        if self.dt is None:
            if step is None and self._pending is None:
                self._pending = (t0, float(x[0]))       # wait for a second sample
                self.t_last = t0
                return events
            pending, self._pending = self._pending, None
            if step is None:
                step = t0 - pending[0]
            self._set_dt(step)
            if pending is not None and abs((t0 - pending[0]) / step - 1.0) <= CONTINUITY_TOL:
                self._write(np.array([pending[1]]))
                self.t_last = pending[0]
        self.resets += len(events)
        was_empty = self.filled == 0
        self._write(x)
        self.t_last = float(t[-1])
        if was_empty or self.next_due == math.inf:
            self._schedule_after_refill()
        return events

    def _set_dt(self, dt: float) -> None:
        self.dt = float(dt)
        self._allocate()

    def _write(self, x: np.ndarray) -> None:
        c, n = self.capacity, x.size
        if n >= c:
            self._buf[:] = x[n - c:]
            self._pos = 0
            self.filled = c
            return
        end = self._pos + n
        if end <= c:
            self._buf[self._pos:end] = x
        else:
            k = c - self._pos
            self._buf[self._pos:] = x[:k]
            self._buf[:n - k] = x[k:]
        self._pos = end % c
        self.filled = min(c, self.filled + n)

    # -------------------------------------------------------------- analysis
    def due(self) -> bool:
        """True when the window is full and its end reached the next due time."""
        return self.full and self.t_last >= self.next_due - 0.5 * self.dt

    def advance(self) -> None:
        """Schedule the next analysis one hop after the last due time (past t_last)."""
        limit = self.t_last + 0.5 * self.dt
        if self.next_due <= limit:
            self.next_due += (math.floor((limit - self.next_due) / self.hop) + 1) * self.hop

    def data(self) -> np.ndarray:
        """The window's samples in time order (a copy)."""
        if self.filled < self.capacity:
            return self._buf[:self.filled].copy()
        return np.concatenate((self._buf[self._pos:], self._buf[:self._pos]))


@dataclasses.dataclass(frozen=True)
class Frame:
    """What one analysis of the velocity window found (also kept in :meth:`frames`)."""

    t_start: float
    t_end: float
    frequency_hz: float
    tone_level_db: float
    level_db: float
    prominence_db: float
    squealing: bool
    mode: tuple[int, int] | None
    fmax_hz: float
    #: level of the window's second half minus its first [dB] (the decay judged)
    level_change_db: float = math.nan


def floor_levels(levels: np.ndarray) -> np.ndarray:
    """Levels with NaN and -inf (and anything below) replaced by LEVEL_FLOOR_DB."""
    return np.maximum(np.nan_to_num(np.asarray(levels, dtype=float), nan=LEVEL_FLOOR_DB,
                                    neginf=LEVEL_FLOOR_DB), LEVEL_FLOOR_DB)


class StreamState:
    """Per-topic state of the spectrum node: window and counters."""

    def __init__(self, name: str, settings: Settings):
        self.name = name
        self.window = Window(settings.window_duration, settings.hop)
        self.taken = 0          # messages handled completely, valid or not
        self.blocks = 0         # valid blocks
        self.samples = 0
        self.counts = {k: 0 for k in INVALID_KINDS + RESET_KINDS}
        self.analyses = 0
        self.skipped = 0
        self.last_analysis_wall = -math.inf
        self.last_block_wall: float | None = None
