"""The tonal (squeal) detector: prominence, mode matching, hysteresis, frame analysis.

References
----------
.. [5] ISO 1996-2:2007, Acoustics - Description, measurement and assessment of
   environmental noise - Part 2, Annex K (one-third-octave test for prominent
   discrete tones).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any
from collections.abc import Sequence

import numpy as np

from squeal_ros.thresholds import MIN_LEVEL_DB, OFF_PROMINENCE_DB, ON_PROMINENCE_DB
from .checks import as_signal, as_spectrum, check_non_negative, check_positive
from .spectra import band_power, dominant_peak, tone_level_db, velocity_level_db, welch_psd
from .bands import ThirdOctaveBands, third_octave_bands, third_octave_edges, third_octave_index

def tonal_prominence(f: Any, psd: Any, peak_freq: float, *, reference: str = 'mean'
                     ) -> float:
    """Prominence of a tone [dB] by the one-third-octave method (ISO 1996-2 Annex K [5]_).

    The level L_k of the one-third-octave band containing ``peak_freq`` is
    compared with the levels L_{k-1}, L_{k+1} of the two adjacent bands:

    * ``reference='mean'``: ΔL = L_k - (L_{k-1} + L_{k+1})/2 (arithmetic mean
      of the adjacent band levels in dB);
    * ``reference='max'``: ΔL = L_k - max(L_{k-1}, L_{k+1}), the margin by which
      the band exceeds *both* neighbours (the Annex K criterion; it names a
      tone prominent when ΔL exceeds 15 dB at 25-125 Hz, 8 dB at 160-400 Hz,
      5 dB at 500-10000 Hz).

    If only one adjacent band lies inside the spectrum it alone is the reference.

    Parameters
    ----------
    f, psd : array_like
        Velocity spectrum [Hz], [(m/s)²/Hz].
    peak_freq : float
        Tone frequency [Hz], e.g. from :func:`dominant_peak`.
    reference : {'mean', 'max'}
        How the adjacent bands are combined.

    Returns
    -------
    float
        ΔL [dB]; +inf when the neighbours hold no power, NaN when no band does.
    """
    f, psd = as_spectrum(f, psd)
    peak_freq = check_positive('peak_freq', peak_freq)
    if reference not in ('mean', 'max'):
        raise ValueError(f"reference must be 'mean' or 'max', got {reference!r}")
    k = third_octave_index(peak_freq)
    x = np.array([k - 1, k, k + 1])
    lo, hi = third_octave_edges(x)
    inside = (lo >= f[0]) & (hi <= f[-1] * (1 + 1e-12))
    if not inside[1]:
        raise ValueError(f'the one-third-octave band of {peak_freq:g} Hz '
                         f'({lo[1]:.4g}-{hi[1]:.4g} Hz) is not inside the spectrum')
    levels = np.atleast_1d(velocity_level_db(band_power(f, psd, lo, hi)))
    neighbours = levels[[0, 2]][inside[[0, 2]]]
    if neighbours.size == 0:
        raise ValueError('no adjacent one-third-octave band lies inside the spectrum')
    ref = np.mean(neighbours) if reference == 'mean' else np.max(neighbours)
    with np.errstate(invalid='ignore'):
        return float(levels[1] - ref)


# --------------------------------------------------------------------------- modes

def match_mode(frequency_hz: float, mode_frequencies: Any, labels: Sequence,
               tolerance: float = 0.05):
    """Label of the disc mode nearest to a measured frequency, or None.

    The nearness is relative, |f - f_mn| / f_mn; the friction-coupled limit
    cycle sits a little below the free frequency (about 0.3 % for the paper's
    cases, e.g. 6459 Hz for the free 6477 Hz of mode (3,1)), far inside the
    default tolerance.

    Parameters
    ----------
    frequency_hz : float
        Measured (squeal) frequency [Hz].
    mode_frequencies : array_like
        Free natural frequencies f_mn [Hz], > 0.
    labels : sequence
        One label per mode, e.g. (m, n) tuples.
    tolerance : float
        Largest relative distance accepted, > 0.

    Returns
    -------
    label or None
        ``labels[i]`` of the nearest mode, converted to a tuple of ints when it
        is a pair; None when no mode lies within ``tolerance`` or the frequency
        is not finite.
    """
    freqs = as_signal('mode_frequencies', mode_frequencies)
    if np.any(freqs <= 0):
        raise ValueError('mode_frequencies must be > 0')
    if len(labels) != freqs.size:
        raise ValueError(f'labels has {len(labels)} entries for {freqs.size} mode frequencies')
    tolerance = check_positive('tolerance', tolerance)
    try:
        fr = float(frequency_hz)
    except (TypeError, ValueError):
        raise ValueError(f'frequency_hz must be a number, got {frequency_hz!r}') from None
    if not math.isfinite(fr):
        return None
    distance = np.abs(fr - freqs) / freqs
    i = int(np.argmin(distance))
    if distance[i] > tolerance:
        return None
    label = labels[i]
    if isinstance(label, (tuple, list, np.ndarray)) and len(label) == 2:
        return int(label[0]), int(label[1])
    return label


# --------------------------------------------------------------------------- detection

#: default of ``max_decay_db``: a tone whose level falls by more than this between the
#: halves of the judged window decays and is no squeal.  A detector setting, not a
#: literature value: a limit cycle holds its level (0 dB), the ring-down of a stable
#: mode at rate δ falls by 8.69 |δ| T/2 dB over a window of T (δ = -75 1/s, T = 0.1 s:
#: 33 dB); pass ``max_decay_db`` to change it.
MAX_DECAY_DB = 1.0


class SquealDetector:
    """Streaming hysteresis detector of squeal from per-frame tonal prominence and level.

    A frame is *loud and tonal* when prominence >= ``on_threshold_db`` and
    level >= ``min_level_db``; it is *quiet* when prominence < ``off_threshold_db``
    or level < ``min_level_db`` (NaN counts as quiet).  ``squealing`` turns true
    once frames have been loud and tonal without a break for ``on_hold_s``, and
    false once they have been quiet without a break for ``off_hold_s``.  Between
    the thresholds nothing changes, except that the pending on/off timer restarts.
    Times are the frame times (e.g. the end of each analysis window), so the
    detector is deterministic and independent of wall-clock time.

    Parameters
    ----------
    on_threshold_db : float
        Prominence [dB] at or above which a frame counts towards switching on.
    off_threshold_db : float
        Prominence [dB] below which a frame counts towards switching off;
        <= ``on_threshold_db``.
    min_level_db : float
        Level [dB re 1e-9 m/s] below which a frame is quiet whatever its
        prominence.
    on_hold_s, off_hold_s : float
        Hold times [s], >= 0 (0 = switch on the first qualifying frame).
    max_decay_db : float
        A frame whose level falls by more than this [dB] between its halves
        (``level_change_db`` of :meth:`update`) holds a decaying tone - the ring-down
        of a stable mode, however loud and tonal - and counts as quiet.
    """

    def __init__(self, on_threshold_db: float = ON_PROMINENCE_DB,
                 off_threshold_db: float = OFF_PROMINENCE_DB,
                 min_level_db: float = MIN_LEVEL_DB, on_hold_s: float = 0.05,
                 off_hold_s: float = 0.1, max_decay_db: float = MAX_DECAY_DB):
        for name, value in (('on_threshold_db', on_threshold_db),
                            ('off_threshold_db', off_threshold_db),
                            ('min_level_db', min_level_db)):
            if not isinstance(value, (int, float, np.floating, np.integer)) \
                    or isinstance(value, bool) or not math.isfinite(value):
                raise ValueError(f'{name} must be a finite number, got {value!r}')
        if off_threshold_db > on_threshold_db:
            raise ValueError(f'off_threshold_db ({off_threshold_db:g} dB) must be <= '
                             f'on_threshold_db ({on_threshold_db:g} dB) for hysteresis')
        self.on_threshold_db = float(on_threshold_db)
        self.off_threshold_db = float(off_threshold_db)
        self.min_level_db = float(min_level_db)
        self.on_hold_s = check_non_negative('on_hold_s', on_hold_s)
        self.off_hold_s = check_non_negative('off_hold_s', off_hold_s)
        self.max_decay_db = check_non_negative('max_decay_db', max_decay_db)
        self.reset()

    def reset(self) -> None:
        """Forget all history: not squealing, no pending timer, no last time."""
        self.squealing = False
        self.changed_at: float | None = None
        self._pending_since: float | None = None
        self._last_t: float | None = None

    def update(self, t: float, prominence_db: float, level_db: float,
               level_change_db: float = math.nan, decays: bool | None = None) -> bool:
        """Feed one analysis frame; return whether the wheel is squealing after it.

        Parameters
        ----------
        t : float
            Frame time [s], finite, not earlier than the previous frame.
        prominence_db : float
            Tonal prominence of the frame [dB] (:func:`tonal_prominence`).
        level_db : float
            Level of the frame [dB re 1e-9 m/s].
        level_change_db : float, optional
            Level of the frame's second half minus its first half [dB]
            (:attr:`FrameAnalysis.level_change_db`); NaN (default) = not judged.
        decays : bool, optional
            The caller's judgement of the frame's tone (:func:`tone_decays` with its
            mode's growth rate); it replaces the ``max_decay_db`` test of
            ``level_change_db`` when given.
        """
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f't must be finite, got {t!r}')
        if self._last_t is not None and t < self._last_t:
            raise ValueError(f't went backwards ({t:g} s after {self._last_t:g} s); '
                             'call reset() when the stream restarts')
        self._last_t = t
        if decays is None:
            decays = decaying(level_change_db, self.max_decay_db)
        loud = level_db >= self.min_level_db and not decays
        if self.squealing:
            toward_change = not (loud and prominence_db >= self.off_threshold_db)
            hold = self.off_hold_s
        else:
            toward_change = bool(loud and prominence_db >= self.on_threshold_db)
            hold = self.on_hold_s
        if not toward_change:
            self._pending_since = None
            return self.squealing
        if self._pending_since is None:
            self._pending_since = t
        if t - self._pending_since >= hold:
            self.squealing = not self.squealing
            self.changed_at = t
            self._pending_since = None
        return self.squealing


# --------------------------------------------------------------------------- frames

@dataclass(frozen=True)
class FrameAnalysis:
    """Analysis of one window of a velocity stream (:func:`analyze_frame`).

    Attributes
    ----------
    f, psd : Welch spectrum [Hz], [(m/s)²/Hz].
    frequency_hz : dominant peak frequency, refined between bins [Hz].
    peak_psd : interpolated PSD at the peak [(m/s)²/Hz].
    tone_level_db : level of the dominant tone [dB re 1e-9 m/s] (:func:`tone_level_db`).
    level_db : overall level of the window, ∫ psd df [dB re 1e-9 m/s].
    prominence_db : tonal prominence of the peak [dB] (:func:`tonal_prominence`, 'mean').
    bands : one-third-octave band levels (:func:`third_octave_bands`).
    level_change_db : level of the window's second half minus its first half [dB]
        (:func:`half_change_db`); negative for a tone that decays.
    """

    f: np.ndarray
    psd: np.ndarray
    frequency_hz: float
    peak_psd: float
    tone_level_db: float
    level_db: float
    prominence_db: float
    bands: ThirdOctaveBands
    level_change_db: float = math.nan


#: the part of a one-third-octave band below its centre f_c, relative to f_c:
#: 1 - 10^(-1/20) = 0.109 (base-10 bands, :func:`~squeal_ros.analysis.bands.third_octave_edges`)
BAND_LOWER_HALF = 1.0 - 10.0 ** -0.05


def resolving_segment_s(frequency_hz: float) -> float:
    """Shortest Welch segment [s] that keeps a tone at ``frequency_hz`` inside its own
    one-third-octave band: the main lobe of the Hann window's transform reaches ±2/T (the
    window is a sum of three sinc kernels, at 0 and ±1/T, whose first common zeros lie at
    ±2/T), and 2/T <= ``BAND_LOWER_HALF`` · f gives T >= 18.4/f (0.125 s at 147 Hz, 2.8 ms
    at 6.46 kHz).  A shorter segment spreads the tone over the neighbouring bands and its
    prominence (:func:`tonal_prominence`) reads low.  A resolution requirement of the
    analysis, derived here, not a literature value."""
    return 2.0 / (BAND_LOWER_HALF * check_positive('frequency_hz', frequency_hz))


def analyze_frame(x: Any, fs: float, *, segment_duration: float = 0.02,
                  overlap: float = 0.5, window: str | tuple = 'hann', fmin: float = 100.0,
                  fmax: float = 20000.0) -> FrameAnalysis:
    """Spectrum, dominant tone, level, prominence and band levels of one velocity window.

    Parameters
    ----------
    x : array_like
        Contact velocity [m/s], at least two Welch segments long for a stable
        estimate (one is accepted).
    fs : float
        Sample rate [Hz].
    segment_duration, overlap, window
        Passed to :func:`welch_psd`.
    fmin, fmax : float
        Range [Hz] searched for the dominant peak and covered by the bands
        (fmax is clipped to the top of the spectrum).

    Notes
    -----
    The prominence of a tone lower than ``segment_duration`` resolves
    (:func:`resolving_segment_s`: below 920 Hz for 20 ms) is read from a Welch spectrum of
    the same window with segments that resolve it, at most the whole window; the other
    results keep ``segment_duration``.
    """
    f, psd = welch_psd(x, fs, segment_duration=segment_duration, overlap=overlap,
                       window=window)
    fmax = min(check_positive('fmax', fmax), f[-1] / 10 ** 0.1)   # keeps the peak's band inside
    freq, peak = dominant_peak(f, psd, fmin, fmax)
    if not peak > 0:        # a silent window has no tone (the node publishes NaN too)
        freq = math.nan
    power = float(np.trapezoid(psd, f))
    prominence = math.nan
    if freq > 0:
        seg = min(resolving_segment_s(freq), x.size / fs)
        fine = (f, psd) if seg <= segment_duration else welch_psd(
            x, fs, segment_duration=seg, overlap=overlap, window=window)
        prominence = tonal_prominence(*fine, freq)
    tone = tone_level_db(f, psd, freq) if freq > 0 else -math.inf
    return FrameAnalysis(f, psd, freq, peak, tone,
                         velocity_level_db(power), prominence,
                         third_octave_bands(f, psd, fmin, fmax), half_change_db(x))



def half_change_db(x: Any) -> float:
    """Level of the second half of ``x`` minus the level of its first half [dB].

    10 log10 of the ratio of the mean squares: 0 dB for a steady tone, 8.69 δ T/2 dB
    for a tone of amplitude ∝ exp(δ t) over a record of length T (δ < 0: decaying).
    NaN when the first half is silent or ``x`` has fewer than 2 samples.
    """
    x = np.asarray(x, dtype=float)
    half = x.size // 2
    if half < 1:
        return math.nan
    first = float(np.dot(x[:half], x[:half]))
    second = float(np.dot(x[-half:], x[-half:]))
    if not first > 0 or not math.isfinite(first) or not math.isfinite(second):
        return math.nan
    if second == 0:
        return -math.inf
    return 10.0 * math.log10(second / first)


def ring_down_db(growth_rate_per_s: float | None, duration_s: float) -> float:
    """Level change between the halves of a window of ``duration_s`` [s] of a free tone
    decaying at ``growth_rate_per_s`` δ < 0 (:func:`half_change_db` of e^{δt}):
    10 log10 e^{δT} = 4.34 δT [dB]; NaN for a mode that does not decay (δ ≥ 0 or None)."""
    if growth_rate_per_s is None or not growth_rate_per_s < 0:
        return math.nan
    return 10.0 * math.log10(math.e) * growth_rate_per_s * duration_s


def decaying(change_db: float, max_decay_db: float = MAX_DECAY_DB,
             ring_down: float = math.nan) -> bool:
    """True when a level change between halves (:func:`half_change_db`) is a decay: a
    fall of more than ``max_decay_db`` [dB], or, for a mode that the stability analysis
    finds decaying (``ring_down`` from :func:`ring_down_db`, < 0), a fall of at least half
    of its own ring-down - a lightly damped wheel mode rings down for seconds, by a
    fraction of a dB over the judged window (NaN change: not judged, False)."""
    if change_db < -max_decay_db:
        return True
    return bool(ring_down < 0 and change_db <= 0.5 * ring_down)


def tone_decays(change_db: float, growth_rate_per_s: float | None, duration_s: float,
                max_decay_db: float = MAX_DECAY_DB) -> bool:
    """Whether a tone whose level changed by ``change_db`` between the halves of a window
    of ``duration_s`` [s] rings down, judged against the stability analysis of its mode.

    ``growth_rate_per_s`` δ [1/s] is the mode's linear growth rate at the operating point
    in force (None: no analysis, or the tone is no mode's).  A mode that the analysis finds
    growing (δ >= 0) does not ring down: a fall of its tone is its limit cycle following
    the conditions (its amplitude is of order V), not a decay.  Otherwise
    :func:`decaying` with the mode's own ring-down (:func:`ring_down_db`; none when δ is
    None, then the ``max_decay_db`` fall alone).
    """
    if growth_rate_per_s is not None and growth_rate_per_s >= 0:
        return False
    return decaying(change_db, max_decay_db, ring_down_db(growth_rate_per_s, duration_s))


def mode_index(label, labels: Sequence) -> int | None:
    """Position of ``label`` (from :func:`match_mode`) in ``labels``, or None."""
    if label is None:
        return None
    for j, lab in enumerate(labels):
        if tuple(lab) == tuple(label):
            return j
    return None
