"""The batch flow of ``roorient adjust``: inputs -> stacked chunks -> records, streamed.

Records are written as each chunk completes (JSON Lines stream out; ``-o FILE``
is replaced atomically at the end).  A failed model gives a failed record and
one line on stderr, and the batch goes on (exit code 1); ``--fail-fast``
stops after the first failed record.  The first chunk is computed before the
output is opened, so that an unreadable single input writes nothing at all.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import click

from roorient.api import AdjustOptions


def run_batch(
    files: tuple[str, ...],
    options: AdjustOptions,
    *,
    fmt_name: str,
    output: str | None,
    angle_unit: str,
    residuals: bool,
    fail_fast: bool,
    summary: bool,
) -> int:
    from roorient.batch import adjust_batches
    from roorient.cli import inputs
    from roorient.cli.main import error
    from roorient.cli.output import CsvWriter, JsonWriter, Output, console
    from roorient.cli.progress import progress
    from roorient.cli.records import Renderer
    from roorient.cli.report import flatten, render_adjust
    from roorient.result import SCHEMA

    sources = inputs.expand(files)
    warnings: list[str] = []

    def flush_warnings() -> None:
        for w in warnings:
            click.echo(f"roorient: warning: {w}", err=True)
        warnings.clear()

    chunks = adjust_batches(inputs.items(sources, warnings), options)
    renderer = Renderer(options, angle_unit=angle_unit, residuals=residuals)
    records = _records(chunks, renderer)
    first = next(records, None)
    failed = 0
    digest = None
    if summary:
        from roorient.summary import Summary

        digest = Summary(angle_unit=angle_unit)
    with Output(output) as out, progress() as bar:
        writer: Any = None
        con: Any = None
        if digest is not None:
            pass
        elif fmt_name == "jsonl":
            writer = None
        elif fmt_name == "json":
            writer = JsonWriter(out, SCHEMA)
        elif fmt_name == "csv":
            writer = CsvWriter(out, flatten)
        else:
            con = console(out)

        def emit(text: str, rec: dict[str, Any] | None, status: str) -> bool:
            nonlocal failed
            flush_warnings()
            if status != "ok":
                failed += 1
                rec = rec if rec is not None else json.loads(text)
                error(f"model '{rec['model']}' failed: {rec['error']}")
            bar.advance(status != "ok")
            if digest is not None:
                digest.add(rec if rec is not None else json.loads(text))
            elif fmt_name == "jsonl":
                out.write(text)
                out.write("\n")
            elif fmt_name == "json":
                _json_text(writer, text)
            else:
                rec = rec if rec is not None else json.loads(text)
                if writer is not None:
                    writer.write(rec)
                else:
                    render_adjust(con, rec)
            return status == "ok" or not fail_fast

        if first is not None and emit(*first):
            for item in records:
                if not emit(*item):
                    break
        flush_warnings()
        if digest is not None:
            from roorient.cli.strip import write_summary

            write_summary(digest.result(), fmt_name, out)
        elif writer is not None:
            writer.close()
        else:
            out.flush()
    return 1 if failed else 0


def _records(chunks: Any, renderer: Any) -> Iterator[tuple[str, dict[str, Any] | None, str]]:
    from roorient.batch import Stack

    for ch in chunks:
        for e, (text, rec) in zip(ch.entries, renderer.records(ch)):
            status = "ok" if isinstance(e, tuple) and isinstance(e[0], Stack) else e.status
            if rec is not None:
                status = rec["status"]
            yield text, rec, status


def _json_text(writer: Any, text: str) -> None:
    """``JsonWriter.write`` for a record that is already JSON text."""
    writer.stream.write("\n" if writer.first else ",\n")
    writer.first = False
    writer.stream.write(text)
