"""Renderers (table, json, jsonl, csv) and the format choice.

Every file is written by the one writer, ``roorient.cli.writer.Output``
(re-exported here): atomic for regular files and symlinks, a stream for FIFOs
and devices, never onto an input, and an old target kept when nothing
succeeded.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from roorient.cli.same_file import check_output
from roorient.cli.writer import Output, StdoutClosed, WriteError

__all__ = ["CsvWriter", "EXTENSIONS", "JsonLinesWriter", "JsonWriter", "Output",
           "StdoutClosed", "WriteError", "check_output", "choose_format", "console",
           "dumps"]

EXTENSIONS = {".json": "json", ".jsonl": "jsonl", ".ndjson": "jsonl", ".csv": "csv",
              ".txt": "table"}


def choose_format(fmt: str, output: str | None) -> str:
    """Resolve ``auto``: from the -o extension, else a table on a terminal, else jsonl."""
    if fmt != "auto":
        return fmt
    if output not in (None, "-"):
        return EXTENSIONS.get(Path(output).suffix.lower(), "jsonl")
    return "table" if sys.stdout is not None and sys.stdout.isatty() else "jsonl"


def dumps(record: Any) -> str:
    """Compact, strict JSON (NaN has already been turned into null by ``clean``)."""
    return json.dumps(record, allow_nan=False, ensure_ascii=False, separators=(",", ":"))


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
        self.writer.writerow({k: "" if v is None else v for k, v in row.items()})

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
