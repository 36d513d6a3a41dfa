"""Tables that fit 80 columns without cutting a number (issue 24).

``print_table`` prints a table the way every roorient report does (no edge, a
rule under the header, ``│`` between columns), with its title as a plain line
above it (never wrapped nor centred over the table).  A table wider than
``WIDTH`` columns is printed as blocks of its columns, one under the other: the
first ``keys`` columns (the photo, the point) start every block, and the other
columns follow in ``groups`` (columns that belong together, e.g. X, Y, Z and
their std) as many as fit.  Rich is never left to squeeze a column: a number
is never cut to ``84…``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

#: the width every default table fits (an 80-column terminal)
WIDTH = 80

#: the characters between two columns (" │ ") in a table without edges
GAP = 3


def cell_len(text: str) -> int:
    """The printed width of a cell given in rich markup."""
    from rich.text import Text

    return Text.from_markup(text).cell_len


def blocks(widths: Sequence[int], keys: int, groups: Sequence[Sequence[int]],
           width: int = WIDTH) -> list[list[int]]:
    """The columns of each block: the key columns, then whole groups while they fit
    (a group wider than a block on its own is split column by column)."""
    key_w = sum(widths[:keys]) + GAP * keys

    def fits(cols: list[int]) -> bool:
        return key_w + sum(widths[c] for c in cols) + GAP * (len(cols) - 1) <= width

    out: list[list[int]] = []
    current: list[int] = []
    for group in groups:
        if fits(current + list(group)):
            current += list(group)
            continue
        if current:
            out.append(current)
            current = []
        if fits(list(group)):
            current = list(group)
            continue
        for c in group:  # too wide alone: column by column
            if current and not fits(current + [c]):
                out.append(current)
                current = []
            current.append(c)
    if current:
        out.append(current)
    return [list(range(keys)) + b for b in out] or [list(range(keys))]


def print_table(con: Any, columns: Sequence[tuple[str, str]], rows: Sequence[Sequence[str]],
                *, title: str | None = None, keys: int = 1,
                groups: Sequence[Sequence[int]] | None = None,
                width: int = WIDTH) -> None:
    """Print ``rows`` (cells as rich markup) under ``columns`` ((header, justify) each)
    in one table, or in blocks of columns when it is wider than ``width``.

    ``groups``: the indices of the non-key columns that stay together (default: each
    column alone).  A table that fits is printed whole, whatever the groups.
    """
    from rich.table import Table

    width = min(width, con.width)
    n = len(columns)
    widths = [max([cell_len(h)] + [cell_len(r[i]) for r in rows]) for i, (h, _) in
              enumerate(columns)]
    if groups is None:
        groups = [[i] for i in range(keys, n)]
    if sum(widths) + GAP * (n - 1) <= width:
        parts = [list(range(n))]
    else:
        parts = blocks(widths, keys, groups, width)
    if title:
        con.print(title)
    for cols in parts:
        t = Table(show_edge=False, pad_edge=False)
        for c in cols:
            t.add_column(columns[c][0], justify=columns[c][1],  # type: ignore[arg-type]
                         no_wrap=True, min_width=widths[c])
        for r in rows:
            t.add_row(*(r[c] for c in cols))
        con.print(t)
