"""Reading image-coordinate files for ``roorient orient``.

Format (see the README, "roorient orient: from image coordinates"):

* optional ``# key: value`` metadata lines before the header: ``focal`` (also
  ``c``, ``f``, ``focal_length``, ``principal_distance``), ``bx``, ``unit``,
  ``pair`` (or ``model``, the name); any other ``#`` line is a comment;
* a header row, case-insensitive, any order: ``point`` (optional),
  ``x1, y1, x2, y2`` (aliases ``xl, yl, xr, yr`` and ``x', y', x'', y''``),
  optional ``sigma``: the standard deviation of each image coordinate of the
  point, in the unit of the focal length;
* delimiter ``,``, ``;`` or tab, detected from the header; with ``;`` or tab a
  decimal comma is accepted.  One stereo pair per file.

The coordinates are reduced to the principal point, in the unit of c.  The
same error style as ``roorient.io.parallax``: a file that cannot be read raises
``InputError`` (exit code 2); a bad row fails the pair (``error`` and
``error_line`` set), which the command reports with exit code 1.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import numpy as np

from roorient.errors import InputError
from roorient.io.parallax import _Lines, _meta_float, _split, open_source, read_preamble

ALIASES: dict[str, str] = {
    "point": "point", "pt": "point", "id": "point", "name": "point", "point_id": "point",
    "x1": "x1", "xl": "x1", "x'": "x1", "x_1": "x1", "x_left": "x1", "xleft": "x1",
    "y1": "y1", "yl": "y1", "y'": "y1", "y_1": "y1", "y_left": "y1", "yleft": "y1",
    "x2": "x2", "xr": "x2", "x''": "x2", "x_2": "x2", "x_right": "x2", "xright": "x2",
    "y2": "y2", "yr": "y2", "y''": "y2", "y_2": "y2", "y_right": "y2", "yright": "y2",
    "sigma": "sigma", "std": "sigma", "sd": "sigma",
}
NUMERIC = ("x1", "y1", "x2", "y2", "sigma")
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
        return _read(_Lines(stream, str(label)), str(label), sink)
    finally:
        if owned:
            stream.close()


def _read(lines: _Lines, label: str, sink: list[str]) -> ImagePair:
    it: Iterator[tuple[int, str]] = iter(lines)
    pre = read_preamble(it)
    meta, meta_lines, header = pre.meta, pre.meta_lines, pre.header
    header_line, delim = pre.header_line, pre.delim
    if header is None:
        sink.extend(lines.warnings)
        raise InputError("the file is empty; expected a header row such as 'point,x1,y1,x2,y2'",
                         source=label)
    while header and header[-1] == "":
        header.pop()
    columns: dict[str, int] = {}
    for i, raw in enumerate(header):
        canon = ALIASES.get(raw.lower().replace(" ", "_"))
        if canon is None:
            sink.append(f"{label}:{header_line}: unknown column '{raw}' ignored")
            continue
        if canon in columns:
            raise InputError(
                f"column '{raw}' duplicates column {columns[canon] + 1} "
                f"('{header[columns[canon]]}'); expected each column once",
                source=label, line=header_line, column=i + 1,
            )
        columns[canon] = i
    missing = [c for c in ("x1", "y1", "x2", "y2") if c not in columns]
    if missing:
        raise InputError(
            f"header has no column {' or '.join(repr(c) for c in missing)}; found "
            f"'{','.join(header)}', expected point, x1, y1, x2, y2 (or xl, yl, xr, yr) "
            "and optionally sigma",
            source=label, line=header_line,
        )
    focal = None
    for key in FOCAL_KEYS:
        if key in meta:
            focal = _meta_float(meta, key, label, meta_lines[key])
            break
    bx = _meta_float(meta, "bx", label, meta_lines.get("bx", 0))
    numeric = [(c, columns[c]) for c in NUMERIC if c in columns]
    i_point = columns.get("point")
    ncols = len(header)
    decimal_comma = delim in (";", "\t")
    rows: list[list[float]] = []
    points: list[str] = []
    numbers: list[int] = []
    error: str | None = None
    error_line: int | None = None
    first: dict[str, int] = {}

    def fail(message: str, line: int) -> None:
        nonlocal error, error_line
        if error is None:
            error, error_line = message, line

    for number, text in it:
        stripped = text.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = _split(text, delim)
        while len(fields) > ncols and fields[-1] == "":
            fields.pop()
        if len(fields) != ncols:
            fail(f"found {len(fields)} fields; expected {ncols} as in the header", number)
            continue
        values: list[float] = []
        for canon, col in numeric:
            cell = fields[col]
            if decimal_comma and "," in cell:
                cell = cell.replace(",", ".")
            try:
                value = float(cell)
            except ValueError:
                fail(f"column {col + 1} ('{header[col]}'): found {fields[col][:40]!r}; "
                     "expected a number", number)
                break
            if not math.isfinite(value) or abs(value) > 1e150:
                fail(f"column {col + 1} ('{header[col]}'): found {fields[col][:40]!r}; "
                     "expected a finite number of sensible magnitude", number)
                break
            if canon == "sigma" and value <= 0:
                fail(f"sigma is {value:g}; expected a positive number", number)
                break
            values.append(value)
        else:
            point = fields[i_point] if i_point is not None else str(len(rows) + 1)
            if point in first:
                fail(f"point '{point}' appears twice (lines {first[point]} and {number}); "
                     "expected unique point ids", number)
                continue
            first[point] = number
            rows.append(values)
            points.append(point)
            numbers.append(number)
    sink.extend(lines.warnings)
    if not rows and error is None:
        raise InputError("the file has a header but no data rows; expected at least 5 rows "
                         "of image coordinates", source=label, line=header_line)
    data = np.array(rows, dtype=float).reshape(len(rows), len(numeric))
    cols = {c: data[:, j] for j, (c, _) in enumerate(numeric)}
    default = Path(label).stem if label not in ("<stream>", "<stdin>") else "pair"
    return ImagePair(
        name=meta.get("pair", meta.get("model", default)), source=label, points=tuple(points),
        x1=cols["x1"], y1=cols["y1"], x2=cols["x2"], y2=cols["y2"], sigma=cols.get("sigma"),
        focal=focal, bx=bx, unit=meta.get("unit", "unspecified"), lines=tuple(numbers),
        meta=dict(meta), error=error, error_line=error_line,
    )
