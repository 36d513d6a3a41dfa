"""Renderers (table, json, jsonl, csv) and atomic output files.

``Output`` is the one place that opens ``-o FILE``: it writes to a temporary
file in the same folder and ``os.replace``s it over the target only when the
command succeeds (exit code 0, or 1 with at least one model adjusted: every
model then has a record).  On an error, an exception, Ctrl-C, or a run in which
every model failed, the temporary file is removed and an existing target is
left untouched.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import IO, Any

EXTENSIONS = {".json": "json", ".jsonl": "jsonl", ".ndjson": "jsonl", ".csv": "csv",
              ".txt": "table"}


def choose_format(fmt: str, output: str | None) -> str:
    """Resolve ``auto``: from the -o extension, else a table on a terminal, else jsonl."""
    if fmt != "auto":
        return fmt
    if output not in (None, "-"):
        return EXTENSIONS.get(Path(output).suffix.lower(), "jsonl")
    return "table" if sys.stdout.isatty() else "jsonl"


class Output:
    """Context manager giving a text stream for stdout or an atomic file."""

    def __init__(self, path: str | None) -> None:
        self.path = None if path in (None, "-") else Path(path)
        self.stream: IO[str] = sys.stdout
        self._tmp: str | None = None
        #: set by the command when nothing useful was produced (every model failed):
        #: the temporary file is then removed and an existing target kept
        self.discard = False

    def __enter__(self) -> IO[str]:
        if self.path is None:
            return sys.stdout
        import tempfile  # only needed for -o: kept off the start-up path

        from roorient.errors import RoorientError

        folder = self.path.parent if str(self.path.parent) else Path(".")
        if self.path.is_dir():
            raise RoorientError("is a directory; expected a file name for -o/--output",
                                source=str(self.path))
        try:
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{self.path.name}.", suffix=".tmp")
        except FileNotFoundError:
            raise RoorientError(f"cannot write: the folder {str(folder)!r} does not exist; "
                                "expected an existing folder for -o/--output",
                                source=str(self.path)) from None
        except OSError as exc:
            raise RoorientError(f"cannot write: {exc.strerror}; expected a writable folder "
                                "for -o/--output", source=str(self.path)) from None
        self._tmp = tmp
        self.stream = os.fdopen(fd, "w", encoding="utf-8", newline="\n")
        return self.stream

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self.path is None:
            try:
                sys.stdout.flush()
            except BrokenPipeError:
                pass
            return
        assert self._tmp is not None
        ok = not self.discard and (
            exc_type is None
            or (exc_type is SystemExit and getattr(exc, "code", 1) in (0, 1, None))
        )
        try:
            self.stream.close()
        finally:
            if ok:
                if self.path.exists():
                    try:
                        os.chmod(self._tmp, self.path.stat().st_mode & 0o7777)
                    except OSError:
                        pass
                else:
                    umask = os.umask(0)
                    os.umask(umask)
                    os.chmod(self._tmp, 0o666 & ~umask)
                os.replace(self._tmp, self.path)
            else:
                try:
                    os.unlink(self._tmp)
                except OSError:
                    pass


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


def console(stream: IO[str]) -> Any:
    """A rich console for a table: colour on a terminal, a fixed wide width elsewhere."""
    from rich.console import Console

    if stream.isatty():
        return Console(file=stream)
    return Console(file=stream, width=160, no_color=True, color_system=None,
                   force_terminal=False, soft_wrap=False)
