"""Reading parallax files.

Format (see the README, "Input format"):

* an optional block of metadata lines before the header, ``# key: value``
  (``base``, ``height``, ``unit``, ``model``; other keys are kept as metadata);
  any other line starting with ``#`` is a comment;
* a header row naming the columns, case-insensitive, in any order:
  ``point`` (optional), ``x``, ``y``, ``z`` (optional when a height is given),
  ``py``, optional ``sigma`` or ``weight``, optional ``model``, optional ``base``;
* the delimiter is ``,``, ``;`` or tab, detected from the header.  With ``;``
  or tab, a decimal comma (``12,5``) is read as a decimal point.

Rows of one model must be contiguous.  A model id that appears again after
other models is not merged: that block becomes a failed model with a message.

Errors that make the whole file unreadable raise ``InputError`` (exit code 2);
a bad row fails only its model: the model is yielded with ``error`` set.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from roorient.errors import InputError

#: column aliases (lower case) -> canonical name
ALIASES: dict[str, str] = {
    "point": "point", "pt": "point", "id": "point", "name": "point", "point_id": "point",
    "x": "x", "y": "y", "z": "z",
    "py": "py", "p_y": "py", "pary": "py", "parallax": "py", "y_parallax": "py",
    "sigma": "sigma", "std": "sigma", "sd": "sigma", "sigma_py": "sigma",
    "weight": "weight", "w": "weight",
    "model": "model", "model_id": "model", "pair": "model",
    "base": "base", "b": "base",
}
NUMERIC = ("x", "y", "z", "py", "sigma", "weight", "base")
META_RE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*[:=]\s*(.*?)\s*$")
MAX_LINE = 1 << 20  # characters; longer lines are refused
MAX_MAGNITUDE = 1e12  # larger values are taken as garbage (their squares would overflow sums)


@dataclass(frozen=True)
class ParsedModel:
    """The rows of one model, as read.  Arrays are float64, one entry per point."""

    name: str
    source: str | None
    points: tuple[str, ...]
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray | None
    py: np.ndarray
    sigma: np.ndarray | None = None
    weight: np.ndarray | None = None
    base: float | None = None
    height: float | None = None
    unit: str = "unspecified"
    lines: tuple[int, ...] = ()
    meta: dict[str, str] = field(default_factory=dict)
    error: str | None = None
    error_line: int | None = None

    @property
    def n(self) -> int:
        return len(self.py)


def _meta_float(meta: dict[str, str], key: str, source: str, line: int) -> float | None:
    if key not in meta:
        return None
    text = meta[key]
    if text.count(",") == 1 and "." not in text:
        text = text.replace(",", ".")  # a decimal comma
    try:
        value = float(text)
    except ValueError:
        raise InputError(
            f"metadata '{key}' is {meta[key]!r}; expected a number", source=source, line=line
        ) from None
    if not math.isfinite(value):
        raise InputError(f"metadata '{key}' is {meta[key]!r}; expected a finite number",
                         source=source, line=line)
    return value


class _Lines:
    """Decoded lines of a binary stream with their line numbers (1-based)."""

    def __init__(self, stream: IO[bytes], source: str) -> None:
        self.stream = stream
        self.source = source
        self.warnings: list[str] = []
        self._latin1_warned = False

    def __iter__(self) -> Iterator[tuple[int, str]]:
        # a stream may number its own lines (roorient.io.fast re-reads one chunk of a
        # file through this careful reader and keeps the file's line numbers)
        numbered = getattr(self.stream, "numbered", None)
        pairs = numbered() if numbered is not None else enumerate(self.stream, start=1)
        for number, raw in pairs:
            if number == 1 and raw.startswith(b"\xef\xbb\xbf"):
                raw = raw[3:]
            if number == 1 and raw.startswith((b"\xff\xfe", b"\xfe\xff")):
                raise InputError(
                    "the file is UTF-16 text (a spreadsheet's 'Unicode text'?); expected UTF-8 "
                    "or Latin-1: save it as 'CSV UTF-8'",
                    source=self.source, line=1,
                )
            if b"\x00" in raw:
                raise InputError(
                    "found a NUL byte: this looks like a binary file; expected a CSV text file",
                    source=self.source, line=number,
                )
            if len(raw) > MAX_LINE:
                raise InputError(
                    f"line is {len(raw)} bytes long; expected a CSV row of at most {MAX_LINE}",
                    source=self.source, line=number,
                )
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError:
                text = raw.decode("latin-1")
                if not self._latin1_warned:
                    self._latin1_warned = True
                    self.warnings.append(
                        f"{self.source}:{number}: text is not UTF-8; read as Latin-1"
                    )
            yield number, text.rstrip("\r\n")


def _detect_delimiter(header: str) -> str:
    counts = {d: header.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=lambda d: counts[d])
    if counts[best] == 0:
        return ","
    return best


def _split(line: str, delim: str) -> list[str]:
    if '"' in line:  # quoted fields may hold the delimiter
        import csv

        try:
            return [f.strip() for f in next(csv.reader([line], delimiter=delim))]
        except (csv.Error, StopIteration):
            pass  # not valid CSV quoting (e.g. a stray quote or NUL): split plainly
    return [f.strip() for f in line.split(delim)]


def _looks_numeric(fields: list[str]) -> bool:
    try:
        for f in fields:
            float(f.replace(",", "."))
    except ValueError:
        return False
    return bool(fields)


class _Builder:
    """Accumulates the rows of one model."""

    __slots__ = ("name", "rows", "lines", "error", "error_line", "first_line")

    def __init__(self, name: str, first_line: int) -> None:
        self.name = name
        self.rows: list[tuple[Any, ...]] = []
        self.lines: list[int] = []
        self.error: str | None = None
        self.error_line: int | None = None
        self.first_line = first_line

    def fail(self, message: str, line: int) -> None:
        if self.error is None:
            self.error = message
            self.error_line = line


def open_source(
    source: str | Path | IO[bytes] | IO[str], name: str | None = None
) -> tuple[IO[bytes], str, bool]:
    """A binary stream for a path or a stream, its label for messages, and whether
    the caller owns (must close) it.  Unopenable paths raise ``InputError``."""
    if isinstance(source, (str, Path)):
        label = str(source)
        try:
            return open(source, "rb"), label, True  # noqa: SIM115
        except IsADirectoryError:
            raise InputError("is a directory; expected a CSV file", source=label) from None
        except FileNotFoundError:
            raise InputError("no such file", source=label) from None
        except PermissionError:
            raise InputError("permission denied: cannot read the file", source=label) from None
        except OSError as exc:
            raise InputError(f"cannot open the file: {exc.strerror}", source=label) from None
    label = name or getattr(source, "name", None) or "<stream>"
    if isinstance(source, io.TextIOBase):
        return io.BytesIO(source.read().encode("utf-8")), str(label), False
    return source, str(label), False  # type: ignore[return-value]


def read_models(
    source: str | Path | IO[bytes] | IO[str],
    *,
    name: str | None = None,
    warnings: list[str] | None = None,
    blocks: bool = False,
) -> Iterator[Any]:
    """Yield the models of a parallax CSV, one ``ParsedModel`` each, as they are read.

    ``source`` is a path, ``"-"`` is not special here (the CLI opens stdin);
    a binary or text stream is read as it is.  ``warnings`` collects
    non-fatal remarks (unknown columns, Latin-1 text) when a list is given.
    With ``blocks=True`` the clean parts of a large file come as columnar
    ``roorient.io.fast.ParsedBlock`` objects (many models each) and the rest as
    ``ParsedModel``; the models are the same either way.
    """
    stream, label, owned = open_source(source, name)
    sink = warnings if warnings is not None else []
    try:
        from roorient.io import fast as fastcsv  # the fast chunked path; falls back to _read

        if blocks:
            yield from fastcsv.read_blocks(stream, str(label), sink)
        else:
            yield from fastcsv.read_models(stream, str(label), sink)
    finally:
        if owned:
            stream.close()


@dataclass
class Preamble:
    """What comes before the data: metadata lines, the header and its delimiter."""

    meta: dict[str, str] = field(default_factory=dict)
    meta_lines: dict[str, int] = field(default_factory=dict)
    header: list[str] | None = None  # None: no header row in the file
    header_line: int = 0
    header_text: str = ""
    delim: str = ","
    last_line: int = 0  # the last line read (0: the file is empty)


def read_preamble(it: Iterator[tuple[int, str]]) -> Preamble:
    """Read ``# key: value`` metadata and comments up to and including the header row."""
    pre = Preamble()
    for number, text in it:
        pre.last_line = number
        stripped = text.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            m = META_RE.match(stripped)
            if m:
                pre.meta[m.group(1).lower()] = m.group(2)
                pre.meta_lines[m.group(1).lower()] = number
            continue
        pre.delim = _detect_delimiter(stripped)
        pre.header = _split(stripped, pre.delim)
        pre.header_line = number
        pre.header_text = stripped
        break
    return pre


def _read(stream: IO[bytes], label: str, sink: list[str]) -> Iterator[ParsedModel]:
    lines = _Lines(stream, label)
    it = iter(lines)
    try:
        pre = read_preamble(it)
    finally:
        sink.extend(lines.warnings)
        lines.warnings.clear()
    meta, meta_lines, header = pre.meta, pre.meta_lines, pre.header
    header_line, delim, last_line, stripped = (pre.header_line, pre.delim, pre.last_line,
                                               pre.header_text)
    if header is None:
        what = "the file is empty" if last_line == 0 else "the file has only comments"
        raise InputError(f"{what}; expected a header row such as 'point,x,y,z,py'",
                         source=label, line=max(last_line, 1))
    while header and header[-1] == "":
        header.pop()  # trailing delimiter
    if _looks_numeric(header):
        raise InputError(
            f"the first row {stripped[:60]!r} looks like data; expected a header row naming the "
            "columns, such as 'point,x,y,z,py'",
            source=label, line=header_line,
        )
    columns: dict[str, int] = {}
    for i, raw_name in enumerate(header):
        key = raw_name.lower().replace(" ", "_")
        canon = ALIASES.get(key)
        if canon is None:
            what = f"unknown column '{raw_name}'" if raw_name else f"column {i + 1} has no name;"
            sink.append(f"{label}:{header_line}: {what} ignored")
            continue
        if canon in columns:
            raise InputError(
                f"column '{raw_name}' duplicates column {columns[canon] + 1} "
                f"('{header[columns[canon]]}'); expected each column once",
                source=label, line=header_line, column=i + 1,
            )
        columns[canon] = i
    if "sigma" in columns and "weight" in columns:
        raise InputError("both 'sigma' and 'weight' columns given; expected one of them",
                         source=label, line=header_line)
    base_meta = _meta_float(meta, "base", label, meta_lines.get("base", 0))
    height_meta = _meta_float(meta, "height", label, meta_lines.get("height", 0))
    required = ["x", "y", "py"] + ([] if height_meta is not None else [])
    missing = [c for c in required if c not in columns]
    if missing:
        found = ",".join(header) if header else "(nothing)"
        raise InputError(
            f"header has no column {' or '.join(repr(c) for c in missing)}; found '{found}', "
            "expected at least x, y, py (and z unless a height is given)",
            source=label, line=header_line,
        )
    unit = meta.get("unit", "unspecified")
    decimal_comma = delim in (";", "\t")
    ncols = len(header)
    numeric = [(c, columns[c]) for c in NUMERIC if c in columns]
    i_model = columns.get("model")
    i_point = columns.get("point")
    default_name = meta.get("model", Path(label).stem if label != "<stream>" else "model")

    seen: dict[str, int] = {}
    current: _Builder | None = None

    def finish(b: _Builder) -> ParsedModel:
        return _build(b, label, numeric, i_point is not None, base_meta, height_meta, unit, meta)

    try:
        for number, text in it:
            stripped = text.strip()
            if not stripped or stripped.startswith("#"):
                continue
            fields = _split(text, delim)
            if not any(fields):
                continue  # a row of bare delimiters (spreadsheets export them): blank
            while len(fields) > ncols and fields[-1] == "":
                fields.pop()
            model_id = default_name
            if i_model is not None and i_model < len(fields) and fields[i_model] != "":
                model_id = fields[i_model]
            if current is None or model_id != current.name:
                if current is not None:
                    yield finish(current)
                current = _Builder(model_id, number)
                if model_id in seen:
                    current.fail(
                        f"model '{model_id}' appears again after other models (its first rows "
                        f"start at line {seen[model_id]}); expected the rows of a model to be "
                        "contiguous, so this block is not merged",
                        number,
                    )
                else:
                    seen[model_id] = number
            if len(fields) != ncols:
                others = [d for d in (",", ";", "\t") if d != delim and d in text]
                hint = ""
                if others:
                    hint = (f" (the row contains {others[0]!r} but the header is delimited by "
                            f"{delim!r}: mixed delimiters?)")
                current.fail(
                    f"found {len(fields)} field{'s' if len(fields) != 1 else ''}; expected "
                    f"{ncols} as in the header{hint}", number
                )
                continue
            values: list[Any] = []
            bad = False
            for _canon, col in numeric:
                cell = fields[col]
                if decimal_comma and "," in cell:
                    cell = cell.replace(",", ".")
                try:
                    value = float(cell)
                except ValueError:
                    current.fail(
                        f"column {col + 1} ('{header[col]}'): found {fields[col][:40]!r}; "
                        "expected a number",
                        number,
                    )
                    bad = True
                    break
                if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
                    current.fail(
                        f"column {col + 1} ('{header[col]}'): found {fields[col][:40]!r}; "
                        f"expected a finite number of magnitude below {MAX_MAGNITUDE:g}",
                        number,
                    )
                    bad = True
                    break
                values.append(value)
            if bad:
                continue
            point = fields[i_point] if i_point is not None else ""
            if point == "":  # no point column, or a blank cell: the row number in the model
                point = str(len(current.rows) + 1)
            current.rows.append((point, *values))
            current.lines.append(number)
    finally:
        sink.extend(lines.warnings)
    if current is not None:
        yield finish(current)
    elif not seen:
        raise InputError(
            "the file has a header but no data rows; expected at least 5 rows of parallaxes",
            source=label, line=header_line,
        )


def _build(
    b: _Builder,
    label: str,
    numeric: list[tuple[str, int]],
    has_point: bool,
    base_meta: float | None,
    height_meta: float | None,
    unit: str,
    meta: dict[str, str],
) -> ParsedModel:
    names = [c for c, _ in numeric]
    points = tuple(r[0] for r in b.rows)
    error, error_line = b.error, b.error_line
    if b.rows:
        data = np.array([r[1:] for r in b.rows], dtype=float).reshape(len(b.rows), len(names))
    else:
        data = np.empty((0, len(names)))
    col = {c: data[:, i] for i, c in enumerate(names)}
    if error is None and has_point:
        first: dict[str, int] = {}
        for p, line in zip(points, b.lines):
            if p in first:
                error = (f"point '{p}' appears twice in model '{b.name}' (lines {first[p]} and "
                         f"{line}); expected unique point ids")
                error_line = line
                break
            first[p] = line
    base = base_meta
    if "base" in col and len(col["base"]):
        bvals = col["base"]
        if np.ptp(bvals) > 0 and error is None:
            i = int(np.argmax(bvals != bvals[0]))
            error = f"column 'base' changes within model '{b.name}'; expected one base per model"
            error_line = b.lines[i]
        base = float(bvals[0])
    z = col.get("z")
    if error is None:
        for key, arr in (("sigma", col.get("sigma")), ("weight", col.get("weight"))):
            if arr is not None and np.any(arr <= 0):
                i = int(np.argmax(arr <= 0))
                error = f"{key} is {arr[i]:g}; expected a positive number"
                error_line = b.lines[i]
                break
    return ParsedModel(
        name=b.name,
        source=label,
        points=points,
        x=col.get("x", np.empty(0)),
        y=col.get("y", np.empty(0)),
        z=z,
        py=col.get("py", np.empty(0)),
        sigma=col.get("sigma"),
        weight=col.get("weight"),
        base=base,
        height=height_meta,
        unit=unit,
        lines=tuple(b.lines),
        meta=dict(meta),
        error=error,
        error_line=error_line if error is not None else None,
    )
