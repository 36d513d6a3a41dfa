"""Reading image-coordinate files for ``roorient orient``.

Format (see the README, "roorient orient: from image coordinates"):

* optional ``# key: value`` metadata lines before the header: ``focal`` (also
  ``c``, ``f``, ``focal_length``, ``principal_distance``), ``bx``, ``unit``,
  ``pair`` (or ``model``, the name); any other ``#`` line is a comment;
* a header row, case-insensitive, any order: ``point`` (optional),
  ``x1, y1, x2, y2`` (aliases ``xl, yl, xr, yr`` and ``x', y', x'', y''``; the
  ``IMAGE_PAIR`` kind of ``roorient.io.kinds``),
  optional ``sigma``: the standard deviation of each image coordinate of the
  point, in the unit of the focal length;
* delimiter ``,``, ``;`` or tab, detected from the header; with ``;`` or tab a
  decimal comma is accepted.  One stereo pair per file.

The coordinates are reduced to the principal point, in the unit of c.  The file
is read by the one table reader (``roorient.io.table``), as parallax files are: a
file that cannot be read raises ``InputError`` (exit code 2); a bad row fails the
pair (``error`` and ``error_line`` set), which the command reports with exit code 1.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import numpy as np

from roorient.io import table
from roorient.io.kinds import IMAGE_PAIR
from roorient.io.table import Lines, open_source

FOCAL_KEYS = ("focal", "c", "f", "focal_length", "principal_distance")


@dataclass(frozen=True)
class ImagePair:
    """The measured image coordinates of one stereo pair, as read."""

    name: str
    source: str | None
    points: tuple[str, ...]
    x1: np.ndarray
    y1: np.ndarray
    x2: np.ndarray
    y2: np.ndarray
    sigma: np.ndarray | None = None
    focal: float | None = None
    bx: float | None = None
    unit: str = "unspecified"
    lines: tuple[int, ...] = ()
    meta: dict[str, str] = field(default_factory=dict)
    error: str | None = None
    error_line: int | None = None
    #: (n, 4, m) or None: a factor F of an extra covariance F Fᵀ of every point's x1, y1,
    #: x2, y2 (the interior orientation's part, ``roorient.interior.precision``)
    cov_factor: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.x1)


def read_image_pair(
    source: str | Path | IO[bytes] | IO[str],
    *,
    name: str | None = None,
    warnings: list[str] | None = None,
) -> ImagePair:
    """Read one image-coordinate file (a path or a stream)."""
    stream, label, owned = open_source(source, name)
    sink = warnings if warnings is not None else []
    try:
        return _read(Lines.of_stream(stream, str(label)), str(label), sink)
    finally:
        if owned:
            stream.close()


def _read(lines: Lines, label: str, sink: list[str]) -> ImagePair:
    it: Iterator[tuple[int, str]] = iter(lines)
    try:
        pre = table.read_preamble(it)
        header = table.resolve_header(IMAGE_PAIR, pre, label, sink)
        header.require()
        focal = None
        for key in FOCAL_KEYS:
            if key in pre.meta:
                focal = table.meta_float(pre, key, label)
                break
        bx = table.meta_float(pre, "bx", label)
        default = Path(label).stem if label not in ("<stream>", "<stdin>") else "pair"
        name = pre.meta.get("pair", pre.meta.get("model", default))
        groups = list(table.read_groups(header, it, name))
    finally:
        sink.extend(lines.warnings)
    g = groups[0]  # no group column: one group
    checked = table.check_group(header, g, lambda _name: "")
    cols = checked.columns
    return ImagePair(
        name=name, source=label, points=tuple(g.points),
        x1=cols["x1"], y1=cols["y1"], x2=cols["x2"], y2=cols["y2"], sigma=cols.get("sigma"),
        focal=focal, bx=bx, unit=pre.meta.get("unit", "unspecified"), lines=tuple(g.lines),
        meta=dict(pre.meta), error=checked.error, error_line=checked.error_line,
    )
