"""Reading photo tables of the bundle: exterior orientations (``--approx``) and measured
camera centres (``--centres``), by the one table reader (``roorient.io.table``).

Both are returned as a ``PointTable`` (``roorient.io.ground``) whose ids are photos:
``xyz`` the centres; for the exterior orientations ``sigma`` holds omega, phi, kappa
(radians), for the centres their std sx, sy, sz.  A bad row is an ``InputError``
naming FILE:LINE (exit 2).
"""

from __future__ import annotations

from pathlib import Path
from typing import IO

import numpy as np

from roorient.errors import InputError
from roorient.io import table
from roorient.io.ground import PointTable
from roorient.io.header import Kind
from roorient.io.kinds import CENTRES, EXTERIOR


def _read(kind: Kind, source: str | Path | IO[bytes] | IO[str], names: tuple[str, ...],
          warnings: list[str] | None) -> PointTable:
    header, pre, groups, label = table.read_table(kind, source, None, warnings, "photos")
    g = groups[0]
    checked = table.check_group(header, g, lambda _name: "")
    if checked.error is not None:
        raise InputError(checked.error, source=label, line=checked.error_line)
    cols = checked.columns
    return PointTable(label, tuple(g.points), np.column_stack([cols[c] for c in ("X", "Y", "Z")]),
                      np.column_stack([cols[c] for c in names]), (), tuple(g.lines),
                      dict(pre.meta))


def read_exterior(source: str | Path | IO[bytes] | IO[str], *,
                  warnings: list[str] | None = None) -> PointTable:
    """photo, X, Y, Z, omega, phi, kappa: ``sigma`` holds the angles (radians)."""
    return _read(EXTERIOR, source, ("omega", "phi", "kappa"), warnings)


def read_centres(source: str | Path | IO[bytes] | IO[str], *,
                 warnings: list[str] | None = None) -> PointTable:
    """photo, X, Y, Z, sx, sy, sz (measured camera centres with their std)."""
    return _read(CENTRES, source, ("sx", "sy", "sz"), warnings)
