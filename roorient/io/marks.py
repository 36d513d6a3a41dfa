"""Reading the long-form tables of the raw chain: fiducial marks and image observations.

Both have one row per measured point of a photo (``MARKS``: photo, fiducial, x, y;
``OBSERVATIONS``: photo, point, x, y; ``roorient.io.kinds``), several photos per file,
the rows of a photo contiguous.  Read by the one table reader (``roorient.io.table``): a
file that cannot be read raises ``InputError`` (exit 2); a bad row fails its photo
(``error``, ``error_line``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import numpy as np

from roorient.io import table
from roorient.io.kinds import MARKS, OBSERVATIONS
from roorient.io.table import Kind


@dataclass(frozen=True)
class PhotoRows:
    """The rows of one photo of a marks or observations file, as read."""

    photo: str
    source: str
    points: tuple[str, ...]  # fiducial ids (marks) or point ids (observations)
    x: np.ndarray
    y: np.ndarray
    lines: tuple[int, ...]
    first_line: int
    error: str | None = None
    error_line: int | None = None
    sigma: np.ndarray | None = None  # observations: the std of each image coordinate
    meta: dict[str, str] = field(default_factory=dict)  # the file's '# key: value' lines

    @property
    def n(self) -> int:
        return len(self.x)


def read_marks(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
               warnings: list[str] | None = None) -> list[PhotoRows]:
    """The photos of a fiducial-mark file, in file order."""
    return _read(MARKS, source, name, warnings)


def read_observations(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
                      warnings: list[str] | None = None) -> list[PhotoRows]:
    """The photos of a long-form observations file, in file order."""
    return _read(OBSERVATIONS, source, name, warnings)


def _read(kind: Kind, source: str | Path | IO[bytes] | IO[str], name: str | None,
          warnings: list[str] | None) -> list[PhotoRows]:
    header, pre, groups, label = table.read_table(kind, source, name, warnings, "")
    out = []
    for g in groups:
        checked = table.check_group(header, g, lambda n: f"photo '{n}'")
        err = checked.error
        if err is not None:
            err = err.replace(f"model '{g.name}' appears again after other models",
                              f"photo '{g.name}' appears again after other photos").replace(
                "the rows of a model", "the rows of a photo")
        out.append(PhotoRows(g.name, label, tuple(g.points), checked.columns["x"],
                             checked.columns["y"], tuple(g.lines), g.first_line, err,
                             checked.error_line, checked.columns.get("sigma"),
                             dict(pre.meta)))
    return out
