"""Named slots of packed float arrays: one tuple of names numbers the slots.

The numba kernels take a law's coefficients (and other fixed sets of numbers) as one
float array, which crosses into compiled code at the cost of one argument.  A slot
table names every entry: ``p[S.gamma]`` reads the slot called ``gamma``.  The table is
an instance of a namedtuple whose fields are the names and whose values are their
positions, so adding a name never means renumbering by hand, and numba freezes a
module-level table as a constant (the index folds at compile time: no cost per call).
"""
from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np


def slots(typename: str, names: tuple[str, ...]) -> Any:
    """The slot table of ``names``: a namedtuple instance with ``S.<name>`` = its index."""
    return namedtuple(typename, names)(*range(len(names)))


def pack(table: Any, values: dict[str, float], size: int | None = None) -> np.ndarray:
    """``values`` (one per name of ``table``) as a float64 array of length ``size``
    (default: the number of names), each at its named slot; unused slots are 0.

    Raises
    ------
    ValueError
        When a name of the table has no value or a value has no slot.
    """
    names = table._fields
    missing = [n for n in names if n not in values]
    unknown = [n for n in values if n not in names]
    if missing or unknown:
        raise ValueError(f'{type(table).__name__}: missing {missing}, unknown {unknown}; '
                         f'allowed: exactly {list(names)}')
    out = np.zeros(len(names) if size is None else size)
    for name in names:
        out[getattr(table, name)] = values[name]
    return out
