"""Renderers (table, json, jsonl, csv) and the format choice.

Every file is written by the one writer, ``roorient.cli.writer.Output``
(re-exported here): atomic for regular files and symlinks, a stream for FIFOs
and devices, never onto an input, and an old target kept when nothing
succeeded.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

from roorient.cli.same_file import check_output
from roorient.cli.writer import Output, StdoutClosed, WriteError

__all__ = ["CsvWriter", "EXTENSIONS", "JsonLinesWriter", "JsonWriter", "Output",
           "StdoutClosed", "WriteError", "check_output", "choose_format", "console",
           "csv_cell", "dumps", "printable"]

EXTENSIONS = {".json": "json", ".jsonl": "jsonl", ".ndjson": "jsonl", ".csv": "csv",
              ".txt": "table"}


def choose_format(fmt: str, output: str | None) -> str:
    """Resolve ``auto``: from the -o extension, else a table on a terminal, else jsonl."""
    if fmt != "auto":
        return fmt
    if output not in (None, "-"):
        return EXTENSIONS.get(Path(output).suffix.lower(), "jsonl")
    return "table" if sys.stdout is not None and sys.stdout.isatty() else "jsonl"


#: characters a terminal or a reader could act on: C0 and C1 controls, DEL, the line and
#: paragraph separators and the bidirectional overrides
_UNSAFE = {c: (f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}")
           for c in [*range(0x20), *range(0x7F, 0xA0), 0x2028, 0x2029, *range(0x202A, 0x202F),
                     *range(0x2066, 0x206A)]}


def printable(value: Any, *, markup: bool = False) -> str:
    """``value`` as text with every control character shown escaped (ESC as ``\\x1b``).

    The one function through which user text (model and point ids, file names, messages
    that quote them) reaches stderr, a table or a CSV cell.  ``markup=True`` also escapes
    rich markup (``[bold]``) for text printed through a rich console.
    """
    text = value if isinstance(value, str) else str(value)
    if not text.isprintable():
        text = text.translate(_UNSAFE)
    if markup:
        from rich.markup import escape

        text = escape(text)
    return text


#: the first characters that make a spreadsheet evaluate a cell (a formula)
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def csv_cell(value: Any) -> Any:
    """A CSV cell: numbers as they are; text escaped (``printable``) and, when a spreadsheet
    would evaluate it (it starts with = + - @ TAB or CR and is not a number), prefixed with
    a single quote: ``=HYPERLINK(...)`` is written ``'=HYPERLINK(...)``."""
    if value is None:
        return ""
    if not isinstance(value, str):
        return value
    if value.startswith(FORMULA_START):
        try:
            float(value)
        except ValueError:
            value = "'" + value
    return printable(value)


def dumps(record: Any) -> str:
    """Compact, strict JSON (NaN has already been turned into null by ``clean``)."""
    return json.dumps(record, allow_nan=False, ensure_ascii=False, separators=(",", ":"))


def write_data(out: IO[str], doc: dict[str, Any], fmt: str,
               rows: Callable[[], Iterable[dict[str, Any]]]) -> bool:
    """One record or document of a command in a data format: json and jsonl as one
    line of JSON, csv as ``rows()`` (one CSV row each, the header from the first).
    False for a table: the command renders that itself."""
    if fmt in ("json", "jsonl"):
        out.write(dumps(doc) + "\n")
        out.flush()
        return True
    if fmt == "csv":
        w = CsvWriter(out, lambda r: r)
        for row in rows():
            w.write(row)
        w.close()
        return True
    return False


class JsonLinesWriter:
    def __init__(self, stream: IO[str]) -> None:
        self.stream = stream

    def write(self, record: dict[str, Any]) -> None:
        self.stream.write(dumps(record))
        self.stream.write("\n")

    def close(self) -> None:
        self.stream.flush()


class JsonWriter:
    """One document ``{"schema": ..., "models": [...]}``, written as it goes."""

    def __init__(self, stream: IO[str], schema: str, key: str = "models") -> None:
        self.stream = stream
        self.first = True
        self.stream.write('{"schema":' + dumps(schema) + ',"' + key + '":[')

    def write(self, record: dict[str, Any]) -> None:
        self.stream.write("\n" if self.first else ",\n")
        self.first = False
        self.stream.write(dumps(record))

    def close(self) -> None:
        self.stream.write("\n]}\n")
        self.stream.flush()


class CsvWriter:
    """One row per record, from a flattening function shared by the command."""

    def __init__(self, stream: IO[str], flatten: Callable[[dict[str, Any]], dict[str, Any]]):
        import csv

        self.stream = stream
        self.flatten = flatten
        self.writer: Any = None
        self._csv = csv

    def write(self, record: dict[str, Any]) -> None:
        row = self.flatten(record)
        if self.writer is None:
            self.writer = self._csv.DictWriter(self.stream, fieldnames=list(row),
                                               lineterminator="\n", extrasaction="ignore")
            self.writer.writeheader()
        self.writer.writerow({k: csv_cell(v) for k, v in row.items()})

    def close(self) -> None:
        self.stream.flush()


def _columns() -> int:
    """The width of a table that is not on a terminal: $COLUMNS when set, else 160."""
    import os

    text = os.environ.get("COLUMNS", "")
    return int(text) if text.isdigit() and 20 <= int(text) <= 1000 else 160


def console(stream: IO[str]) -> Any:
    """A rich console for a table: colour on a terminal, a fixed wide width elsewhere."""
    from rich.console import Console

    if stream.isatty():
        return Console(file=stream)
    return Console(file=stream, width=_columns(), no_color=True, color_system=None,
                   force_terminal=False, soft_wrap=False)
