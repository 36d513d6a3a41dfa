"""Reading object-space tables: control points and model points.

* control points (``CONTROL`` of ``roorient.io.kinds``): ``point, X, Y, Z`` and optionally
  ``sx, sy, sz`` (the std of each coordinate, in the unit of X, Y, Z) and ``role``:
  ``control`` (the default; an empty cell too), ``check`` (not used in the fit; its
  errors are reported), ``horizontal`` (only X and Y are used), ``vertical`` (only Z);
  an empty X, Y (a ``vertical`` point) or Z (a ``horizontal`` point) is allowed where
  the role does not use it.  ``axes`` (``AXES``): ``ENU`` (the default: X east, Y north,
  Z up, right-handed) or ``NEU`` (a survey system with X north, Y east: X and Y, and sx
  and sy, are swapped on reading, so that the table is ENU); a ``# axes:`` line says
  it, ``axes=`` (``--control-axes``) overrides it;
* model points (``MODEL_POINTS``): ``point, X, Y, Z`` in the model system.

(Image observations in long form: ``roorient.io.observations``.)  Both go through the
one table reader (``roorient.io.table``); a bad row or a bad role is an ``InputError``
naming FILE:LINE (exit 2): a table of points is one group, so one bad row spoils it all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import numpy as np

from roorient.errors import InputError
from roorient.io import table
from roorient.io.header import Kind
from roorient.io.kinds import CONTROL, MODEL_POINTS

ROLES = ("control", "check", "horizontal", "vertical")
#: the axes a control file may be in: ENU (X east, Y north, Z up) or NEU (X north, Y east)
AXES = ("ENU", "NEU")
#: the coordinates a role may leave empty
MAY_BE_EMPTY = {"horizontal": (False, False, True), "vertical": (True, True, False),
                "check": (False, False, False), "control": (False, False, False)}


@dataclass(frozen=True)
class PointTable:
    """Points with X, Y, Z (object or model space), as read."""

    source: str
    points: tuple[str, ...]
    xyz: np.ndarray  # (N, 3)
    sigma: np.ndarray | None = None  # (N, 3) or None (unit weights)
    roles: tuple[str, ...] = ()
    lines: tuple[int, ...] = ()
    meta: dict[str, str] = field(default_factory=dict)
    axes: str = "ENU"  # of the file, as read (the table itself is ENU)


def _one_group(source: str | Path | IO[bytes] | IO[str], kind: Kind, name: str | None,
               warnings: list[str] | None) -> tuple[table.Group, table.Checked, table.Preamble,
                                                    str]:
    header, pre, groups, label = table.read_table(kind, source, name, warnings, "points")
    g = groups[0]
    checked = table.check_group(header, g, lambda _name: "")
    if checked.error is not None:
        raise InputError(checked.error, source=label, line=checked.error_line)
    return g, checked, pre, label


def _axes(given: str | None, pre: table.Preamble, label: str) -> str:
    text = given if given is not None else pre.meta.get("axes")
    if text is None:
        return "ENU"
    axes = str(text).strip().upper()
    if axes not in AXES:
        where = "--control-axes" if given is not None else "the '# axes:' line"
        raise InputError(f"{where} is {str(text)[:40]!r}; expected ENU (X east, Y north) or "
                         "NEU (X north, Y east)", source=label)
    return axes


def read_control(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
                 warnings: list[str] | None = None, axes: str | None = None) -> PointTable:
    """Read a control-point file (see the module docstring)."""
    g, checked, pre, label = _one_group(source, CONTROL, name, warnings)
    axes_of_file = _axes(axes, pre, label)
    cols = checked.columns
    n = len(g.points)
    given = [c in cols for c in ("sx", "sy", "sz")]
    sigma = None
    if any(given):
        if not all(given):
            missing = [c for c, ok in zip(("sx", "sy", "sz"), given) if not ok]
            has = [c for c, ok in zip(("sx", "sy", "sz"), given) if ok]
            raise InputError(f"the header has {', '.join(has)} "
                             f"but no {', '.join(missing)}; expected all of sx, sy, sz or none",
                             source=label)
        sigma = np.column_stack([cols["sx"], cols["sy"], cols["sz"]])
    roles = []
    xyz = np.column_stack([cols["X"], cols["Y"], cols["Z"]])
    for i, r in enumerate(g.texts.get("role", [""] * n)):
        role = r.lower() or "control"
        if role not in ROLES:
            raise InputError(f"role is {r!r}; expected one of {', '.join(ROLES)}",
                             source=label, line=g.lines[i])
        for k, a in enumerate("XYZ"):
            if np.isnan(xyz[i, k]) and not MAY_BE_EMPTY[role][k]:
                only = "a vertical point" if a in "XY" else "a horizontal point"
                raise InputError(f"{a} of point {g.points[i]!r} ({role}) is empty; expected a "
                                 f"number (only {only} may leave {a} empty)",
                                 source=label, line=g.lines[i])
        roles.append(role)
    if axes_of_file == "NEU":  # X north, Y east: swap to the ENU of the table
        xyz = xyz[:, [1, 0, 2]]
        sigma = None if sigma is None else sigma[:, [1, 0, 2]]
    return PointTable(label, tuple(g.points), xyz, sigma, tuple(roles), tuple(g.lines),
                      dict(pre.meta), axes_of_file)


def read_model_points(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
                      warnings: list[str] | None = None) -> PointTable:
    """Read a CSV of model points ``point, X, Y, Z``."""
    g, checked, pre, label = _one_group(source, MODEL_POINTS, name, warnings)
    cols = checked.columns
    return PointTable(label, tuple(g.points),
                      np.column_stack([cols["X"], cols["Y"], cols["Z"]]),
                      lines=tuple(g.lines), meta=dict(pre.meta))
