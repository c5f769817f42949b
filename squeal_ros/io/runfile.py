"""Run files of ``squeal simulate --out``: HDF5, written chunk by chunk, read in bounded memory.

Why HDF5 (via h5py): it is the format a scientist can open anywhere without this
package - h5py/pandas in Python, ``h5read`` in MATLAB, HDF5.jl in Julia, hdf5r in R,
HDFView - and its chunked, resizable datasets let the run grow on disk one block at
a time while any stretch of it can be read back without loading the rest.  The
file is opened in SWMR mode (single writer, multiple readers) and flushed after
every block, so even a writer killed with SIGKILL leaves a file that
``h5py.File(path, 'r', swmr=True)`` (and :func:`open_run`) reads up to the last
flushed block.  Ctrl-C and ``divergence_policy: stop`` close it cleanly.

Layout (format ``squeal_ros.run``, version 1)::

    /velocity            float64 [n]      contact velocity v(t_k) [m/s] (eq 4.6)
    /friction_force      float64 [n]      F(v_k) + u_k at the contact [N]
    /observer_velocity   float64 [P, n]   velocity at the observer points [m/s] (P > 0 only)
    /feedback_force      float64 [n]      built-in feedback force [N] (feedback on only)
    /time                float64 [n]      t_k [s] (only with store_time)
    /divergences         int64 [d]        sample index k of each divergence
    /modes/{m,n,frequency_hz,loss_factor} the modal table of the run
    attributes: format, format_version, t0 [s], time_step Δt [s], samples,
        requested_samples, params_json, status ('running', 'complete', 'stopped',
        'interrupted'), divergence_count, first_divergence_s, verdict_json

The time axis is t_k = t0 + k Δt; it is stored as a column only on request.
v and F take 16 bytes per sample.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any
from collections.abc import Iterator

import numpy as np

from ..model.chunks import CHUNK

FORMAT = 'squeal_ros.run'
FORMAT_VERSION = 1
BYTES_PER_SAMPLE = 16       # v and F, float64


def chunk_length(samples: int) -> int:
    """Samples per HDF5 chunk for a run of ``samples``: near :data:`CHUNK`, and dividing
    the run into q chunks that hold it to within q - 1 samples.

    HDF5 stores a partly filled last chunk whole; with a fixed 64 k-sample chunk a 30 s
    run at Δt = 6 µs paid 0.15 B per sample for it.
    """
    n = max(1, int(samples))
    q = max(1, round(n / CHUNK))
    return -(-n // q)


def _h5py():
    import h5py
    return h5py


class RunWriter:
    """Append the blocks of a run to an HDF5 run file as they are simulated.

    Parameters
    ----------
    path : output file (.h5); replaced if it exists.
    model : the :class:`~squeal_ros.model.Model` of the run (Δt, params, modes).
    requested_samples : samples the run is meant to have.
    t0 : time of sample 0 [s].
    store_time : also store the float64 time column (8 more bytes per sample).
    """

    def __init__(self, path: str | os.PathLike, model: Any, requested_samples: int,
                 t0: float = 0.0, store_time: bool = False):
        h5py = _h5py()
        self.path = Path(path)
        self.samples = 0
        self._dt = float(model.time_step)
        self._t0 = float(t0)
        self._divergences = 0
        self._first_div: float | None = None
        f = h5py.File(self.path, 'w', libver=('v110', 'latest'))
        self._f = f
        f.attrs.update({'format': FORMAT, 'format_version': FORMAT_VERSION,
                        't0': self._t0, 'time_step': self._dt, 'samples': 0,
                        'requested_samples': int(requested_samples),
                        'params_json': json.dumps(model.params, default=_jsonable),
                        'status': 'running', 'divergence_count': 0,
                        'first_divergence_s': np.nan, 'verdict_json': '',
                        'time_axis': 't = t0 + k * time_step, k = 0 .. samples-1'})
        modes = f.create_group('modes')
        for key in ('m', 'n', 'frequency_hz', 'loss_factor'):
            modes.create_dataset(key, data=np.asarray(getattr(model.modes, key)))

        chunk = chunk_length(requested_samples)

        def column(name, unit, rows=None, dtype='f8'):
            shape, maxshape, chunks = (0,), (None,), (chunk,)
            if rows is not None:
                shape, maxshape, chunks = (rows, 0), (rows, None), (rows, chunk)
            ds = f.create_dataset(name, shape, maxshape=maxshape, chunks=chunks, dtype=dtype)
            ds.attrs['unit'] = unit
            return ds

        self._v = column('velocity', 'm/s')
        self._F = column('friction_force', 'N')
        P = len(model.modes.observers)
        self._obs = column('observer_velocity', 'm/s', rows=P) if P else None
        self._w = column('feedback_force', 'N') if model.feedback is not None else None
        self._t = column('time', 's') if store_time else None
        self._div = f.create_dataset('divergences', (0,), maxshape=(None,), chunks=(1024,),
                                     dtype='i8')
        self._columns = [ds for ds in (self._v, self._F, self._obs, self._w, self._t, self._div)
                         if ds is not None]
        f.swmr_mode = True      # from here on a reader (or a crash) sees a consistent file

    def append(self, block: Any) -> None:
        """Write one :class:`~squeal_ros.model.Block` (and its divergences) and flush."""
        n = len(block.velocity)
        k0, k1 = self.samples, self.samples + n
        if n:
            for ds, data in ((self._v, block.velocity), (self._F, block.friction_force),
                             (self._w, block.feedback_force)):
                if ds is not None:
                    ds.resize((k1,))
                    ds[k0:k1] = data
            if self._obs is not None:
                self._obs.resize((self._obs.shape[0], k1))
                self._obs[:, k0:k1] = block.observer_velocity
            if self._t is not None:
                self._t.resize((k1,))
                self._t[k0:k1] = self._t0 + self._dt * np.arange(k0, k1)
        if block.divergences:
            d0 = self._div.shape[0]
            self._div.resize((d0 + len(block.divergences),))
            self._div[d0:] = np.asarray(block.divergences, dtype=np.int64)
            if self._first_div is None:
                self._first_div = self._t0 + block.divergences[0] * self._dt
            self._divergences += len(block.divergences)
        self.samples = k1
        for ds in self._columns:
            ds.flush()

    def close(self, status: str = 'complete', verdict: dict | None = None) -> None:
        """Close the file and record how the run ended (and its verdict)."""
        if self._f is None:
            return
        self._f.close()          # leaves SWMR mode; attributes are written plain below
        self._f = None
        with _h5py().File(self.path, 'r+') as f:
            f.attrs['samples'] = self.samples
            f.attrs['status'] = status
            f.attrs['divergence_count'] = self._divergences
            f.attrs['first_divergence_s'] = (np.nan if self._first_div is None
                                             else self._first_div)
            if verdict is not None:
                f.attrs['verdict_json'] = json.dumps(verdict, default=_jsonable)


def _jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, np.ndarray)):
        return list(value)
    raise TypeError(type(value))


class RunFile:
    """A run file opened for reading (:func:`open_run`); nothing is loaded until asked.

    Attributes
    ----------
    time_step, t0 : Δt and the time of sample 0 [s].
    samples : samples in the file (what was simulated, also after Ctrl-C or a crash).
    status : 'complete', 'stopped' (divergence_policy: stop), 'interrupted' (Ctrl-C),
        'failed' (an error ended the run), or 'running' (the writer died before closing
        the file).
    divergences : sample indices k of the divergences (an int array).
    params : the parameter dict of the run.
    modes : object with m, n, frequency_hz, loss_factor and labels.
    velocity, friction_force : the h5py datasets (slice them: ``run.velocity[k0:k1]``).
    """

    def __init__(self, path: str | os.PathLike):
        h5py = _h5py()
        self.path = Path(path)
        if not self.path.exists():
            raise ValueError(f'{self.path}: no such file or directory')
        try:
            self._f = h5py.File(self.path, 'r')
        except OSError as err:
            if 'already open for write' not in str(err):
                raise ValueError(f'{self.path}: not a readable HDF5 run file ({err})') from None
            # the writer was killed before it closed the file: SWMR readers still see
            # everything up to its last flush
            self._f = h5py.File(self.path, 'r', swmr=True)
        f = self._f
        if f.attrs.get('format') != FORMAT:
            f.close()
            raise ValueError(f'{self.path}: not a squeal_ros run file (no format attribute '
                             f'{FORMAT!r}); allowed: a file written by squeal simulate --out')
        self.time_step = float(f.attrs['time_step'])
        self.t0 = float(f.attrs['t0'])
        self.velocity = f['velocity']
        self.friction_force = f['friction_force']
        self.status = str(f.attrs['status'])
        # after a crash the attributes are from the start; the datasets are the truth
        self.samples = int(min(self.velocity.shape[0], self.friction_force.shape[0]))
        self.divergences = np.asarray(f['divergences'][:], dtype=np.int64)
        self.params = json.loads(f.attrs['params_json'])
        g = f['modes']
        from .recording import _Modes
        self.modes = _Modes(g['frequency_hz'][:], g['m'][:], g['n'][:])
        self.modes.loss_factor = g['loss_factor'][:]
        text = f.attrs.get('verdict_json', '')
        self.verdict = json.loads(text) if text else None

    @property
    def duration(self) -> float:
        """Simulated time in the file, samples · Δt [s]."""
        return self.samples * self.time_step

    def time(self, k0: int = 0, k1: int | None = None) -> np.ndarray:
        """t_k = t0 + k Δt for k in [k0, k1) [s]."""
        k1 = self.samples if k1 is None else k1
        return self.t0 + self.time_step * np.arange(k0, k1)

    def iter_chunks(self, size: int = 1 << 20) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
        """(k0, velocity, friction_force) of consecutive stretches of ``size`` samples."""
        for k0 in range(0, self.samples, size):
            k1 = min(self.samples, k0 + size)
            yield k0, self.velocity[k0:k1], self.friction_force[k0:k1]

    def close(self) -> None:
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open_run(path: str | os.PathLike) -> RunFile:
    """Open a run file of ``squeal simulate --out`` for reading (use it in ``with``).

    Example::

        from squeal_ros.io.runfile import open_run
        with open_run('run.h5') as run:
            v = run.velocity[-16667:]              # the last 0.1 s [m/s]
            t = run.time(run.samples - 16667)      # its times [s]
    """
    return RunFile(path)
