"""Signal analysis of contact-velocity streams: spectra, bands, squeal detection, fits.

ROS-free and array-first (in the style of :mod:`scipy.signal`): every function
takes plain arrays with explicit units, validates its arguments and raises
:class:`ValueError` with a one-line reason.  The spectrum node and the offline
``squeal analyze`` command both call this module, so live and offline verdicts
agree.

Units and references
--------------------
* Velocities in m/s, times in s, frequencies in Hz, forces in N.
* Power spectral densities are one-sided, in (m/s)²/Hz (``scaling='density'``
  of :func:`scipy.signal.welch`): integrating the PSD over frequency gives the
  mean-square velocity.
* Velocity levels are in dB re v_ref = 1e-9 m/s (ISO 1683:2015, Table 1),
  L_v = 10 log10(v_rms² / v_ref²); spectrum levels in dB re (1e-9 m/s)²/Hz.
* One-third-octave bands follow IEC 61260-1:2014 (base-10 system): exact
  mid-band frequencies f_m = 1000 · 10^(x/10) Hz for integer x, band edges
  f_m · 10^(∓1/20), nominal mid-band frequencies from the R10 series (Annex E).

References
----------
.. [1] M. A. Heckl and I. D. Abrahams, "Curve squeal of train wheels, part 1:
   mathematical model for its generation", J. Sound Vib. 229(3), 669-693, 2000.
.. [2] P. D. Welch, "The use of fast Fourier transform for the estimation of
   power spectra", IEEE Trans. Audio Electroacoust. 15(2), 70-73, 1967.
.. [3] ISO 1683:2015, Acoustics - Preferred reference values for acoustical and
   vibratory levels.
.. [4] IEC 61260-1:2014, Electroacoustics - Octave-band and fractional-octave-band
   filters - Part 1: Specifications.
.. [5] ISO 1996-2:2007, Acoustics - Description, measurement and assessment of
   environmental noise - Part 2, Annex K (one-third-octave test for prominent
   discrete tones).
.. [6] M. Gasior and J. L. Gonzalez, "Improving FFT frequency measurement
   resolution by parabolic and Gaussian spectrum interpolation", AIP Conf. Proc.
   732, 276-285, 2004.
"""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple, Sequence

import numpy as np
from scipy import fft, signal

#: Reference velocity of velocity levels [m/s] (ISO 1683).
V_REF = 1e-9

#: Nominal mid-band frequencies of one decade of one-third-octave bands,
#: x mod 10 = 0..9 (IEC 61260-1 Annex E, R10 preferred numbers), times 10^k.
_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


# --------------------------------------------------------------------------- validation

def _as_signal(name: str, x: Any, min_length: int = 1) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f'{name} must be 1-D, got shape {arr.shape}')
    if arr.size < min_length:
        raise ValueError(f'{name} needs at least {min_length} samples, got {arr.size}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name} contains NaN or infinite values')
    return arr


def _positive(name: str, value: Any) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a number, got {value!r}') from None
    if not (math.isfinite(out) and out > 0):
        raise ValueError(f'{name} must be finite and > 0, got {value!r}')
    return out


def _non_negative(name: str, value: Any) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a number, got {value!r}') from None
    if not (math.isfinite(out) and out >= 0):
        raise ValueError(f'{name} must be finite and >= 0, got {value!r}')
    return out


def _fraction(name: str, value: Any, *, allow_zero: bool = True) -> float:
    out = _non_negative(name, value)
    if out >= 1 or (out == 0 and not allow_zero):
        bound = '[0, 1)' if allow_zero else '(0, 1)'
        raise ValueError(f'{name} must lie in {bound}, got {value!r}')
    return out


def _as_spectrum(f: Any, psd: Any) -> tuple[np.ndarray, np.ndarray]:
    f = _as_signal('f', f, min_length=2)
    psd = _as_signal('psd', psd, min_length=2)
    if f.shape != psd.shape:
        raise ValueError(f'f and psd must have the same length, got {f.size} and {psd.size}')
    if np.any(np.diff(f) <= 0):
        raise ValueError('f must be strictly increasing')
    if np.any(psd < 0):
        raise ValueError('psd must be >= 0 (a power spectral density)')
    return f, psd


def sample_interval(t: Any, rtol: float = 1e-6) -> float:
    """Sample interval Δt [s] of a uniformly sampled time vector.

    Parameters
    ----------
    t : array_like
        Sample times [s], at least 2, strictly increasing and uniformly spaced.
    rtol : float
        Largest allowed relative deviation of any step from the mean step.

    Raises
    ------
    ValueError
        When ``t`` is not uniformly sampled (e.g. a dropped block was spliced in).
    """
    t = _as_signal('t', t, min_length=2)
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not dt > 0:
        raise ValueError('t must be strictly increasing')
    steps = np.diff(t)
    if np.max(np.abs(steps - dt)) > rtol * dt + 1e-12 * abs(t[-1]):
        raise ValueError(f't is not uniformly sampled (steps from {steps.min():.6g} to '
                         f'{steps.max():.6g} s); analyse gap-free stretches only')
    return float(dt)


# --------------------------------------------------------------------------- spectra, levels

def welch_psd(x: Any, fs: float, *, segment_duration: float = 0.02, overlap: float = 0.5,
              window: str | tuple = 'hann') -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectral density by Welch's method [2]_.

    Parameters
    ----------
    x : array_like
        Signal, e.g. contact velocity [m/s], uniformly sampled at ``fs``.
    fs : float
        Sample rate [Hz] (1/Δt).
    segment_duration : float
        Length of each Welch segment [s]; nperseg = round(segment_duration · fs),
        clipped to len(x).  The bin spacing is fs/nperseg ≈ 1/segment_duration
        (50 Hz for the default 0.02 s).
    overlap : float
        Fraction of a segment shared by neighbours, in [0, 1).
    window : str or tuple
        Any window :func:`scipy.signal.get_window` accepts; default periodic Hann
        (main lobe ±2 bins, first side lobe -31 dB, equivalent noise bandwidth
        1.5 bins).

    Returns
    -------
    f : ndarray
        Frequencies [Hz], 0 … fs/2.
    psd : ndarray
        One-sided PSD [unit²/Hz] (``scaling='density'``, each segment's mean
        removed, segments averaged by the mean): ∫ psd df = mean square of x,
        for tones and for broadband signals alike.

    Raises
    ------
    ValueError
        If ``x`` is not a finite 1-D array of at least 8 samples or a parameter
        is out of range.
    """
    x = _as_signal('x', x, min_length=8)
    fs = _positive('fs', fs)
    segment_duration = _positive('segment_duration', segment_duration)
    overlap = _fraction('overlap', overlap)
    nperseg = min(x.size, max(8, int(round(segment_duration * fs))))
    noverlap = min(nperseg - 1, int(round(overlap * nperseg)))
    # = signal.welch(x, fs, window=window, nperseg=nperseg, noverlap=noverlap,
    #               detrend='constant', return_onesided=True, scaling='density',
    #               average='mean'), computed directly: the same numbers to rounding,
    # about 3x faster (no ShortTimeFFT set-up per call; the spectrum node calls this
    # 20 times a second)
    try:
        win = _segment_window(window, nperseg)
    except TypeError:          # unhashable: explicit window values, as welch accepts them
        win = np.asarray(window, dtype=float)
        if win.shape != (nperseg,):
            raise ValueError(f'window has {win.size} values for segments of {nperseg} '
                             'samples') from None
    step = nperseg - noverlap
    count = (x.size - noverlap) // step
    segments = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::step][:count]
    segments = (segments - segments.mean(axis=1, keepdims=True)) * win
    spec = fft.rfft(segments, axis=1)
    psd = (spec.real ** 2 + spec.imag ** 2).mean(axis=0) / (fs * float(np.dot(win, win)))
    psd[1:nperseg - nperseg // 2] *= 2.0   # one-sided: all but DC (and Nyquist, even n)
    return fft.rfftfreq(nperseg, 1.0 / fs), psd


@functools.lru_cache(maxsize=16)
def _segment_window(window: str | tuple, nperseg: int) -> np.ndarray:
    """Periodic window of ``nperseg`` samples (:func:`scipy.signal.get_window`), cached."""
    win = np.asarray(signal.get_window(window, nperseg), dtype=float)
    win.flags.writeable = False
    return win


def velocity_level_db(power: Any) -> np.ndarray | float:
    """Velocity level L_v = 10 log10(v_rms² / v_ref²) [dB re 1e-9 m/s] (ISO 1683 [3]_).

    Parameters
    ----------
    power : float or array_like
        Mean-square velocity v_rms² [(m/s)²], >= 0.  Zero gives -inf.

    Returns
    -------
    float or ndarray
        Level(s) in dB re 1e-9 m/s; 1e-6 m/s rms is 60 dB.
    """
    p = np.asarray(power, dtype=float)
    if np.any(p < 0) or np.any(np.isnan(p)):
        raise ValueError('power must be >= 0 (a mean-square velocity in (m/s)^2)')
    with np.errstate(divide='ignore'):
        out = 10.0 * np.log10(p / V_REF ** 2)
    return float(out) if out.ndim == 0 else out


def spectrum_level_db(psd: Any) -> np.ndarray | float:
    """Spectrum level 10 log10(psd / v_ref²) [dB re (1e-9 m/s)²/Hz] of a velocity PSD.

    Parameters
    ----------
    psd : float or array_like
        Velocity PSD [(m/s)²/Hz], >= 0.  Zero gives -inf.
    """
    return velocity_level_db(psd)


def rms_level_db(x: Any) -> float:
    """Velocity level of a signal, 10 log10(mean(x²) / v_ref²) [dB re 1e-9 m/s]."""
    x = _as_signal('x', x)
    return velocity_level_db(float(np.mean(x * x)))


def band_power(f: Any, psd: Any, f_low: Any, f_high: Any) -> np.ndarray | float:
    """Integral of a PSD over [f_low, f_high] [unit²], partial bins weighted by overlap.

    The PSD is read as piecewise constant: bin k covers the interval between the
    mid-points to its neighbours (the first and last bin extend by half a
    spacing outward).  A bin partly inside the band contributes psd_k times the
    overlapping width, so band powers add up exactly over adjacent bands.

    Parameters
    ----------
    f, psd : array_like
        Spectrum from :func:`welch_psd` [Hz], [unit²/Hz].
    f_low, f_high : float or array_like
        Band edges [Hz], f_low <= f_high (broadcast together).

    Returns
    -------
    float or ndarray
        Power in each band [unit²] (mean square for a velocity PSD).
    """
    f, psd = _as_spectrum(f, psd)
    lo = np.asarray(f_low, dtype=float)
    hi = np.asarray(f_high, dtype=float)
    if np.any(~np.isfinite(lo)) or np.any(~np.isfinite(hi)) or np.any(hi < lo):
        raise ValueError('band edges must be finite with f_low <= f_high')
    mids = 0.5 * (f[1:] + f[:-1])
    edges = np.concatenate([[f[0] - (mids[0] - f[0])], mids, [f[-1] + (f[-1] - mids[-1])]])
    cumulative = np.concatenate([[0.0], np.cumsum(psd * np.diff(edges))])
    out = np.interp(hi, edges, cumulative) - np.interp(lo, edges, cumulative)
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------------- peaks

def refine_peak(f: Any, psd: Any, index: int) -> tuple[float, float]:
    """Frequency and height of a spectral peak, refined between bins.

    Method: Gaussian interpolation [6]_ - a parabola through the natural log of
    the PSD at bins index-1, index, index+1; its vertex gives the frequency
    offset δ = (ln p₋ - ln p₊) / (2 (ln p₋ - 2 ln p₀ + ln p₊)) bins and the
    peak height.  For a Hann window the bias is below about 0.02 bin (1 Hz at
    50 Hz bins), much smaller than plain parabolic interpolation on linear power.

    Parameters
    ----------
    f, psd : array_like
        Uniformly spaced spectrum [Hz], [unit²/Hz].
    index : int
        Bin of the local maximum to refine.

    Returns
    -------
    frequency_hz : float
        Interpolated peak frequency [Hz]; the bin frequency when ``index`` is
        the first or last bin, not a local maximum, or a neighbour is zero.
    peak_power : float
        Interpolated PSD at the peak [unit²/Hz] (the bin value in those cases).
    """
    f, psd = _as_spectrum(f, psd)
    if isinstance(index, (bool, np.bool_)) or not isinstance(index, (int, np.integer)):
        raise ValueError(f'index must be an integer, got {index!r}')
    if not 0 <= index < f.size:
        raise ValueError(f'index {index} is outside the spectrum (0 … {f.size - 1})')
    fk, pk = float(f[index]), float(psd[index])
    if index in (0, f.size - 1):
        return fk, pk
    p_minus, p0, p_plus = psd[index - 1:index + 2]
    if min(p_minus, p0, p_plus) <= 0 or p0 < max(p_minus, p_plus):
        return fk, pk
    a, b, c = np.log([p_minus, p0, p_plus])
    curvature = a - 2 * b + c
    if curvature >= 0:
        return fk, pk
    delta = 0.5 * (a - c) / curvature
    spacing = 0.5 * (f[index + 1] - f[index - 1])
    return float(fk + delta * spacing), float(np.exp(b - 0.25 * (a - c) * delta))


def dominant_peak(f: Any, psd: Any, fmin: float = 0.0, fmax: float = math.inf
                  ) -> tuple[float, float]:
    """Highest peak of a PSD within [fmin, fmax], refined by :func:`refine_peak`.

    Parameters
    ----------
    f, psd : array_like
        Spectrum [Hz], [unit²/Hz].
    fmin, fmax : float
        Search range [Hz]; at least one bin must fall inside.

    Returns
    -------
    frequency_hz, peak_power : float
        As :func:`refine_peak`.
    """
    f, psd = _as_spectrum(f, psd)
    fmin = _non_negative('fmin', fmin)
    if not fmax > fmin:
        raise ValueError(f'fmax ({fmax!r}) must be > fmin ({fmin!r})')
    inside = np.flatnonzero((f >= fmin) & (f <= fmax))
    if inside.size == 0:
        raise ValueError(f'no frequency bin in [{fmin:g}, {fmax:g}] Hz')
    index = int(inside[np.argmax(psd[inside])])
    return refine_peak(f, psd, index)


def tone_level_db(f: Any, psd: Any, frequency_hz: float, half_width_bins: float = 3.0
                  ) -> float:
    """Level of a tone [dB re 1e-9 m/s]: PSD integrated over ±half_width_bins bins.

    The Hann main lobe spans ±2 bins, so the default ±3 bins holds the tone's
    whole power (plus the broadband power in that narrow band).

    Parameters
    ----------
    f, psd : array_like
        Velocity spectrum [Hz], [(m/s)²/Hz].
    frequency_hz : float
        Tone frequency [Hz], e.g. from :func:`dominant_peak`.
    half_width_bins : float
        Half width of the integration band in bin spacings.
    """
    f, psd = _as_spectrum(f, psd)
    frequency_hz = _non_negative('frequency_hz', frequency_hz)
    half = _positive('half_width_bins', half_width_bins) * (f[1] - f[0])
    return velocity_level_db(band_power(f, psd, frequency_hz - half, frequency_hz + half))


# --------------------------------------------------------------------------- 1/3 octaves

class ThirdOctaveBands(NamedTuple):
    """One-third-octave band levels (IEC 61260-1 base-10), returned by
    :func:`third_octave_bands`."""

    mid_hz: np.ndarray
    """Exact mid-band frequencies f_m = 1000 · 10^(x/10) [Hz]."""
    level_db: np.ndarray
    """Band levels [dB re 1e-9 m/s] (-inf for a band without power)."""
    nominal_hz: np.ndarray
    """Nominal mid-band frequencies [Hz] (e.g. 6300 for 6309.6), for labels."""


def third_octave_index(frequency_hz: Any) -> np.ndarray | int:
    """Band number x of the one-third-octave band containing ``frequency_hz`` (x = 0 at 1 kHz)."""
    fr = np.asarray(frequency_hz, dtype=float)
    if np.any(~(fr > 0)) or np.any(~np.isfinite(fr)):
        raise ValueError('frequency_hz must be finite and > 0')
    x = np.rint(10.0 * np.log10(fr / 1000.0)).astype(int)
    return int(x) if x.ndim == 0 else x


def third_octave_mid(x: Any) -> np.ndarray:
    """Exact mid-band frequency 1000 · 10^(x/10) [Hz] of band number(s) x."""
    return 1000.0 * 10.0 ** (np.asarray(x, dtype=float) / 10.0)


def third_octave_edges(x: Any) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper band-edge frequencies f_m · 10^(∓1/20) [Hz] of band number(s) x."""
    mid = third_octave_mid(x)
    return mid * 10.0 ** (-0.05), mid * 10.0 ** 0.05


def nominal_third_octave(x: Any) -> np.ndarray:
    """Nominal mid-band frequency [Hz] of band number(s) x (R10 series, IEC 61260-1 Annex E)."""
    x = np.asarray(x, dtype=int)
    return np.asarray(_R10)[x % 10] * 10.0 ** (x // 10 + 3)


def third_octave_bands(f: Any, psd: Any, fmin: float = 100.0, fmax: float = 20000.0
                       ) -> ThirdOctaveBands:
    """One-third-octave band levels of a velocity PSD (IEC 61260-1 base-10 [4]_).

    Each band's power is the PSD integrated between its exact edges with
    :func:`band_power` (bins partly inside weighted by the overlapping width),
    i.e. ideal rectangular band filters; the level is 10 log10(P / v_ref²).
    Bands narrower than the bin spacing are interpolated, not resolved: use
    segments longer than about 4/(0.23 · fmin) s for the lowest band.

    Parameters
    ----------
    f, psd : array_like
        Velocity spectrum [Hz], [(m/s)²/Hz] from :func:`welch_psd`.
    fmin, fmax : float
        The bands containing fmin and fmax [Hz] and all between are returned
        (nominal values such as 100 and 20000 select exactly those bands);
        bands reaching above the last frequency bin are dropped.

    Returns
    -------
    ThirdOctaveBands
        (mid_hz, level_db, nominal_hz), a named tuple of equal-length arrays.

    Raises
    ------
    ValueError
        When no band lies wholly inside the spectrum.
    """
    f, psd = _as_spectrum(f, psd)
    fmin = _positive('fmin', fmin)
    fmax = _positive('fmax', fmax)
    if fmax < fmin:
        raise ValueError(f'fmax ({fmax:g} Hz) must be >= fmin ({fmin:g} Hz)')
    x = np.arange(third_octave_index(fmin), third_octave_index(fmax) + 1)
    lo, hi = third_octave_edges(x)
    keep = hi <= f[-1] * (1 + 1e-12)
    if not np.any(keep):
        raise ValueError(f'no one-third-octave band between {fmin:g} and {fmax:g} Hz lies '
                         f'inside the spectrum (top bin {f[-1]:g} Hz)')
    x, lo, hi = x[keep], lo[keep], hi[keep]
    levels = np.atleast_1d(velocity_level_db(band_power(f, psd, lo, hi)))
    return ThirdOctaveBands(third_octave_mid(x), levels, nominal_third_octave(x))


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
    f, psd = _as_spectrum(f, psd)
    peak_freq = _positive('peak_freq', peak_freq)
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
    freqs = _as_signal('mode_frequencies', mode_frequencies)
    if np.any(freqs <= 0):
        raise ValueError('mode_frequencies must be > 0')
    if len(labels) != freqs.size:
        raise ValueError(f'labels has {len(labels)} entries for {freqs.size} mode frequencies')
    tolerance = _positive('tolerance', tolerance)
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
        prominence (a decaying tone is still tonal).
    on_hold_s, off_hold_s : float
        Hold times [s], >= 0 (0 = switch on the first qualifying frame).
    """

    def __init__(self, on_threshold_db: float = 10.0, off_threshold_db: float = 6.0,
                 min_level_db: float = 40.0, on_hold_s: float = 0.05,
                 off_hold_s: float = 0.1):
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
        self.on_hold_s = _non_negative('on_hold_s', on_hold_s)
        self.off_hold_s = _non_negative('off_hold_s', off_hold_s)
        self.reset()

    def reset(self) -> None:
        """Forget all history: not squealing, no pending timer, no last time."""
        self.squealing = False
        self.changed_at: float | None = None
        self._pending_since: float | None = None
        self._last_t: float | None = None

    def update(self, t: float, prominence_db: float, level_db: float) -> bool:
        """Feed one analysis frame; return whether the wheel is squealing after it.

        Parameters
        ----------
        t : float
            Frame time [s], finite, not earlier than the previous frame.
        prominence_db : float
            Tonal prominence of the frame [dB] (:func:`tonal_prominence`).
        level_db : float
            Level of the frame [dB re 1e-9 m/s].
        """
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f't must be finite, got {t!r}')
        if self._last_t is not None and t < self._last_t:
            raise ValueError(f't went backwards ({t:g} s after {self._last_t:g} s); '
                             'call reset() when the stream restarts')
        self._last_t = t
        loud = level_db >= self.min_level_db       # False for NaN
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
    """

    f: np.ndarray
    psd: np.ndarray
    frequency_hz: float
    peak_psd: float
    tone_level_db: float
    level_db: float
    prominence_db: float
    bands: ThirdOctaveBands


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
    """
    f, psd = welch_psd(x, fs, segment_duration=segment_duration, overlap=overlap,
                       window=window)
    fmax = min(_positive('fmax', fmax), f[-1] / 10 ** 0.1)   # keeps the peak's band inside
    freq, peak = dominant_peak(f, psd, fmin, fmax)
    if not peak > 0:        # a silent window has no tone (the node publishes NaN too)
        freq = math.nan
    power = float(np.trapezoid(psd, f))
    prominence = tonal_prominence(f, psd, freq) if freq > 0 else math.nan
    tone = tone_level_db(f, psd, freq) if freq > 0 else -math.inf
    return FrameAnalysis(f, psd, freq, peak, tone,
                         velocity_level_db(power), prominence,
                         third_octave_bands(f, psd, fmin, fmax))


def spectrogram(t: Any, x: Any, *, segment_duration: float = 0.005, overlap: float = 0.75,
                window: str | tuple = 'hann') -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Short-time spectrum levels of a velocity signal (:func:`scipy.signal.spectrogram`).

    Parameters
    ----------
    t : array_like
        Uniform sample times [s] (only t[0] and Δt are used).
    x : array_like
        Velocity [m/s], same length as ``t``.
    segment_duration : float
        Segment length [s] (time resolution; bin spacing ≈ 1/segment_duration).
    overlap : float
        Fraction of a segment shared by neighbours, in [0, 1).
    window : str or tuple
        Window, default Hann.

    Returns
    -------
    f : ndarray
        Frequencies [Hz].
    t_mid : ndarray
        Segment mid times [s] (absolute: t[0] + offset).
    level_db : ndarray, shape (len(f), len(t_mid))
        One-sided spectrum level [dB re (1e-9 m/s)²/Hz]; -inf for zero power.
    """
    x = _as_signal('x', x, min_length=8)
    t = np.asarray(t, dtype=float)
    if t.shape != x.shape:
        raise ValueError(f't and x must have the same length, got {t.size} and {x.size}')
    dt = sample_interval(t)
    segment_duration = _positive('segment_duration', segment_duration)
    overlap = _fraction('overlap', overlap)
    nperseg = min(x.size, max(8, int(round(segment_duration / dt))))
    noverlap = min(nperseg - 1, int(round(overlap * nperseg)))
    f, ts, sxx = signal.spectrogram(x, 1.0 / dt, window=window, nperseg=nperseg,
                                    noverlap=noverlap, detrend='constant',
                                    scaling='density', mode='psd')
    return f, t[0] + ts, np.asarray(spectrum_level_db(sxx))


# --------------------------------------------------------------------------- envelopes, fits

def band_component(x: Any, fs: float, centre_hz: float, relative_bandwidth: float = 0.2,
                   order: int = 4) -> np.ndarray:
    """The component of ``x`` near ``centre_hz``: zero-phase Butterworth band-pass.

    Pass band centre·(1 - B/2) … centre·(1 + B/2), B = ``relative_bandwidth``,
    filtered forwards and backwards (:func:`scipy.signal.sosfiltfilt`, odd
    extension by 8/bandwidth seconds at both ends), so the response is |H|² of
    an ``order``-th order Butterworth band-pass, without phase shift.

    Parameters
    ----------
    x : array_like
        Signal [any unit], at least 64 samples.
    fs : float
        Sample rate [Hz].
    centre_hz : float
        Centre frequency [Hz]; the upper band edge must lie below fs/2.
    relative_bandwidth : float
        Pass band width relative to the centre, in (0, 1).
    order : int
        Butterworth order, 1 … 10.

    Returns
    -------
    ndarray
        Band-passed signal [unit of x], same length as ``x``.
    """
    x = _as_signal('x', x, min_length=64)
    fs = _positive('fs', fs)
    centre_hz = _positive('centre_hz', centre_hz)
    b = _fraction('relative_bandwidth', relative_bandwidth, allow_zero=False)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) \
            or not 1 <= order <= 10:
        raise ValueError(f'order must be an integer in 1 … 10, got {order!r}')
    lo, hi = centre_hz * (1 - b / 2), centre_hz * (1 + b / 2)
    if hi >= fs / 2:
        raise ValueError(f'band {lo:.4g}-{hi:.4g} Hz reaches the Nyquist frequency '
                         f'{fs / 2:.4g} Hz')
    sos = signal.butter(order, [lo, hi], btype='bandpass', fs=fs, output='sos')
    # odd extension continues a tone smoothly; make it long enough (8/bandwidth) for
    # the filter's start-up transient to die out inside the padding, not in the data
    padlen = min(x.size - 1, max(3 * (2 * len(sos) + 1), int(math.ceil(8 * fs / (hi - lo)))))
    return signal.sosfiltfilt(sos, x, padlen=padlen)


def hilbert_envelope(x: Any) -> np.ndarray:
    """|x + i H{x}|, the envelope of a narrow-band signal (:func:`scipy.signal.hilbert`).

    The FFT is zero-padded to twice the length, so the end of the record does
    not wrap round onto its start; the envelope is still least accurate within
    a few periods of either end (truncation).
    """
    x = _as_signal('x', x, min_length=2)
    n_fft = fft.next_fast_len(2 * x.size)
    return np.abs(signal.hilbert(x, n_fft)[:x.size])


def band_envelope(x: Any, fs: float, centre_hz: float, relative_bandwidth: float = 0.2,
                  order: int = 4) -> np.ndarray:
    """Hilbert envelope [unit of x] of the component of ``x`` near ``centre_hz``:
    :func:`hilbert_envelope` of :func:`band_component` (same parameters)."""
    return hilbert_envelope(band_component(x, fs, centre_hz, relative_bandwidth, order))


def fit_growth_rate(t: Any, envelope: Any, reference: float, *, low_fraction: float = 0.01,
                    high_fraction: float = 0.3, skip: float = 0.0
                    ) -> tuple[float, float, float]:
    """Exponential growth rate σ [1/s] of an envelope A(t) ≈ A0 e^{σt}.

    The fit window is the growth stage: it ends where A first reaches
    ``high_fraction`` · ``reference`` and starts at the last time before that
    at which A was at or below ``low_fraction`` · ``reference`` (or at
    t[0] + ``skip`` when A never was that small, or if that is later).  σ is
    the least-squares slope of ln A against t over that window.

    Parameters
    ----------
    t : array_like
        Sample times [s].
    envelope : array_like
        Envelope A(t) >= 0, same length as ``t``.
    reference : float
        Final (limit-cycle or largest) amplitude [unit of A], > 0.
    low_fraction, high_fraction : float
        Window bounds relative to ``reference``, 0 < low < high <= 1.
    skip : float
        Time [s] after t[0] excluded (filter and Hilbert start-up), >= 0.

    Returns
    -------
    growth_rate_per_s : float
        σ [1/s]; NaN when the window holds fewer than 8 samples or A never
        reaches high_fraction · reference after ``skip``.
    t_start, t_end : float
        The fit window [s] (NaN when there is none).
    """
    t = _as_signal('t', t, min_length=2)
    env = _as_signal('envelope', envelope, min_length=2)
    if env.shape != t.shape:
        raise ValueError(f't and envelope must have the same length, got {t.size} and '
                         f'{env.size}')
    reference = _positive('reference', reference)
    low = _positive('low_fraction', low_fraction)
    high = _positive('high_fraction', high_fraction)
    if not low < high <= 1:
        raise ValueError(f'need 0 < low_fraction < high_fraction <= 1, got {low:g}, {high:g}')
    first = int(np.searchsorted(t, t[0] + _non_negative('skip', skip)))
    above = np.flatnonzero(env[first:] >= high * reference)
    if above.size == 0:
        return math.nan, math.nan, math.nan
    end = first + int(above[0])
    below = np.flatnonzero(env[first:end] <= low * reference)
    start = first + (int(below[-1]) if below.size else 0)
    window = slice(start, end + 1)
    if end + 1 - start < 8 or np.any(env[window] <= 0):
        return math.nan, math.nan, math.nan
    slope = np.polyfit(t[window] - t[start], np.log(env[window]), 1)[0]
    return float(slope), float(t[start]), float(t[end])


def onset_time(t: Any, envelope: Any, reference: float, fraction: float = 0.5) -> float:
    """First time [s] at which ``envelope`` reaches ``fraction`` · ``reference``; NaN if never."""
    t = _as_signal('t', t, min_length=1)
    env = _as_signal('envelope', envelope, min_length=1)
    if env.shape != t.shape:
        raise ValueError('t and envelope must have the same length')
    reference = _positive('reference', reference)
    fraction = _positive('fraction', fraction)
    hits = np.flatnonzero(env >= fraction * reference)
    return float(t[hits[0]]) if hits.size else math.nan


# --------------------------------------------------------------------------- offline verdict

@dataclass(frozen=True)
class RunVerdict:
    """What :func:`analyze_run` concludes about a simulated (or recorded) run.

    Attributes
    ----------
    squeal : True when the final window holds a prominent, loud tone.
    frequency_hz : dominant frequency of the final window, refined between bins [Hz].
    level_db : overall velocity level of the final window [dB re 1e-9 m/s].
    tone_level_db : level of the dominant tone in the final window [dB re 1e-9 m/s].
    prominence_db : its one-third-octave prominence [dB] (:func:`tonal_prominence`).
    mode : (m, n) of the matched disc mode, or None.
    onset_time_s : first time the dominant component's envelope reaches
        ``onset_fraction`` (default 50 %) of its final level [s]; None without squeal.
    growth_rate_per_s : exponential growth rate of that envelope over the growth
        stage [1/s] (:func:`fit_growth_rate`); None when there is no growth stage.
    growth_window_s : (start, end) of the growth fit [s], or None.
    final_amplitude : amplitude √2 · rms of the dominant (band-passed) component
        over the final window [m/s] - the limit-cycle amplitude of that component.
    peak_velocity : max |v| over the final window [m/s].
    mean_friction_force : mean friction force over the final window [N], or None.
    final_window_s : (start, end) of the final window [s].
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
    peak_velocity: float
    mean_friction_force: float | None
    final_window_s: tuple[float, float]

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
                prominence_threshold_db: float = 10.0, min_level_db: float = 40.0,
                onset_fraction: float = 0.5, growth_fractions: tuple[float, float] = (0.01, 0.3),
                relative_bandwidth: float = 0.2, mode_tolerance: float = 0.05) -> RunVerdict:
    """Offline verdict on a run: squeal or not, frequency, level, mode, onset and growth.

    Steps

    1. *Final window*: the last ``final_duration`` s, at most the second half of
       the run.  Its Welch spectrum gives the dominant frequency
       (:func:`dominant_peak`), the levels and the tonal prominence
       (:func:`tonal_prominence`, mean of adjacent bands).  ``squeal`` is
       prominence >= ``prominence_threshold_db`` and level >= ``min_level_db``.
    2. *Envelope*: Hilbert envelope of the velocity band-passed around the
       dominant frequency (:func:`band_component`, :func:`hilbert_envelope`);
       the final amplitude is √2 times the rms of that component over the final
       window.
    3. *Onset*: first time the envelope reaches ``onset_fraction`` of the final
       amplitude (:func:`onset_time`), i.e. the end of the growth stage and the
       approach to the limit cycle.  (For a run that grows without bound, e.g.
       the linear law, there is no limit cycle and the onset merely marks half
       the mean amplitude of the final window.)
    4. *Growth rate*: least-squares slope of ln(envelope) over the growth stage,
       from the last time it was below ``growth_fractions[0]`` to the first
       time it reached ``growth_fractions[1]`` of the largest envelope value
       (which is the limit-cycle amplitude, or the last amplitude of a run that
       grows without bound); the first three periods are skipped.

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
        :class:`~squeal_ros.model.ModalSet`) to name the mode.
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
    """
    v = _as_signal('velocity', velocity, min_length=64)
    t = np.asarray(t, dtype=float)
    if t.shape != v.shape:
        raise ValueError(f't and velocity must have the same length, got {t.size} and {v.size}')
    dt = sample_interval(t)
    fs = 1.0 / dt
    final_duration = _positive('final_duration', final_duration)
    n_final = max(32, min(int(round(final_duration / dt)), v.size // 2))
    final = slice(v.size - n_final, v.size)
    frame = analyze_frame(v[final], fs, segment_duration=min(segment_duration, n_final * dt),
                          fmin=fmin, fmax=fmax)
    squeal = bool(frame.prominence_db >= prominence_threshold_db
                  and frame.level_db >= min_level_db)
    mode = None
    if modes is not None:
        mode = match_mode(frame.frequency_hz, modes.frequency_hz, modes.labels, mode_tolerance)
    if math.isfinite(frame.frequency_hz):
        component = band_component(v, fs, frame.frequency_hz, relative_bandwidth)
        env = hilbert_envelope(component)
        final_amplitude = math.sqrt(2.0 * float(np.mean(component[final] ** 2)))
    else:                               # silent: no tone to follow
        env, final_amplitude = np.zeros_like(v), 0.0
    onset = math.nan
    growth, g_start, g_end = math.nan, math.nan, math.nan
    if squeal and final_amplitude > 0:
        onset = onset_time(t, env, final_amplitude, onset_fraction)
        growth, g_start, g_end = fit_growth_rate(
            t, env, float(np.max(env)), low_fraction=growth_fractions[0],
            high_fraction=growth_fractions[1], skip=3.0 / frame.frequency_hz)
    mean_force = None
    if friction_force is not None:
        force = _as_signal('friction_force', friction_force)
        if force.shape != v.shape:
            raise ValueError('friction_force must have the same length as velocity')
        mean_force = float(np.mean(force[final]))
    return RunVerdict(
        squeal=squeal, frequency_hz=frame.frequency_hz, level_db=frame.level_db,
        tone_level_db=frame.tone_level_db, prominence_db=frame.prominence_db, mode=mode,
        onset_time_s=_none_if_nan(onset), growth_rate_per_s=_none_if_nan(growth),
        growth_window_s=None if not math.isfinite(growth) else (g_start, g_end),
        final_amplitude=final_amplitude, peak_velocity=float(np.max(np.abs(v[final]))),
        mean_friction_force=mean_force, final_window_s=(float(t[final][0]), float(t[-1])))
