"""The column specs of a file kind, the preamble and the header of a table.

Part of the one table reader (``roorient.io.table`` re-exports every name here).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from roorient.errors import InputError, shown
from roorient.io.fields import (
    DELIMITERS,
    MAX_MAGNITUDE,
    detect_delimiter,
    parse_number,
    split_fields,
    within_magnitude,
)

#: how much of the first line of a file with none of the kind's columns an error shows
NOT_CSV_ECHO = 8
META_RE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*[:=]\s*(.*?)\s*$")


# -- the column specs ------------------------------------------------------------------

@dataclass(frozen=True)
class Column:
    """One column of a file kind: its canonical name, aliases and checks."""

    name: str
    aliases: tuple[str, ...] = ()
    numeric: bool = True
    required: bool = False
    positive: str | None = None  # values must be > 0; what the message expects
    constant: bool = False  # one value per group (the base of a model)
    read: bool = True  # False: a known column that this kind skips without a warning
    length: bool = True  # a numeric column in the file's length unit (``x [mm]``)
    #: a measured quantity (py, a std) whose header may name another length unit than the
    #: file's (``py [µm]`` in a file in mm): converted; the coordinates must match
    convert: bool = False
    #: an empty cell reads as NaN, for the kind's reader to judge (a horizontal control
    #: point's Z)
    blank: bool = False


@dataclass(frozen=True)
class Kind:
    """A file kind: its columns, and the words its messages use."""

    name: str
    columns: tuple[Column, ...]
    example: str  # a header, for "expected a header row such as ..."
    expected: str  # what a header must hold, for "header has no column ..."
    rows: str  # what the data rows are, for "header but no data rows"
    group: str | None = None  # the column naming the group of a row (a model id)
    point: str | None = None  # the column of point ids
    exclusive: tuple[str, ...] = ()  # at most one of these columns
    #: the columns that place a point: rows with the same point id and the same values
    #: here are repeated readings of one point (kept as separate observations); empty:
    #: point ids must be unique
    repeatable: tuple[str, ...] = ()
    #: the rows of a group may come in any order (the long form: rows by point, ``L,G00``
    #: ``R,G00`` ``L,G01`` ...): the rows of one group id are gathered wherever they are,
    #: in file order (``roorient.io.table.gather``); else they must be contiguous
    any_order: bool = False

    @cached_property
    def aliases(self) -> dict[str, str]:
        """Alias (lower case, ``_`` for spaces) -> canonical name."""
        out: dict[str, str] = {}
        for c in self.columns:
            for a in (c.name, *c.aliases):
                out[a] = c.name
        return out

    @cached_property
    def by_name(self) -> dict[str, Column]:
        return {c.name: c for c in self.columns}

    def canonical(self, raw: str) -> str | None:
        """The canonical name of a header cell, or None for an unknown column."""
        return self.aliases.get(raw.lower().replace(" ", "_"))



# -- the preamble ------------------------------------------------------------------------

@dataclass
class Preamble:
    """What comes before the data: metadata lines, the header and its delimiter."""

    meta: dict[str, str] = field(default_factory=dict)
    meta_lines: dict[str, int] = field(default_factory=dict)
    header: list[str] | None = None  # None: no header row in the file
    header_line: int = 0
    header_text: str = ""
    delim: str = ","
    last_line: int = 0  # the last line read (0: the file is empty)


def read_preamble(it: Iterator[tuple[int, str]]) -> Preamble:
    """Read ``# key: value`` metadata and comments up to and including the header row."""
    pre = Preamble()
    for number, text in it:
        pre.last_line = number
        stripped = text.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            m = META_RE.match(stripped)
            if m:
                pre.meta[m.group(1).lower()] = m.group(2)
                pre.meta_lines[m.group(1).lower()] = number
            continue
        pre.delim = detect_delimiter(stripped)
        pre.header = split_fields(stripped, pre.delim)
        pre.header_line = number
        pre.header_text = stripped
        break
    return pre


def meta_float(pre: Preamble, key: str, source: str) -> float | None:
    """The number of metadata line ``key`` (None when there is none); ``90,5`` is 90.5."""
    if key not in pre.meta:
        return None
    line = pre.meta_lines.get(key, 0)
    text = pre.meta[key]
    if text.count(",") == 1 and "." not in text:
        text = text.replace(",", ".")  # a decimal comma
    try:
        value = float(text)
    except ValueError:
        raise InputError(
            f"metadata '{key}' is {shown(pre.meta[key])}; expected a number", source=source,
            line=line
        ) from None
    if not math.isfinite(value):
        raise InputError(f"metadata '{key}' is {shown(pre.meta[key])}; expected a finite number",
                         source=source, line=line)
    return value



# -- the header --------------------------------------------------------------------------

@dataclass
class Header:
    """The header of a file, resolved against its kind."""

    kind: Kind
    names: list[str]  # as written
    index: dict[str, int]  # canonical name -> column
    line: int
    delim: str
    label: str
    #: columns whose header names another length unit than the file's: the power of
    #: ten that converts them (``py [µm]`` in a file in mm: -3), see ``apply_shifts``
    shifts: dict[str, int] = field(default_factory=dict)

    @property
    def ncols(self) -> int:
        return len(self.names)

    @cached_property
    def numeric(self) -> list[tuple[str, int]]:
        """(name, column) of the numeric columns read, in the order of the kind."""
        return [(c.name, self.index[c.name]) for c in self.kind.columns
                if c.numeric and c.read and c.name in self.index]

    @cached_property
    def numeric_columns(self) -> list[int]:
        return [col for _, col in self.numeric]

    @cached_property
    def blank_columns(self) -> frozenset[int]:
        """The columns whose empty cells read as NaN (``Column.blank``)."""
        return frozenset(self.index[c.name] for c in self.kind.columns
                         if c.blank and c.name in self.index)

    @cached_property
    def decimal_comma(self) -> bool:
        return self.delim in (";", "\t")

    def col(self, name: str | None) -> int | None:
        return None if name is None else self.index.get(name)

    def require(self, also: tuple[str, ...] = ()) -> None:
        """Refuse a header without the kind's required columns (and ``also``)."""
        need = [c.name for c in self.kind.columns if c.required] + list(also)
        missing = [c for c in need if c not in self.index]
        if missing:
            found = ",".join(self.names) if self.names else "(nothing)"
            if not self.index:
                # no column of the kind at all: likely not a CSV of ours (a manifest or a
                # plot record may name any readable file): echo only its first characters
                found = found[:NOT_CSV_ECHO] + "..." if len(found) > NOT_CSV_ECHO else found
            elif len(found) > 200:
                found = found[:197] + "..."
            raise InputError(
                f"header has no column {' or '.join(repr(c) for c in missing)}; found "
                f"'{found}', {self.kind.expected}",
                source=self.label, line=self.line,
            )

    def count_error(self, fields: list[str], text: str) -> str | None:
        """Trim trailing empty fields beyond the header; a message if the count is wrong."""
        ncols = len(self.names)
        while len(fields) > ncols and fields[-1] == "":
            fields.pop()
        if len(fields) == ncols:
            return None
        others = [d for d in DELIMITERS if d != self.delim and d in text]
        hint = ""
        if others:
            hint = (f" (the row contains {others[0]!r} but the header is delimited by "
                    f"{self.delim!r}: mixed delimiters?)")
        return (f"found {len(fields)} field{'s' if len(fields) != 1 else ''}; expected "
                f"{ncols} as in the header{hint}")

    def values(self, fields: list[str]) -> list[float] | tuple[str, int]:
        """The numbers of a row, or (message, column) for the first bad cell."""
        out: list[float] = []
        decimal_comma = self.decimal_comma
        number, in_range = parse_number, within_magnitude
        blank = self.blank_columns
        for col in self.numeric_columns:
            cell = fields[col]
            if blank and col in blank and not cell.strip():
                out.append(float("nan"))
                continue
            try:
                value = number(cell, decimal_comma)
            except ValueError:
                return (f"column {col + 1} ('{self.names[col]}'): found {shown(cell)}; "
                        "expected a number", col + 1)
            if not in_range(value):
                return (f"column {col + 1} ('{self.names[col]}'): found {shown(cell)}; "
                        f"expected a finite number of magnitude below {MAX_MAGNITUDE:g}",
                        col + 1)
            out.append(value)
        return out


#: a header cell with a unit: ``x [mm]``, ``py (µm)``
UNIT_RE = re.compile(r"^(.*?)\s*(?:\[([^\[\]]*)\]|\(([^()]*)\))$")


def apply_shifts(cols: dict[str, np.ndarray], shifts: dict[str, int]) -> None:
    """Convert the columns of ``shifts`` to the file's length unit, in place: the one
    conversion of both paths of the table reader (``check_group``, the fast path's
    ``parse_clean``).  A negative shift divides by the power of ten (``1.5 µm`` is
    ``1.5 / 1000`` mm, correctly rounded)."""
    for name, d in shifts.items():
        if name in cols and d:
            cols[name] = cols[name] * 10.0 ** d if d > 0 else cols[name] / 10.0 ** -d


def _split_unit(raw: str) -> tuple[str, str | None]:
    """``x [mm]`` -> (``x``, ``mm``); a cell without brackets -> (cell, None)."""
    m = UNIT_RE.match(raw)
    if m is None or not m.group(1):
        return raw, None
    unit = m.group(2) if m.group(2) is not None else m.group(3)
    return m.group(1), unit.strip()


def _unit_shifts(kind: Kind, pre: Preamble, label: str, names: list[str],
                 units: dict[int, tuple[str, str]]) -> dict[str, int]:
    """Check the units of the header (column -> (canonical, unit)) against the file's
    length unit and return the conversions.  The file's unit is ``# unit:``; without
    it, the unit of the first coordinate column with one, which then stands for a
    ``# unit:`` line.  A coordinate column must be in that unit (else the header and
    the metadata disagree about the same numbers); a measured column (``convert``:
    py, a std) in another length unit is converted."""
    from roorient.units import length_shift, length_unit

    declared = pre.meta.get("unit")
    target = length_unit(declared) if declared else None
    shifts: dict[str, int] = {}
    first = None
    order = sorted(units.items(), key=lambda item: (kind.by_name[item[1][0]].convert, item[0]))
    for i, (canon, unit) in order:
        col = kind.by_name[canon]

        def refuse(found: str, expected: str, i: int = i) -> InputError:
            return InputError(f"column {i + 1} ('{names[i]}'): found {found}; expected "
                              f"{expected}", source=label, line=pre.header_line, column=i + 1)

        if not unit:
            raise refuse("empty brackets", f"a unit in them, or '{canon}' alone")
        if not (col.numeric and col.length):
            raise refuse(f"the unit '{unit}' on a column without one",
                         f"'{canon}' without a unit")
        if target is None:
            if col.convert:
                raise refuse(f"'{canon}' in '{unit}' but no unit of the coordinates",
                             "a '# unit: ...' line or units on the coordinates (x [mm]) to "
                             f"convert {canon} to")
            target, first = length_unit(unit), i
            pre.meta["unit"] = target  # the header's unit stands for a '# unit:' line
            pre.meta_lines["unit"] = pre.header_line
            continue
        where = (f"the file's '# unit: {declared}' at line {pre.meta_lines.get('unit')}"
                 if declared else f"the unit of column {(first or 0) + 1}")
        d = length_shift(unit, target)
        if d is None or (d and not col.convert):
            also = (" or a length unit to convert from (nm, µm, mm, cm, m, km)"
                    if col.convert else "")
            raise refuse(f"unit '{unit}'", f"'{target}' ({where}){also}")
        if d:
            shifts[canon] = d
    return shifts


def _looks_numeric(fields: list[str]) -> bool:
    try:
        for f in fields:
            float(f.replace(",", "."))
    except ValueError:
        return False
    return bool(fields)


def resolve_header(kind: Kind, pre: Preamble, label: str, sink: list[str]) -> Header:
    """The header of ``pre`` against ``kind``: unknown columns go to ``sink`` as warnings;
    no header, a row of numbers, a duplicated or an exclusive column raise ``InputError``.
    Required columns are checked by ``Header.require``."""
    if pre.header is None:
        what = "the file is empty" if pre.last_line == 0 else "the file has only comments"
        raise InputError(f"{what}; expected a header row such as '{kind.example}'",
                         source=label, line=max(pre.last_line, 1))
    names = list(pre.header)
    while names and names[-1] == "":
        names.pop()  # trailing delimiter
    if _looks_numeric(names):
        raise InputError(
            f"the first row {pre.header_text[:60]!r} looks like data; expected a header row "
            f"naming the columns, such as '{kind.example}'",
            source=label, line=pre.header_line,
        )
    index: dict[str, int] = {}
    units: dict[int, tuple[str, str]] = {}
    for i, raw_name in enumerate(names):
        canon = kind.canonical(raw_name)
        unit = None
        if canon is None:
            bare, unit = _split_unit(raw_name)
            canon = kind.canonical(bare) if unit is not None else None
        if canon is None:
            what = f"unknown column '{raw_name}'" if raw_name else f"column {i + 1} has no name;"
            sink.append(f"{label}:{pre.header_line}: {what} ignored")
            continue
        if canon in index:
            raise InputError(
                f"column '{raw_name}' duplicates column {index[canon] + 1} "
                f"('{names[index[canon]]}'); expected each column once",
                source=label, line=pre.header_line, column=i + 1,
            )
        index[canon] = i
        if unit is not None and kind.by_name[canon].read:
            units[i] = (canon, unit)
    both = [c for c in kind.exclusive if c in index]
    if len(both) > 1:
        raise InputError(
            f"both {' and '.join(repr(c) for c in both)} columns given; expected one of them",
            source=label, line=pre.header_line,
        )
    shifts = _unit_shifts(kind, pre, label, names, units) if units else {}
    return Header(kind, names, index, pre.header_line, pre.delim, label, shifts)


