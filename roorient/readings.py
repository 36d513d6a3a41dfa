"""Repeated readings: rows of one model with the same point id (and the same x, y, z).

The table reader (``roorient.io.table.repeat_error``) accepts a point id that appears
again in a model when its x, y, z are those of its first row: the operator read the
parallax at that place again (the paper's case A stacks several readings at one
place).  Each reading is a separate observation of eq. (1), with its own residual,
redundancy number and test value.

A reading is named by its point id and its number among the readings of that id, in
file order: ``reading`` 1, 2, ... (only ids read more than once get a number; the
record then has ``"reading": k`` beside ``"point"``, the table prints ``3 #2``).  The
numbers count the observations of the record: a reading removed by ``--snoop`` or
rejected by ``--robust`` is named in that log by its file line, and the readings that
stay are numbered among themselves.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def reading_numbers(points: Sequence[Any]) -> list[int]:
    """For each row: 0 for an id read once, else its reading number (1, 2, ...)."""
    count: dict[Any, int] = {}
    for p in points:
        count[p] = count.get(p, 0) + 1
    if len(count) == len(points):
        return [0] * len(points)
    seen: dict[Any, int] = {}
    out = []
    for p in points:
        if count[p] == 1:
            out.append(0)
        else:
            seen[p] = seen.get(p, 0) + 1
            out.append(seen[p])
    return out


def rows_with_repeats(points: np.ndarray) -> np.ndarray:
    """The rows (models) of an (M, N) id array in which some id appears twice."""
    if points.ndim != 2 or points.shape[1] < 2:
        return np.zeros(points.shape[0] if points.ndim else 0, dtype=bool)
    s = np.sort(points, axis=1)
    return np.asarray(np.any(s[:, 1:] == s[:, :-1], axis=1))


def label(point: str, reading: int) -> str:
    """How a report names a reading: ``3`` (read once) or ``3 #2`` (its second reading)."""
    return f"{point} #{reading}" if reading else point


def labels(points: Sequence[str]) -> list[str]:
    """``label`` of every row: the point ids, with the reading number of repeated ones."""
    return [label(p, k) for p, k in zip(points, reading_numbers(points))]
