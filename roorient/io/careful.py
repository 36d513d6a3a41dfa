"""The models of a parallax file, read row by row: ``ParsedModel`` and ``read_careful``.

This is the careful path of the one table reader (``roorient.io.table`` with the
``PARALLAX`` kind): it defines what a parallax file means.  The fast path
(``roorient.io.fast``) hands it every chunk it cannot decide, with the file's line
numbers, so that messages and line numbers are the same on both paths.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from roorient.io import table
from roorient.io.kinds import PARALLAX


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


def default_model_name(pre: table.Preamble, label: str) -> str:
    """The model id of rows without one: ``# model:``, else the file's stem."""
    return pre.meta.get("model", Path(label).stem if label != "<stream>" else "model")


def in_model(name: str) -> str:
    return f"model '{name}'"


@dataclass
class ParallaxFile:
    """What the preamble of a parallax file says: its header and metadata."""

    header: table.Header
    pre: table.Preamble
    base: float | None
    height: float | None
    unit: str
    default_name: str


def read_head(lines: Iterator[tuple[int, str]], label: str, sink: list[str]) -> ParallaxFile:
    """The preamble and header of a parallax file; whole-file problems raise InputError."""
    pre = table.read_preamble(lines)
    header = table.resolve_header(PARALLAX, pre, label, sink)
    base = table.meta_float(pre, "base", label)
    height = table.meta_float(pre, "height", label)
    header.require()
    return ParallaxFile(header, pre, base, height, pre.meta.get("unit", "unspecified"),
                        default_model_name(pre, label))


def read_careful(
    numbered: Iterable[tuple[int, bytes]], label: str, sink: list[str],
    seen: table.SeenIds | None = None,
) -> Iterator[ParsedModel]:
    """Yield the models of numbered raw lines (a whole file, or its preamble and one
    chunk with the file's line numbers).  ``seen`` keeps where each model began
    across calls (``roorient.io.seen.SeenIds``); warnings go to ``sink``."""
    lines = table.Lines(numbered, label)
    it = iter(lines)
    try:
        head = read_head(it, label, sink)
    finally:
        sink.extend(lines.warnings)
        lines.warnings.clear()
    lines.tolerant = True  # a line that is no text fails its model, not the file
    try:
        for g in table.read_groups(head.header, it, head.default_name, seen):
            yield build_model(head, g, label)
    finally:
        sink.extend(lines.warnings)


def build_model(head: ParallaxFile, g: table.Group, label: str) -> ParsedModel:
    checked = table.check_group(head.header, g, in_model)
    col = checked.columns
    base = head.base
    if "base" in col and len(col["base"]):
        base = float(col["base"][0])
    empty = np.empty(0)
    return ParsedModel(
        name=g.name, source=label, points=tuple(g.points),
        x=col.get("x", empty), y=col.get("y", empty), z=col.get("z"),
        py=col.get("py", empty), sigma=col.get("sigma"), weight=col.get("weight"),
        base=base, height=head.height, unit=head.unit, lines=tuple(g.lines),
        meta=dict(head.pre.meta), error=checked.error,
        error_line=checked.error_line if checked.error is not None else None,
    )
