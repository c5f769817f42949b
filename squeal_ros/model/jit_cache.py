"""``numba.njit(cache=True)`` with a cache that follows every source a kernel compiles.

numba reuses a cached compilation as long as the file that defines the jitted
function keeps its date and size; the compiled callees inlined into it (the
friction laws of :mod:`~squeal_ros.model.friction`, the implicit solvers of
:mod:`~squeal_ros.model.implicit`) are not checked.  An edit of ``friction.py``
alone would leave the kernels of :mod:`~squeal_ros.model.kernel` running the old
law from ``__pycache__``.  :func:`njit_cached` names each cache entry after a
digest of the sources it depends on, so that such an edit compiles anew.
"""
from __future__ import annotations

import hashlib
import types
from collections.abc import Callable, Iterable
from pathlib import Path

import numba


def source_digest(paths: Iterable[str | Path]) -> str:
    """Twelve hex digits of the SHA-1 of these files' bytes, in the order given."""
    h = hashlib.sha1()
    for path in paths:
        h.update(Path(path).read_bytes())
    return h.hexdigest()[:12]


def njit_cached(digest: str, **options) -> Callable[[Callable], Callable]:
    """A decorator: ``numba.njit(cache=True, **options)`` with the cache entry named
    after ``digest``.

    numba names a cache entry after the function's ``__qualname__``; a copy of the
    function (same code and globals) carries ``<qualname>_<digest>``, so the function
    itself keeps its name and a change of ``digest`` never meets an entry compiled
    before it.
    """
    def compile_cached(fn: Callable) -> Callable:
        copy = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__, fn.__defaults__,
                                  fn.__closure__)
        copy.__qualname__ = f'{fn.__qualname__}_{digest}'
        copy.__doc__, copy.__kwdefaults__ = fn.__doc__, fn.__kwdefaults__
        return numba.njit(cache=True, **options)(copy)
    return compile_cached
