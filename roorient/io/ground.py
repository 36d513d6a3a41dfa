"""Reading object-space tables: control points and model points.

* control points (``CONTROL`` of ``roorient.io.kinds``): ``point, X, Y, Z`` and optionally
  ``sx, sy, sz`` (the std of each coordinate, in the unit of X, Y, Z) and ``role``:
  ``control`` (the default; an empty cell too), ``check`` (not used in the fit; its
  errors are reported), ``horizontal`` (only X and Y are used), ``vertical`` (only Z);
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


def _one_group(source: str | Path | IO[bytes] | IO[str], kind: Kind, name: str | None,
               warnings: list[str] | None) -> tuple[table.Group, table.Checked, table.Preamble,
                                                    str]:
    header, pre, groups, label = table.read_table(kind, source, name, warnings, "points")
    g = groups[0]
    checked = table.check_group(header, g, lambda _name: "")
    if checked.error is not None:
        raise InputError(checked.error, source=label, line=checked.error_line)
    return g, checked, pre, label


def read_control(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
                 warnings: list[str] | None = None) -> PointTable:
    """Read a control-point file (see the module docstring)."""
    g, checked, pre, label = _one_group(source, CONTROL, name, warnings)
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
    for i, r in enumerate(g.texts.get("role", [""] * n)):
        role = r.lower() or "control"
        if role not in ROLES:
            raise InputError(f"role is {r!r}; expected one of {', '.join(ROLES)}",
                             source=label, line=g.lines[i])
        roles.append(role)
    return PointTable(label, tuple(g.points),
                      np.column_stack([cols["X"], cols["Y"], cols["Z"]]), sigma, tuple(roles),
                      tuple(g.lines), dict(pre.meta))


def read_model_points(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
                      warnings: list[str] | None = None) -> PointTable:
    """Read a CSV of model points ``point, X, Y, Z``."""
    g, checked, pre, label = _one_group(source, MODEL_POINTS, name, warnings)
    cols = checked.columns
    return PointTable(label, tuple(g.points),
                      np.column_stack([cols["X"], cols["Y"], cols["Z"]]),
                      lines=tuple(g.lines), meta=dict(pre.meta))
