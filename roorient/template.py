"""The %-template of the record encoder (``roorient.record``): one slot per
column of numbers that differs between the models of a stack, and the JSON of
model and point ids.  ``repr`` of a Python float is what ``json.dumps`` writes.

``spell(column)`` writes every float of a column as ``float.__repr__`` does (the
shortest text that reads back to the same float), non-finite values as null.
Long columns are formatted in bulk by orjson when it is installed (a dependency
of the package; the library works without it, with the same text), with repr's
spelling restored where the two spell a number differently (a string rewrite of
orjson's digits, not a second formatting).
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


#: columns at least this long are spelled by orjson (with repr's spelling restored)
BULK = 64
#: orjson and repr spell these magnitudes differently (repr: 2.5e-05, orjson: 0.000025)
_RESPELL = (1e-11, 1e-4)


def spell(arr: np.ndarray) -> list[str]:
    """Each float of a column as ``json.dumps`` (``float.__repr__``) writes it, non-finite
    values as null.

    Long columns are formatted in bulk by orjson (the shortest round-trip digits, as
    repr), and the few magnitudes it spells otherwise (1e-11 <= |x| < 1e-4, where repr
    writes an exponent) are rewritten to repr's spelling (``_repr_spelling``), so the
    text is repr's whatever the length of the column (property tests compare the two
    on random floats).
    """
    values = np.asarray(arr, dtype=float).ravel()
    if values.size < BULK:
        return [repr(v) if math.isfinite(v) else "null" for v in values.tolist()]
    try:
        import orjson
    except ImportError:  # pragma: no cover - orjson is a dependency; repr is the reference
        return [repr(v) if math.isfinite(v) else "null" for v in values.tolist()]
    out = orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].decode().split(",")
    with np.errstate(invalid="ignore"):
        size = np.abs(values)
        odd = np.flatnonzero((size >= _RESPELL[0]) & (size < _RESPELL[1]))
    if odd.size:
        for i, text in zip(odd.tolist(), _repr_spelling([out[i] for i in odd.tolist()])):
            out[i] = text
    return out


_EXPONENT = [f"e-{k:02d}" for k in range(13)]


def _repr_spelling(texts: list[str]) -> list[str]:
    """repr's text of floats with 1e-11 <= |x| < 1e-4 from orjson's text of them: the
    same shortest digits, written 0.000025 or 3e-7 by orjson and 2.5e-05 or 3e-07 by repr.
    A string rewrite (a third of the time of repr, which formats the float again)."""
    out = []
    for s in texts:
        if "e" in s:  # 3e-7 -> 3e-07; 1e-11 stays
            head, _, e = s.partition("e-")
            out.append(s if len(e) > 1 else head + "e-0" + e)
        else:  # [-]0.000ddd -> [-]d.dde-0k, k = the zeros after the point + 1
            digits = s.lstrip("-0.")
            neg = s[0] == "-"
            k = len(s) - len(digits) - 1 - neg
            mantissa = digits[0] + "." + digits[1:] if len(digits) > 1 else digits
            out.append(("-" + mantissa if neg else mantissa) + _EXPONENT[k])
    return out
