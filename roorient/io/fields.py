"""Cells, rows and the rules over groups of rows, for one row or a chunk of arrays.

Part of the one table reader (``roorient.io.table`` re-exports every name here).  The
same functions serve the careful row-by-row path and the fast numpy path: the blank
row (``data_fields``), the number (``parse_number``, ``within_magnitude``), unique ids
(``first_repeat``), a constant column (``first_change``) and positive values
(``first_not_positive``).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from typing import Any

import numpy as np

from roorient.io.source import line_problem

MAX_MAGNITUDE = 1e12  # larger values are taken as garbage (their squares would overflow sums)
DELIMITERS = (",", ";", "\t")


# -- fields ------------------------------------------------------------------------------

def detect_delimiter(header: str) -> str:
    """``,`` ``;`` or tab: the one the header holds most of (``,`` when none)."""
    counts = {d: header.count(d) for d in DELIMITERS}
    best = max(counts, key=lambda d: counts[d])
    if counts[best] == 0:
        return ","
    return best


def split_fields(line: str, delim: str) -> list[str]:
    """The fields of a line, stripped; quoted fields may hold the delimiter."""
    if '"' in line:
        try:
            return [f.strip() for f in next(csv.reader([line], delimiter=delim))]
        except (csv.Error, StopIteration):
            pass  # not valid CSV quoting (e.g. a stray quote): split plainly
    return [f.strip() for f in line.split(delim)]


def data_fields(text: str, delim: str) -> list[str] | None:
    """The fields of a data row; None for a row that is no data: blank, a comment, or a
    row of bare delimiters (``,,,,`` from spreadsheets).  The one definition of a
    blank row, for every reader and for where the fast path cuts a file."""
    stripped = text.strip()
    if not stripped or stripped.startswith("#"):
        return None
    fields = split_fields(text, delim)
    if not any(fields):
        return None
    return fields


def bad_row_group(raw: bytes, i_group: int | None, delim: str, default: str) -> str | None:
    """The group id on a line that is no text (a NUL byte, too long: ``line_problem``), for
    the rule that a bad row belongs to the group named on it: the id cell when it can be
    read (no NUL or undecodable byte in it, wholly within the bytes read of an over-long
    line), ``default`` for a blank cell or a table without a group column, and None when
    the id itself cannot be read (the reader then fails the groups on both sides)."""
    if i_group is None:
        return default
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    fields = split_fields(text.rstrip("\r\n"), delim)
    whole = getattr(raw, "size", len(raw)) <= len(raw)  # an over-long line: its first bytes
    if i_group >= len(fields) - (0 if whole else 1):
        return None
    cell = fields[i_group]
    if "\x00" in cell:
        return None
    return cell or default


def has_data(lines: list[bytes], delim: str) -> bool:
    """Whether any of these raw lines is a data row (a line that is no text is none)."""
    for raw in lines:
        if line_problem(raw) is not None:
            continue
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")
        if data_fields(text.rstrip("\r\n"), delim) is not None:
            return True
    return False


def parse_number(cell: str, decimal_comma: bool) -> float:
    """A cell as a number (``ValueError`` when it is none); ``12,5`` with a decimal comma."""
    if decimal_comma and "," in cell:
        cell = cell.replace(",", ".")
    return float(cell)



def within_magnitude(value: Any) -> Any:
    """Finite and at most ``MAX_MAGNITUDE`` in magnitude (a number or an array of them)."""
    return abs(value) <= MAX_MAGNITUDE  # false for NaN and inf



# -- rules over groups of rows: offsets[i]:offsets[i + 1] are the rows of group i -------

def first_repeat(keys: Sequence[Any] | np.ndarray, offsets: np.ndarray) -> int | None:
    """The first row whose id appeared before in its group, or None if ids are unique.
    ``keys`` is an array of ids (a chunk of groups), or a list (one group, read row by
    row: then a set is quicker than sorting)."""
    if not isinstance(keys, np.ndarray):
        met: set[Any] = set()
        for i, k in enumerate(keys):
            if k in met:
                return i
            met.add(k)
        return None
    counts = np.diff(offsets)
    if keys.size == 0:
        return None
    if counts.size and np.all(counts == counts[0]):
        s = np.sort(keys.reshape(counts.size, int(counts[0])), axis=1)
        if not np.any(s[:, 1:] == s[:, :-1]):
            return None
    group = np.repeat(np.arange(counts.size), counts)
    order = np.lexsort((keys, group))  # stable: equal ids keep the order of their rows
    k, g = keys[order], group[order]
    dup = (k[1:] == k[:-1]) & (g[1:] == g[:-1])
    if not np.any(dup):
        return None
    return int(order[1:][dup].min())


def first_change(values: np.ndarray, offsets: np.ndarray) -> int | None:
    """The first row whose value differs from the first of its group, or None."""
    if values.size == 0:
        return None
    counts = np.diff(offsets)
    starts = offsets[:-1][counts > 0]
    changed = values != np.repeat(values[starts], counts[counts > 0])
    return int(np.argmax(changed)) if np.any(changed) else None


def first_not_positive(values: np.ndarray) -> int | None:
    """The first value that is not > 0, or None."""
    bad = ~(values > 0)
    return int(np.argmax(bad)) if np.any(bad) else None


