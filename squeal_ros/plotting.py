"""Pictures of a run: time histories (Figs 7-8 of Heckl & Abrahams), spectrogram, spectrum.

matplotlib is imported only when a plot is drawn, and only its object-oriented
API with the Agg canvas is used (no pyplot, no global backend switch), so this
module is safe to import in nodes and headless tests.
"""
from __future__ import annotations

import os
from typing import Any

import numpy as np

from . import analysis


def _min_max_decimate(t: np.ndarray, y: np.ndarray, max_points: int = 8000
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Every bucket of samples replaced by its min and max: what a dense line draws."""
    if y.size <= max_points:
        return t, y
    size = int(np.ceil(y.size / (max_points // 2)))
    count = y.size // size
    yb = y[:count * size].reshape(count, size)
    tb = t[:count * size].reshape(count, size)
    lo_first = np.argmin(yb, axis=1) < np.argmax(yb, axis=1)
    first = np.where(lo_first, yb.min(axis=1), yb.max(axis=1))
    second = np.where(lo_first, yb.max(axis=1), yb.min(axis=1))
    tt = np.repeat(tb.mean(axis=1), 2)
    yy = np.column_stack([first, second]).ravel()
    return tt, yy


def _time_axis(ax, t, velocity, friction_force, verdict) -> None:
    tv, vv = _min_max_decimate(t, velocity * 1e6)
    ax.plot(tv, vv, color='tab:blue', lw=0.6, label='velocity v')
    ax.set_xlabel('time t [s]')
    ax.set_ylabel('contact velocity v [µm/s]', color='tab:blue')
    ax.set_xlim(t[0], t[-1])
    if friction_force is not None:
        twin = ax.twinx()
        tf, ff = _min_max_decimate(t, np.asarray(friction_force, float))
        twin.plot(tf, ff, color='tab:red', lw=0.6, ls='--', alpha=0.8, label='friction force F')
        twin.set_ylabel('friction force F [N]', color='tab:red')
    if verdict is not None and verdict.onset_time_s is not None:
        ax.axvline(verdict.onset_time_s, color='k', lw=0.8, ls=':')
        ax.annotate(f' onset {verdict.onset_time_s * 1e3:.1f} ms', (verdict.onset_time_s, 1),
                    xycoords=('data', 'axes fraction'), va='top', fontsize=8)
    ax.set_title('Contact velocity (solid) and friction force (dashed)', fontsize=10)


def _zoom_axis(ax, t, velocity, friction_force, periods: float, frequency_hz: float) -> None:
    span = periods / frequency_hz if frequency_hz > 0 else 0.002
    keep = t >= t[-1] - span
    ax.plot(t[keep] * 1e3, velocity[keep] * 1e6, color='tab:blue', lw=1.0)
    ax.set_xlabel('time t [ms]')
    ax.set_ylabel('v [µm/s]', color='tab:blue')
    ax.set_xlim(t[keep][0] * 1e3, t[-1] * 1e3)
    if friction_force is not None:
        twin = ax.twinx()
        twin.plot(t[keep] * 1e3, np.asarray(friction_force, float)[keep], color='tab:red',
                  lw=1.0, ls='--')
        twin.set_ylabel('F [N]', color='tab:red')
    ax.set_title('Last cycles (limit cycle)', fontsize=10)


def _spectrogram_axis(fig, ax, t, velocity, fmax: float) -> None:
    duration = t[-1] - t[0]
    segment = float(np.clip(duration / 60, 5e-4, 0.01))
    f, ts, level = analysis.spectrogram(t, velocity, segment_duration=segment)
    keep = f <= fmax
    finite = level[keep][np.isfinite(level[keep])]
    top = float(np.max(finite)) if finite.size else 0.0
    mesh = ax.pcolormesh(ts, f[keep] / 1e3, level[keep], shading='auto', cmap='magma',
                         vmin=top - 80, vmax=top, rasterized=True)
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(0, fmax / 1e3)
    ax.set_xlabel('time t [s]')
    ax.set_ylabel('frequency [kHz]')
    ax.set_title(f'Spectrogram of v (Hann, {segment * 1e3:.2g} ms segments)', fontsize=10)
    fig.colorbar(mesh, ax=ax, pad=0.01, label='dB re (1e-9 m/s)²/Hz')


def _spectrum_axis(ax, t, velocity, modes, verdict, fmax: float) -> None:
    dt = analysis.sample_interval(t)
    n_final = max(64, min(int(round(0.1 / dt)), velocity.size // 2))
    segment = min(0.02, n_final * dt)
    f, psd = analysis.welch_psd(velocity[-n_final:], 1.0 / dt, segment_duration=segment)
    keep = (f > 0) & (f <= fmax)
    level = analysis.spectrum_level_db(psd[keep])
    ax.plot(f[keep] / 1e3, level, color='tab:blue', lw=0.9)
    finite = level[np.isfinite(level)]
    if finite.size:
        ax.set_ylim(float(np.max(finite)) - 100, float(np.max(finite)) + 12)
    ax.set_xlim(0, fmax / 1e3)
    ax.set_xlabel('frequency [kHz]')
    ax.set_ylabel('dB re (1e-9 m/s)²/Hz')
    ax.set_title(f'Spectrum of the last {n_final * dt * 1e3:.0f} ms (Welch, Hann, '
                 f'{segment * 1e3:.0f} ms segments)', fontsize=10)
    if modes is not None:
        for fm, label in zip(np.asarray(modes.frequency_hz, float), modes.labels):
            if fm <= fmax:
                ax.axvline(fm / 1e3, color='0.5', lw=0.8, ls='--')
                ax.annotate(f'({label[0]},{label[1]})', (fm / 1e3, 0.02),
                            xycoords=('data', 'axes fraction'), rotation=90, fontsize=8,
                            ha='right', va='bottom', color='0.3')
    if verdict is not None and np.isfinite(verdict.frequency_hz):
        y = analysis.spectrum_level_db(np.interp(verdict.frequency_hz, f, psd))
        text = f'{verdict.frequency_hz:.1f} Hz'
        if verdict.mode is not None:
            text += f', mode {verdict.mode}'
        text += f'\n{verdict.level_db:.1f} dB re 1e-9 m/s'
        ax.plot([verdict.frequency_hz / 1e3], [y], marker='v', color='tab:red', ms=8)
        ax.annotate(text, (verdict.frequency_hz / 1e3, y), xytext=(8, -4),
                    textcoords='offset points', fontsize=8, color='tab:red', va='top')


def plot_run(path: str | os.PathLike, t: Any, velocity: Any, friction_force: Any = None,
             modes: Any = None, verdict: Any = None, *, fmax: float = 20000.0,
             title: str | None = None, dpi: int = 120) -> str:
    """Draw a run to a PNG: time histories, spectrogram and final spectrum.

    Panels, top to bottom: contact velocity [µm/s] and friction force [N]
    (twin axis) against time, as in Figs 7-8 of Heckl & Abrahams (2000), with a
    zoom on the last few cycles; a spectrogram of the velocity up to ``fmax``
    [dB re (1e-9 m/s)²/Hz]; the Welch spectrum of the final window with the
    disc modes (m, n) marked and the detected peak (from ``verdict``).

    Parameters
    ----------
    path : str or path-like
        Output PNG file.
    t, velocity : array_like
        Uniform sample times [s] and contact velocity [m/s].
    friction_force : array_like, optional
        Friction force at the contact [N].
    modes : optional
        Object with ``frequency_hz`` and ``labels`` (a ModalSet) to mark.
    verdict : RunVerdict, optional
        From :func:`squeal_ros.analysis.analyze_run`; computed when None.
    fmax : float
        Top frequency of the spectrogram and spectrum [Hz] (clipped to fs/2).
    title : str, optional
        Figure title.
    dpi : int
        Resolution.

    Returns
    -------
    str
        The path written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = np.asarray(t, dtype=float)
    velocity = np.asarray(velocity, dtype=float)
    if t.shape != velocity.shape or t.ndim != 1 or t.size < 64:
        raise ValueError('t and velocity must be 1-D arrays of equal length (>= 64 samples)')
    if friction_force is not None and np.shape(friction_force) != t.shape:
        raise ValueError('friction_force must have the same length as t')
    dt = analysis.sample_interval(t)
    fmax = min(analysis._positive('fmax', fmax), 0.5 / dt)
    if verdict is None:
        verdict = analysis.analyze_run(t, velocity, friction_force, modes)

    fig = Figure(figsize=(11, 11), dpi=dpi, layout='constrained')
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3, 3)
    _time_axis(fig.add_subplot(grid[0, :2]), t, velocity, friction_force, verdict)
    _zoom_axis(fig.add_subplot(grid[0, 2]), t, velocity, friction_force, 4,
               verdict.frequency_hz)
    _spectrogram_axis(fig, fig.add_subplot(grid[1, :]), t, velocity, fmax)
    _spectrum_axis(fig.add_subplot(grid[2, :]), t, velocity, modes, verdict, fmax)
    if title is None:
        state = 'squeal' if verdict.squeal else 'no squeal'
        title = (f'{state}: {verdict.frequency_hz:.1f} Hz, mode {verdict.mode}, '
                 f'{verdict.level_db:.1f} dB re 1e-9 m/s, peak v '
                 f'{verdict.peak_velocity * 1e6:.1f} µm/s')
    fig.suptitle(title, fontsize=11)
    fig.savefig(os.fspath(path), dpi=dpi)
    return os.fspath(path)
