"""One clean chunk of a parallax file parsed with numpy, part of the table reader's fast path.

``parse_clean`` reads a chunk of whole models into a ``ParsedBlock``, or returns None
when the chunk holds anything it does not decide itself; ``roorient.io.fast`` then
hands that chunk to the careful reader.  The rules are the table reader's
(``roorient.io.table``): the magnitude of a number, unique point ids, a constant base,
positive sigma/weight and models seen before are checked by the same functions.

A chunk is clean when it is ASCII, holds no quote, ``#``, blank line, space or control
character other than the newline, every row has exactly the header's number of commas,
the ids are short (<= ``MAX_ID`` bytes) and non-empty, and every number parses.
"""

from __future__ import annotations

import io as _stdio
from dataclasses import dataclass

import numpy as np

from roorient.io import table
from roorient.io.blocks import MAX_ID, ParsedBlock, fixed_width
from roorient.io.kinds import PARALLAX
from roorient.io.seen import SeenIds

_FORBIDDEN = (b'"', b"#", b" ")
_PAD = 64  # padding bytes after a chunk, for the id windows (ids up to 63 bytes)
_POSITIVE = tuple(c.name for c in PARALLAX.columns if c.positive is not None)
_CONSTANT = tuple(c.name for c in PARALLAX.columns if c.constant)


@dataclass
class FastHeader:
    """What the fast path needs to know of the header and the metadata."""

    ncols: int
    i_model: int
    i_point: int | None
    numeric: list[tuple[str, int]]
    default_name: str
    base: float | None
    height: float | None
    unit: str
    meta: dict[str, str]
    shifts: dict[str, int]  # the header's unit conversions (``Header.shifts``)


def parse_clean(chunk: bytes, line0: int, lay: FastHeader, seen: SeenIds,
                label: str) -> ParsedBlock | None:
    """The models of a clean chunk (first row: line ``line0``), or None when the careful
    reader must read it.  The models' ids are added to ``seen``."""
    if not chunk.endswith(b"\n") or chunk.startswith(b"\n"):
        return None
    if not chunk.isascii() or any(c in chunk for c in _FORBIDDEN):
        return None
    size = len(chunk)
    a = np.frombuffer(chunk + bytes(_PAD), dtype=np.uint8)
    nl = np.flatnonzero(a[:size] == 10)
    nrows = nl.size
    if np.count_nonzero(a[:size] < 32) != nrows:
        return None  # a control character other than the newline (the careful reader
        # strips some of them from fields)
    lengths = np.diff(nl, prepend=-1)
    if np.any(lengths == 1) or int(lengths.max()) > table.MAX_LINE:
        return None  # a blank line, or a line too long
    starts = np.empty_like(nl)
    starts[0] = 0
    starts[1:] = nl[:-1] + 1
    cols = [c for _, c in lay.numeric]
    pkeys: np.ndarray | None = None
    if lay.i_model == 0 and lay.i_point in (None, 1) and max(cols) == lay.ncols - 1:
        # every row has >= ncols fields (loadtxt reads the last column below), so the
        # total number of commas shows that every row has exactly ncols
        if chunk.count(b",") != nrows * (lay.ncols - 1):
            return None
        got = _word(a, starts)
        if got is None:
            return None
        ids, id_len = got
        pspan = None
        if lay.i_point == 1:
            p0 = starts + id_len + 1
            got = _word(a, p0)
            if got is None:
                return None
            pspan = (p0, p0 + got[1])
            pkeys = got[0]
        id_span = (starts, starts + id_len)
    else:
        flat = np.flatnonzero((a[:size] == 44) | (a[:size] == 10))
        if flat.size != nrows * lay.ncols:
            return None
        sep = flat.reshape(-1, lay.ncols)
        if not np.array_equal(sep[:, -1], nl):
            return None
        fstart = np.empty_like(sep)
        fstart[:, 0] = starts
        fstart[:, 1:] = sep[:, :-1] + 1
        id_span = (fstart[:, lay.i_model], sep[:, lay.i_model])
        ids_s = fixed_width(a, *id_span, limit=MAX_ID)
        if ids_s is None:
            return None
        ids = ids_s
        pspan = None
        if lay.i_point is not None:
            pspan = (fstart[:, lay.i_point], sep[:, lay.i_point])
            pkeys = fixed_width(a, *pspan, limit=MAX_ID)
            if pkeys is None:
                return None
    bound = np.flatnonzero(ids[1:] != ids[:-1]) + 1
    offsets = np.concatenate(([0], bound, [nrows]))
    first = offsets[:-1]
    s0, e0 = id_span[0][first].tolist(), id_span[1][first].tolist()
    names = [chunk[s:e].decode("ascii") for s, e in zip(s0, e0)]
    if len(set(names)) != len(names) or seen.any_of(ids[first]):
        return None  # a model appears again: the careful reader says where
    if pkeys is not None and table.first_repeat(pkeys, offsets) is not None:
        return None
    try:
        values = np.loadtxt(_stdio.BytesIO(chunk), delimiter=",", usecols=cols,
                            comments=None, quotechar=None, dtype=float, ndmin=2)
    except ValueError:
        return None
    if values.shape != (nrows, len(cols)):
        return None
    if not np.all(table.within_magnitude(values)):
        return None
    col = {c: np.ascontiguousarray(values[:, k]) for k, (c, _) in enumerate(lay.numeric)}
    if lay.shifts:
        table.apply_shifts(col, lay.shifts)  # as the careful path's check_group does
    for key in _POSITIVE:
        if key in col and table.first_not_positive(col[key]) is not None:
            return None
    for key in _CONSTANT:
        if key in col and table.first_change(col[key], offsets) is not None:
            return None
    base = col["base"][first].copy() if "base" in col else None
    seen.add_many(ids[first], line0 + first)
    return ParsedBlock(
        source=label, names=names, offsets=offsets, line0=line0,
        x=col["x"], y=col["y"], z=col.get("z"), py=col["py"],
        sigma=col.get("sigma"), weight=col.get("weight"),
        base=base, base_meta=lay.base, height=lay.height, unit=lay.unit,
        chunk=chunk if pspan is not None else b"",
        point_span=pspan, meta=lay.meta,
    )


def _word(a: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The field at ``start`` (ending at the next comma) as a comparable key, and its length.

    Keys are uint64 for fields of up to 7 bytes, else fixed-width bytes of up to
    ``_PAD - 1``.  None when a field is empty, longer, or ends at a newline.
    ``a`` must have ``_PAD`` padding bytes at its end.
    """
    from numpy.lib.stride_tricks import as_strided

    # the usual case: every field of this column has the length of the first one
    first = int(start[0])
    n0 = int(np.argmax(a[first:first + _PAD] == 44))
    if 0 < n0 < _PAD and a[first + n0] == 44:
        window = as_strided(a, shape=(a.size - n0, n0 + 1), strides=(1, 1),
                            writeable=False)[start]
        if np.all(window[:, n0] == 44) and not np.any(window[:, :n0] < 48):
            # bytes below '0' include ',' and '\n' (and no field holds them here); ids
            # made of other characters take the general path below
            keys = np.ascontiguousarray(window[:, :n0]).view(f"S{n0}").ravel()
            return keys, np.full(start.size, n0)

    for width in (8, 16, 32, _PAD):
        window = as_strided(a, shape=(a.size - width + 1, width), strides=(1, 1),
                            writeable=False)[start]
        is_comma = window == 44
        length = np.argmax(is_comma, axis=1)
        if np.all(is_comma[np.arange(length.size), length]):
            break
    else:
        return None  # no comma within _PAD bytes
    if np.any(length == 0):
        return None  # an empty field
    outside = np.arange(width) >= length[:, None]
    if np.any((window == 10) & ~outside):
        return None
    window = np.where(outside, np.uint8(0), window)
    if width == 8:
        return window.view("<u8").ravel(), length
    return np.ascontiguousarray(window).view(f"S{width}").ravel(), length
