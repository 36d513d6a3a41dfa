"""Reading the long-form tables of the raw chain: the photos of a marks or observations file.

Both have one row per measured point of a photo (``MARKS``: photo, fiducial, x, y;
``OBSERVATIONS``: photo, point, x, y; ``roorient.io.kinds``), several photos per file,
the rows in any order (a photo's rows are gathered wherever they are).  Read by the one
table reader (``roorient.io.table``): a file that cannot be read raises ``InputError``
(exit 2); a bad row fails its photo (``error``, ``error_line``).  ``read_photos`` is the
reader of both; the observations file, its metadata and its pairs are
``roorient.io.observations``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import numpy as np

from roorient.io import table
from roorient.io.kinds import MARKS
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
    """The photos of a fiducial-mark file, in the order of their first rows."""
    return read_photos(MARKS, source, name, warnings)[0]


def read_photos(kind: Kind, source: str | Path | IO[bytes] | IO[str], name: str | None,
                warnings: list[str] | None) -> tuple[list[PhotoRows], table.Preamble, str]:
    """The photos of a file of ``kind`` (``MARKS`` or ``OBSERVATIONS``) in the order of
    their first rows, with the file's preamble and label."""
    header, pre, groups, label = table.read_table(kind, source, name, warnings, "")
    out = []
    for g in groups:
        checked = table.check_group(header, g, lambda n: f"photo '{n}'")
        out.append(PhotoRows(g.name, label, tuple(g.points), checked.columns["x"],
                             checked.columns["y"], tuple(g.lines), g.first_line,
                             checked.error, checked.error_line, checked.columns.get("sigma"),
                             dict(pre.meta)))
    return out, pre, label
