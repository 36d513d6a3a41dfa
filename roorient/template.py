"""The %-template of the record encoder (``roorient.record``): one slot per
column of numbers that differs between the models of a stack, and the JSON of
model and point ids.  ``repr`` of a Python float is what ``json.dumps`` writes.

``spell(column)`` writes every float of a column as the shortest text that reads
back to the same float, non-finite values as null.  Short columns are written by
``float.__repr__``; long ones are formatted in bulk by orjson when it is installed (a
dependency of the package; without it, repr).  The two spell the same digits, except
that for 1e-11 <= |x| < 1e-4 repr writes 2.5e-05 and 3e-07 where orjson writes
0.000025 and 3e-7: the same value for every JSON reader, and that text is kept
(docs/records.md, "Numbers").
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np


def _dumps(value: Any) -> str:
    return json.dumps(value, allow_nan=False, ensure_ascii=False, separators=(",", ":"))


def negated(column: list[str]) -> list[str]:
    """The JSON text of minus each number of a column written by ``spell`` (null stays
    null; no -0.0): the sign is taken off or put on, the digits are kept."""
    return [s[1:] if s[0] == "-" else (s if s == "0.0" or s == "null" else "-" + s)
            for s in column]


class Template:
    """A %-template with one slot per distinct column of values.

    A column whose values are all equal is written into the template once; a
    column equal to an earlier one (``like``) reuses that column's strings.
    """

    def __init__(self, g: int) -> None:
        self.g = g
        self.parts: list[str] = []
        self.columns: list[Any] = []  # per slot: list of strings (g,)
        self.slot_of_part: list[int] = []
        self.arrays: dict[int, np.ndarray] = {}
        self._text: list[str] = []

    def text(self, s: str) -> int:
        self._text.append(s.replace("%", "%%"))
        return -1

    def _flush(self) -> None:
        self.parts.append("".join(self._text))
        self._text = []

    def strings(self, col: Any) -> int:
        col = list(col)
        if col and col.count(col[0]) == len(col):
            self._text.append(str(col[0]).replace("%", "%%"))
            return -1
        return self._slot(col)

    def _slot(self, col: list[str]) -> int:
        self._flush()
        self.columns.append(col)
        self.slot_of_part.append(len(self.columns) - 1)
        return len(self.columns) - 1

    def number(self, arr: np.ndarray, like: int | None = None) -> int:
        """A column of floats; non-finite values are written as null."""
        if self.g == 1:  # a stack of one: every column is a constant
            v = float(arr[0])
            self._text.append(repr(v) if math.isfinite(v) else "null")
            return -1
        arr = np.asarray(arr, dtype=float)
        ok = np.isfinite(arr)
        if not ok.all():
            if not ok.any():
                self._text.append("null")
                return -1
            return self._slot(spell(arr))
        if like is not None and like >= 0 and like in self.arrays \
                and np.array_equal(self.arrays[like], arr):
            self._flush()
            self.slot_of_part.append(like)
            return like
        if arr.size and np.all(arr == arr[0]):
            self._text.append(repr(float(arr[0])))
            return -1
        slot = self._slot(spell(arr))
        self.arrays[slot] = arr
        return slot

    def negated(self, arr: np.ndarray, slot: int) -> int:
        """Minus a column written by ``number`` (its slot), from its strings: the
        column is formatted once."""
        if slot >= 0 and slot in self.arrays:
            return self._slot(negated(self.columns[slot]))
        return self.number(-np.asarray(arr, dtype=float) + 0.0)

    def render(self) -> list[str]:
        self._flush()
        head = self.parts[0]
        template = head + "".join("%s" + p for p in self.parts[1:])
        if not self.slot_of_part:
            return [template % ()] * self.g
        cols = [self.columns[s] for s in self.slot_of_part]
        return [template % row for row in zip(*cols)]


PLAIN = re.compile(r"[A-Za-z0-9_.:/+\-]*\Z")


def name_json(name: str) -> str:
    """JSON of a model id, quickly for the usual plain ids."""
    return f'"{name}"' if PLAIN.match(name) else _dumps(name)


def point_json(points: np.ndarray) -> np.ndarray:
    """JSON strings of point ids (an (M, N) array of str objects or bytes)."""
    g, n = points.shape
    flat = points.ravel()
    if points.dtype.kind == "S":
        uniq, inv = np.unique(flat, return_inverse=True)
        quoted = np.array([_dumps(u.decode("utf-8")) for u in uniq.tolist()], dtype=object)
        return quoted[inv].reshape(g, n)
    return np.array([_dumps(str(p)) for p in flat.tolist()], dtype=object).reshape(g, n)


#: columns at least this long are spelled by orjson
BULK = 64


def spell(arr: np.ndarray) -> list[str]:
    """Each float of a column as its shortest round-trip text (``float.__repr__``, or
    orjson's for a long column: the same value; module docstring), non-finite values as
    null."""
    values = np.asarray(arr, dtype=float).ravel()
    if values.size < BULK:
        return [repr(v) if math.isfinite(v) else "null" for v in values.tolist()]
    try:
        import orjson
    except ImportError:  # pragma: no cover - orjson is a dependency; repr is the reference
        return [repr(v) if math.isfinite(v) else "null" for v in values.tolist()]
    out: list[str] = orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].decode(
        ).split(",")
    return out
