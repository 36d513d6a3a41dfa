"""The one table reader: every CSV that roorient reads goes through here.

A file kind (``roorient.io.kinds``: parallax files, image pairs, layouts) declares its
columns as data, a ``Kind`` of ``Column`` specs; the table reader owns everything else.
This module is its interface (it re-exports the names of its parts) and reads groups:

* the lines (``Lines``, ``roorient.io.source``): BOMs (UTF-16 with one decoded), NUL bytes, the
  line-length limit applied while reading, the Latin-1 fallback with one warning;
* the preamble and the header (``read_preamble``, ``resolve_header``,
  ``roorient.io.header``): ``# key: value`` metadata, comments, aliases, case-insensitive,
  duplicates refused, unknown columns warned, the delimiter (``,`` ``;`` tab) and the
  decimal comma;
* the cells and rows (``roorient.io.fields``): quoted fields, blank rows (also rows of
  bare delimiters: ``data_fields``), numbers finite and of magnitude at most
  ``MAX_MAGNITUDE``;
* the groups (``read_groups``, ``check_group``, here): the rows of one model, the ids,
  a group id that appears again (``SeenIds``), the rules that span a group (unique point
  ids, or, for a kind with ``repeatable`` columns, the same place for every reading of
  one id: ``repeat_error``; a constant column, positive values);
* the messages, ``FILE:LINE[:COL]: found X; expected Y``.  Whole-file problems raise
  ``InputError``; a bad row fails only its group, and so does a line that is no text
  (a NUL byte, too long) after the first data row: the group named on it, or, where its
  id cannot be read, both groups beside it (``bad_row_group``).

The fast numpy path of big strip files (``roorient.io.fast``) uses the same rules: the
array functions (``within_magnitude``, ``first_repeat``, ``first_change``,
``first_not_positive``) serve a row, a group and a chunk of groups alike, and where it
cuts a file ``data_fields`` and ``line_problem`` decide what is a data row.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np

from roorient.errors import InputError
from roorient.io.fields import (  # noqa: F401  (the table reader's interface)
    DELIMITERS,
    MAX_MAGNITUDE,
    bad_row_group,
    data_fields,
    detect_delimiter,
    first_change,
    first_not_positive,
    first_repeat,
    has_data,
    parse_number,
    split_fields,
    within_magnitude,
)
from roorient.io.header import (  # noqa: F401  (the table reader's interface)
    META_RE,
    Column,
    Header,
    Kind,
    Preamble,
    apply_shifts,
    meta_float,
    read_preamble,
    resolve_header,
)
from roorient.io.seen import SeenIds
from roorient.io.source import (  # noqa: F401  (the table reader's interface)
    MAX_LINE,
    BadLine,
    Lines,
    line_problem,
    open_source,
    recode,
    split_lines,
    stream_lines,
)

# -- groups of rows ----------------------------------------------------------------------

class Group:
    """The rows of one group (a model, a pair, a layout), as read."""

    __slots__ = ("name", "first_line", "points", "rows", "lines", "texts", "error",
                 "error_line", "error_column")

    def __init__(self, name: str, first_line: int) -> None:
        self.name = name
        self.first_line = first_line
        self.points: list[str] = []
        self.rows: list[list[float]] = []
        self.lines: list[int] = []
        self.texts: dict[str, list[str]] = {}  # text columns (not the group, not the point)
        self.error: str | None = None
        self.error_line: int | None = None
        self.error_column: int | None = None

    def fail(self, message: str, line: int, column: int | None = None) -> None:
        """Keep the first failure of the group."""
        if self.error is None:
            self.error, self.error_line, self.error_column = message, line, column


def read_table(kind: Kind, source: str | Path | IO[bytes] | IO[str], name: str | None,
               warnings: list[str] | None, default_group: str
               ) -> tuple[Header, Preamble, list[Group], str]:
    """A whole file of ``kind`` (a path or a stream): its header, preamble, groups (rows
    without a group column are one group named ``default_group``) and label.  The reader's
    warnings go to ``warnings``; a stream it opened is closed."""
    stream, label, owned = open_source(source, name)
    sink = warnings if warnings is not None else []
    lines = Lines.of_stream(stream, str(label))
    try:
        it = iter(lines)
        pre = read_preamble(it)
        header = resolve_header(kind, pre, str(label), sink)
        header.require()
        groups = list(read_groups(header, it, default_group, any_order=header.kind.any_order))
        if header.kind.any_order:
            groups = gather(groups)
    finally:
        sink.extend(lines.warnings)
        if owned:
            stream.close()
    return header, pre, groups, str(label)


def gather(groups: list[Group]) -> list[Group]:
    """The blocks of each group id as one group, in the order of their first rows, the
    rows in file order (a kind whose rows may come in any order, ``Kind.any_order``).
    The merged group keeps the failure of its earliest line."""
    merged: dict[str, Group] = {}
    for g in groups:
        m = merged.get(g.name)
        if m is None:
            merged[g.name] = g
            continue
        m.points.extend(g.points)
        m.rows.extend(g.rows)
        m.lines.extend(g.lines)
        for tname, values in g.texts.items():
            m.texts.setdefault(tname, []).extend(values)
        if g.error is not None and (m.error is None or (g.error_line or 0) < (m.error_line or 0)):
            m.error, m.error_line, m.error_column = g.error, g.error_line, g.error_column
    return list(merged.values())


def appears_again(name: str, first_line: int) -> str:
    """The failure of a block of a group whose rows began earlier, after other groups."""
    return (f"model '{name}' appears again after other models (its first rows start at "
            f"line {first_line}); expected the rows of a model to be contiguous, so this "
            "block is not merged")


def read_groups(
    header: Header, lines: Iterator[tuple[int, str]], default_name: str,
    seen: SeenIds | None = None, *, any_order: bool = False,
) -> Iterator[Group]:
    """The groups of the data rows, in file order.  A group id that comes back after
    other groups starts a failed block (``appears_again``), unless ``any_order`` (the
    block is then a block like any other, for ``gather``).  ``seen`` (a ``SeenIds``)
    keeps where each group began, across calls; raises ``InputError`` when the file has
    no data row at all."""
    seen = seen if seen is not None else SeenIds()
    i_group = header.col(header.kind.group)
    i_point = header.col(header.kind.point)
    delim, ncols = header.delim, header.ncols
    texts = [(c.name, header.index[c.name]) for c in header.kind.columns
             if not c.numeric and c.read and c.name in header.index
             and c.name not in (header.kind.group, header.kind.point)]
    what = header.kind.group or "group"
    current: Group | None = None

    def start(name: str, number: int) -> Group:
        g = Group(name, number)
        before = None if any_order else seen.get(name)
        if before is not None:
            g.fail(appears_again(name, before), number)
        else:
            seen.add(name, number)
        return g

    for number, text in lines:
        if isinstance(text, BadLine):  # a NUL byte or an over-long line
            if current is None and not seen.started:  # before any data: no text file
                raise InputError(text.message, source=header.label, line=number)
            name = bad_row_group(text.raw, i_group, delim, default_name)
            if name is None:  # the id is unreadable: the groups before and after fail
                if current is not None:
                    current.fail(f"{text.message}; the {what} id on this line cannot be "
                                 f"read, so the {what}s before and after it fail", number)
                seen.pending = (f"line {number}, before this {what}'s first row: "
                                f"{text.message}; its {what} id cannot be read, so the "
                                f"{what}s before and after it fail", number)
                continue
            if current is None or name != current.name:  # the first row of a group
                if current is not None:
                    yield current
                current = start(name, number)
            current.fail(text.message, number)  # the group named on the line
            seen.pending = None  # a group after an unreadable line: failed now
            continue
        fields = data_fields(text, delim)
        if fields is None:
            continue
        name = default_name
        if i_group is not None and i_group < len(fields) and fields[i_group] != "":
            name = fields[i_group]
        if current is None or name != current.name:
            if current is not None:
                yield current
            current = start(name, number)
            if seen.pending is not None:
                current.fail(*seen.pending)
        seen.pending = None  # the row after a bad line: its group is failed now
        if len(fields) != ncols:  # else count_error has nothing to say
            message = header.count_error(fields, text)
            if message is not None:
                current.fail(message, number)
                continue
        values = header.values(fields)
        if isinstance(values, tuple):
            current.fail(values[0], number, values[1])
            continue
        point = fields[i_point] if i_point is not None else ""
        if point == "":  # no point column, or a blank cell: the row number in the group
            point = str(len(current.rows) + 1)
        current.points.append(point)
        for tname, tcol in texts:
            current.texts.setdefault(tname, []).append(fields[tcol].strip())
        current.rows.append(values)
        current.lines.append(number)
    if current is None:
        raise InputError(
            f"the file has a header but no data rows; expected {header.kind.rows} below it",
            source=header.label, line=header.line,
        )
    yield current


def repeat_error(header: Header, g: Group, cols: dict[str, np.ndarray],
                 label: str) -> tuple[str, int] | None:
    """The failure of the first point id that appears again in ``g``, with its line, or
    None when every repeat is a repeated reading: the kind's ``repeatable`` columns (the
    place of the point: x, y, z of a parallax file) hold the same values as in the
    id's first row.  The message names both lines."""
    place = [c for c in header.kind.repeatable if c in cols]
    first: dict[str, int] = {}
    where = f" in {label}" if label else ""
    for i, point in enumerate(g.points):
        j = first.setdefault(point, i)
        if j == i:
            continue
        if place and all(cols[c][i] == cols[c][j] for c in place):
            continue  # a repeated reading of the point at line g.lines[j]
        lines = f"lines {g.lines[j]} and {g.lines[i]}"
        if not place:
            return (f"point '{point}' appears twice{where} ({lines}); expected unique "
                    "point ids"), g.lines[i]
        names = ", ".join(place)

        def at(k: int) -> str:
            return ", ".join(repr(float(cols[c][k])) for c in place)

        return (f"point '{point}' appears twice{where} with different coordinates "
                f"(line {g.lines[j]}: {names} = {at(j)}; line {g.lines[i]}: {at(i)}); "
                f"expected the same {names} for a repeated reading, or another point "
                "id"), g.lines[i]
    return None


@dataclass
class Checked:
    """A group's columns as arrays, with its first failure (row or group rule)."""

    columns: dict[str, np.ndarray]
    error: str | None
    error_line: int | None
    error_column: int | None = None


def check_group(header: Header, g: Group, where: Callable[[str], str]) -> Checked:
    """The group's arrays and the rules over a group, after the row failures: unique
    point ids, constant columns, positive columns.  ``where(name)`` words the group
    in a message ("model 'M02'", or "" for a file of one group)."""
    names = [c for c, _ in header.numeric]
    n = len(g.rows)
    data = np.array(g.rows, dtype=float).reshape(n, len(names)) if n else np.empty((0, len(names)))
    cols = {c: data[:, i] for i, c in enumerate(names)}
    apply_shifts(cols, header.shifts)  # ``py [µm]`` in a file in mm
    out = Checked(cols, g.error, g.error_line, g.error_column)
    if out.error is not None:
        return out
    offsets = np.array([0, n])
    kind = header.kind
    label = where(g.name)
    if kind.point is not None and kind.point in header.index and n:
        if first_repeat(g.points, offsets) is not None:
            message = repeat_error(header, g, cols, label)
            if message is not None:
                out.error, out.error_line = message
                return out
    for c in kind.columns:
        if c.constant and c.name in cols:
            i = first_change(cols[c.name], offsets)
            if i is not None:
                out.error = (f"column '{c.name}' changes within {label or 'the file'}; "
                             f"expected one {c.name}{' per model' if kind.group else ''}")
                out.error_line = g.lines[i]
                return out
    for c in kind.columns:
        if c.positive is not None and c.name in cols:
            i = first_not_positive(cols[c.name])
            if i is not None:
                out.error = f"{c.name} is {cols[c.name][i]:g}; {c.positive}"
                out.error_line = g.lines[i]
                return out
    return out

