"""The points and the control of a planned block (``simulate_block`` with a layout).

Conventions (docs/design.md, "Planning a block"): object coordinates in metres, X along
the strips (the flight direction of the strips), Y across them, Z up; strip i
(1..S) has its axis at Y = (i - 1) * a (a = the strip spacing), photo j (1..P) of a strip
its centre at X = (j - 1) * b (b = the base); model j is made of photos j and j + 1.

The points of a model are the paper's layouts (``roorient.design.layouts``) with the
model's base b and half-width k = a / 2, so that the outer rows of neighbouring strips
coincide (the points in the side overlap are shared) and the points at the ends of a model
are those of the next one: the 6 von Gruber positions (x in {0, b}, y in {0, +-k}), 9
(x in {0, b/2, b}), 12 and 20 (case M: x in {0, b/3, 2b/3, b}; 20 adds y = +-k/2).
Every point is on a lattice of rows (along X) and columns (along Y); its id is
``P`` + row (2 digits, from the row of smallest Y) + column (3 digits, from X = 0):
``P01001`` is the corner at the smallest X and Y.

Control patterns (``control_pattern``): ``perimeter:I`` full control (X, Y, Z) on the
block's perimeter: on the two outer rows one point every I bases from the first
column (the lattice point nearest each multiple of I b, and the last column), and on the
two end columns one in every side overlap and at both corners (each strip is then held
at both of its ends: over flat terrain the strips, tied by one row of points in each
side overlap, are hinged there, and a strip without control at its ends could turn
about its hinge); ``perimeter:I,height-chains:J`` adds height control (role vertical) on
every row of the side overlaps (and the outer rows) of the columns nearest the multiples of J b
(chains across the strips; the end columns included); ``corners``: the four corners;
``none``: a free network.
"""

from __future__ import annotations

import numpy as np

from roorient.design.layouts import paper_layout

#: points per model and their (x / b, y / k) in the model
LAYOUTS = (6, 9, 12, 20)


def model_positions(n: int) -> np.ndarray:
    """(N, 2): x / b and y / k of the layout of ``n`` points per model."""
    if n not in LAYOUTS:
        raise ValueError(f"{n} points per model; expected one of "
                         f"{', '.join(map(str, LAYOUTS))}")
    if n == 9:
        xs, ys = np.meshgrid([0.0, 0.5, 1.0], [-1.0, 0.0, 1.0])
        return np.column_stack([xs.ravel(), ys.ravel()])
    lay = paper_layout(n, "M", b=1.0, k=1.0, z=1.0)
    return np.column_stack([lay.x, lay.y])


def lattice(strips: int, photos: int, base: float, gap: float, n: int
            ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """The ids, the (P, 2) X, Y and the (P, 2) integer (row, column) of the block's points
    (every model of every strip, shared points once), sorted by row then column."""
    pos = model_positions(n)
    cells = set()
    for i in range(strips):
        for j in range(photos - 1):
            for fx, fy in pos:
                cells.add((round(4 * i + 2 * fy), round(6 * (j + fx))))
    rc = np.array(sorted(cells), int)
    xy = np.column_stack([rc[:, 1] * base / 6.0, rc[:, 0] * gap / 4.0])
    rows = np.unique(rc[:, 0])
    cols = np.unique(rc[:, 1])
    ri = np.searchsorted(rows, rc[:, 0])
    ci = np.searchsorted(cols, rc[:, 1])
    names = tuple(f"P{r + 1:02d}{c + 1:03d}" for r, c in zip(ri, ci))
    return names, xy, np.column_stack([ri, ci])


def _nearest_along(idx: np.ndarray, along: np.ndarray, step: float) -> list[int]:
    """The points of ``idx`` nearest each multiple of ``step`` along ``along`` from the
    first, and the last."""
    order = idx[np.argsort(along[idx])]
    a = along[order]
    lo, hi = a[0], a[-1]
    targets = list(np.arange(lo, hi + 1e-9, step)) + [hi]
    return list(dict.fromkeys(int(order[np.argmin(np.abs(a - t))]) for t in targets))


def control_pattern(text: str, xy: np.ndarray, rc: np.ndarray, base: float,
                    gap: float) -> tuple[np.ndarray, tuple[str, ...]]:
    """The indices of the control points and their roles for a pattern (see the module
    docstring); ValueError for a pattern that is none of them."""
    text = text.strip().lower()
    if text == "none":
        return np.zeros(0, int), ()
    r, c = rc[:, 0], rc[:, 1]
    if text == "corners":
        corners = []
        for rr in (r.min(), r.max()):
            on = np.flatnonzero(r == rr)
            corners += [int(on[np.argmin(c[on])]), int(on[np.argmax(c[on])])]
        idx = list(dict.fromkeys(corners))
        return np.array(idx, int), ("control",) * len(idx)
    parts = [p.strip() for p in text.split(",")]
    spacing: dict[str, float] = {}
    for p in parts:
        key, _, value = p.partition(":")
        try:
            v = float(value)
        except ValueError:
            v = float("nan")
        if key not in ("perimeter", "height-chains") or key in spacing or not v > 0:
            raise ValueError(f"control pattern {text!r}; expected perimeter:I, "
                             "perimeter:I,height-chains:J, corners, none or a CSV file")
        spacing[key] = v
    if "perimeter" not in spacing:
        raise ValueError(f"control pattern {text!r}; height-chains:J needs perimeter:I "
                         "first")
    step = spacing["perimeter"] * base
    full: list[int] = []
    for on in (np.flatnonzero(r == r.min()), np.flatnonzero(r == r.max())):
        full += _nearest_along(on, xy[:, 0], step)
    seam = np.round(4.0 * xy[:, 1] / gap).astype(int) % 4 == 2  # rows of the side overlaps
    for on in (np.flatnonzero((c == c.min()) & seam), np.flatnonzero((c == c.max()) & seam)):
        full += on[np.argsort(xy[on, 1])].tolist()
    full = list(dict.fromkeys(full))
    roles = ["control"] * len(full)
    if "height-chains" in spacing:
        cols = np.unique(c)
        col_x = np.array([xy[c == k, 0][0] for k in cols])
        chain_cols = {int(cols[np.argmin(np.abs(col_x - t))])
                      for t in [*np.arange(col_x[0], col_x[-1] + 1e-9,
                                           spacing["height-chains"] * base), col_x[-1]]}
        have = set(full)
        for k in np.flatnonzero(np.isin(c, list(chain_cols)) & seam):
            if int(k) not in have:
                full.append(int(k))
                roles.append("vertical")
    return np.array(full, int), tuple(roles)

