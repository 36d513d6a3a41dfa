"""Point layouts for planning: the paper's section 2, regular grids, CSV files.

Geometry of section 2 (Figure 1 of the paper is missing; this is what the sums
in the text imply, see the README "Planning a layout"):

* model coordinates as in ``roorient.model``: origin at the left projection
  centre, x along the base to the right projection centre (b, 0), z to the
  nadir (z > 0 below the cameras), y completing a right-handed system;
* the six von Gruber positions (0, 0), (b, 0), (0, +-k), (b, +-k);
* four areas of e x d, each with a corner at (0, +-k) or (b, +-k), extending
  inwards: x in [0, e] on the left, [b - e, b] on the right, |y| in [k - d, k];
* inside an area the points are spaced e' in x and d' in y, so an area has
  ``rows = d/d' + 1`` rows and ``cols = e/e' + 1`` columns, n = rows * cols;
* the base line carries points at y = 0 with the same x positions as the
  areas: ``cols`` points at x in [0, e] and ``cols`` at x in [b - e, b];
* N = 4 n + 2 (e/e' + 1); flat terrain: every point has the same z.

Case A of Table 1 shrinks every area to its corner (d = e = 0 while rows and
cols stay): the n points of an area coincide, as do the base-line points.
Case M uses the extents of section 2.7 (``CASE_M``).

Layouts are described by ``rows`` and ``cols`` (counts) rather than by d', e',
so that d = 0 with several coincident rows (case A) is expressible.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

#: rows (= d/d' + 1) and columns (= e/e' + 1) per area of the paper's layouts
PAPER_COUNTS: dict[int, tuple[int, int]] = {
    6: (1, 1),     # 2.1: n = 1, d' = d = 0, e' = e = 0
    12: (1, 2),    # 2.2: d = d' = 0, e' = e, n = 2
    20: (2, 2),    # 2.3: d = d', e = e', n = 4
    42: (3, 3),    # 2.4: d' = d/2, e' = e/2, n = 9 (printed "d/z; e/z")
    110: (5, 5),   # 2.5: d' = d/4, e' = e/4, n = 25
}
#: case M of section 2.7: (d / k, e / b).  N = 6 has no areas (d = e = 0).
CASE_M: dict[int, tuple[Fraction, Fraction]] = {
    6: (Fraction(0), Fraction(0)),
    12: (Fraction(0), Fraction(1, 3)),
    20: (Fraction(1, 2), Fraction(1, 3)),
    42: (Fraction(2, 3), Fraction(2, 5)),
    110: (Fraction(3, 4), Fraction(4, 9)),
}
#: the N -> infinity case M: d = k, e = b/2
CASE_M_LIMIT: tuple[Fraction, Fraction] = (Fraction(1), Fraction(1, 2))

#: typical magnitudes (mm, model at about image scale, wide-angle camera):
#: the a_i of eq. (20) do not depend on them for flat terrain (see design.py)
TYPICAL_B = 90.0
TYPICAL_K = 80.0
TYPICAL_Z = 152.0


@dataclass(frozen=True)
class Layout:
    """A set of planned points: coordinates, base, and how it was made."""

    name: str
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    base: float
    points: tuple[str, ...]
    params: dict[str, Any] = field(default_factory=dict)
    unit: str = "unspecified"
    source: str | None = None

    @property
    def n(self) -> int:
        return int(len(self.x))


def _freeze(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


def section2(
    b: float,
    k: float,
    d: float,
    e: float,
    rows: int,
    cols: int,
    z: float,
    *,
    name: str | None = None,
    unit: str = "unspecified",
) -> Layout:
    """The layout of section 2 with ``rows`` x ``cols`` points per area.

    d' = d / (rows - 1) and e' = e / (cols - 1) (0 when there is one row or
    column, or when the area has shrunk to its corner).  Point names:
    ``L+r.c`` / ``L-r.c`` / ``R+r.c`` / ``R-r.c`` for the areas (left/right,
    sign of y, row from the outer edge, column from the model edge),
    ``L0.c`` / ``R0.c`` for the base line.
    """
    if rows < 1 or cols < 1:
        raise ValueError(f"rows={rows}, cols={cols}; expected at least one row and column")
    if not (b > 0 and k > 0 and z > 0):
        raise ValueError(f"b={b}, k={k}, z={z}; expected positive lengths")
    if not (0 <= d <= k and 0 <= e <= b / 2):
        raise ValueError(f"d={d}, e={e}; expected 0 <= d <= k and 0 <= e <= b/2")
    dp = d / (rows - 1) if rows > 1 else 0.0
    ep = e / (cols - 1) if cols > 1 else 0.0
    xs: list[float] = []
    ys: list[float] = []
    names: list[str] = []
    for side, x0, sx in (("L", 0.0, 1.0), ("R", b, -1.0)):
        for c in range(cols):
            xx = x0 + sx * c * ep
            xs.append(xx)
            ys.append(0.0)
            names.append(f"{side}0.{c + 1}")
            for sign, sy in (("+", 1.0), ("-", -1.0)):
                for r in range(rows):
                    xs.append(xx)
                    ys.append(sy * (k - r * dp))
                    names.append(f"{side}{sign}{r + 1}.{c + 1}")
    x = np.array(xs)
    y = np.array(ys)
    zz = np.full(len(xs), float(z))
    _freeze(x, y, zz)
    n_area = rows * cols
    params = {"kind": "section2", "b": b, "k": k, "d": d, "e": e, "d_prime": dp,
              "e_prime": ep, "rows": rows, "cols": cols, "z": z, "n": n_area}
    assert len(xs) == 4 * n_area + 2 * cols  # N = 4n + 2(e/e' + 1)
    return Layout(name or f"section2 N={len(xs)}", x, y, zz, float(b), tuple(names),
                  params, unit)


def counts_from_spacing(d: float, e: float, d_prime: float, e_prime: float) -> tuple[int, int]:
    """rows = d/d' + 1, cols = e/e' + 1; d/d' and e/e' must be whole numbers."""
    out = []
    for ext, sp, label in ((d, d_prime, "d/d'"), (e, e_prime, "e/e'")):
        if sp == 0:
            if ext != 0:
                raise ValueError(f"{label}: spacing 0 with extent {ext:g}; expected a spacing > 0")
            out.append(1)
            continue
        q = ext / sp
        if abs(q - round(q)) > 1e-9 * max(1.0, abs(q)) or q < 0:
            raise ValueError(f"{label} = {q:g}; expected a whole number of spacings")
        out.append(int(round(q)) + 1)
    return out[0], out[1]


def paper_layout(
    n_points: int,
    case: str,
    b: float = TYPICAL_B,
    k: float = TYPICAL_K,
    z: float = TYPICAL_Z,
    unit: str = "unspecified",
) -> Layout:
    """The paper's layout of N = 6, 12, 20, 42 or 110 points, case "A" or "M"."""
    if n_points not in PAPER_COUNTS:
        raise ValueError(f"N = {n_points}; expected one of {', '.join(map(str, PAPER_COUNTS))}")
    case = case.upper()
    if case not in ("A", "M"):
        raise ValueError(f"case {case!r}; expected A or M")
    rows, cols = PAPER_COUNTS[n_points]
    if case == "A":
        d = e = 0.0
    else:
        fd, fe = CASE_M[n_points]
        d, e = float(fd) * k, float(fe) * b
    lay = section2(b, k, d, e, rows, cols, z, name=f"paper N={n_points} case {case}", unit=unit)
    params = dict(lay.params, case=case, layout=n_points)
    return Layout(lay.name, lay.x, lay.y, lay.z, lay.base, lay.points, params, unit)


def grid_layout(
    b: float, k: float, nx: int, ny: int, z: float, *, unit: str = "unspecified"
) -> Layout:
    """A regular nx x ny grid over the model area x in [0, b], y in [-k, k]."""
    if nx < 2 or ny < 2:
        raise ValueError(f"grid {nx}x{ny}; expected at least 2 x 2")
    gx = np.linspace(0.0, b, nx)
    gy = np.linspace(k, -k, ny)
    xx, yy = np.meshgrid(gx, gy, indexing="xy")
    x = xx.ravel().copy()
    y = yy.ravel().copy()
    zz = np.full(x.shape, float(z))
    _freeze(x, y, zz)
    names = tuple(f"G{j + 1}.{i + 1}" for j in range(ny) for i in range(nx))
    return Layout(f"grid {nx}x{ny}", x, y, zz, float(b), names,
                  {"kind": "grid", "b": b, "k": k, "nx": nx, "ny": ny, "z": z}, unit)


def subset(layout: Layout, index: np.ndarray | list[int], name: str | None = None) -> Layout:
    idx = np.asarray(index, dtype=int)
    x, y, z = layout.x[idx].copy(), layout.y[idx].copy(), layout.z[idx].copy()
    _freeze(x, y, z)
    return Layout(name or f"{layout.name} (subset of {len(idx)})", x, y, z, layout.base,
                  tuple(layout.points[i] for i in idx), dict(layout.params, kind="subset"),
                  layout.unit, layout.source)
