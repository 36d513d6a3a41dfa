"""The batch flow of ``roorient adjust``: inputs -> stacked chunks -> records, streamed.

Records are written as each chunk completes (JSON Lines stream out; ``-o FILE``
is replaced atomically at the end).  A failed model gives a failed record and
one line on stderr, and the batch goes on (exit code 1); ``--fail-fast``
stops after the first failed record.  The first chunk is computed before the
output is opened, so that an unreadable single input writes nothing at all.
"""

from __future__ import annotations

import json
from typing import Any

from roorient.adjustment.stream import AdjustOptions


def run_batch(
    files: tuple[str, ...],
    options: AdjustOptions,
    *,
    fmt_name: str,
    output: str | None,
    angle_unit: str,
    residuals: bool,
    fail_fast: bool,
    effects: bool = False,
    summary: bool,
    defaults: tuple[float | None, float | None] = (None, None),
    verbose: bool = False,
) -> int:
    from roorient.adjustment.stream import adjust_chunks
    from roorient.cli import inputs
    from roorient.cli.output import CsvWriter, JsonWriter, Output, console
    from roorient.cli.progress import progress
    from roorient.cli.report import flatten, render_adjust
    from roorient.cli.settings import error, warn
    from roorient.cli.writer import write_text
    from roorient.errors import RoorientError
    from roorient.record import SCHEMA
    from roorient.result import FailedModel

    warnings: list[str] = []
    # a base/height from the environment or a config file yields to a manifest entry's own
    sources = inputs.with_defaults(inputs.expand(files, warnings), *defaults)
    # -o must not be one of the inputs (checked before any of them is read)
    out_ctx = Output(output, inputs=[s.path for s in sources])

    def flush_warnings() -> None:
        for w in warnings:
            warn(w)
        warnings.clear()

    chunks = adjust_chunks(inputs.items(sources, warnings), options)
    # the summary needs only the lean fields (statistics.largest_value is the worst test)
    lean = not residuals or summary

    def chunk_records(ch: Any) -> list[tuple[str, Any, bool]]:
        """(json text, the result object or failed model, ok) for each model of a chunk;
        the table and CSV are rendered from the objects, the rest is the records' text."""
        for entry, notes in zip(ch.entries, ch.checks()):  # one line each on stderr
            name = entry.model if isinstance(entry, FailedModel) else \
                entry[0].prepared.names[entry[1]]
            warnings.extend(f"model '{name}': {n}" for n in notes)
        if fmt_name in ("table", "csv") and not summary:
            return [("", r, not isinstance(r, FailedModel)) for r in ch.results()]
        texts = ch.records(angle_unit=angle_unit, residuals=not lean, effects=effects)
        return [(text, e if isinstance(e, FailedModel) else None,
                 not isinstance(e, FailedModel)) for text, e in zip(texts, ch.entries)]

    batches = (chunk_records(ch) for ch in chunks)
    first = next(batches, None)
    failed = 0
    total = 0
    digest = None
    if summary:
        from roorient.adjustment.summary import Summary

        digest = Summary(angle_unit=angle_unit, elements=options.elements)
    with out_ctx as out, progress(stdout_used=output in (None, "-")) as bar:
        writer: Any = None
        con: Any = None
        if digest is not None or fmt_name == "jsonl":
            pass
        elif fmt_name == "json":
            writer = JsonWriter(out, SCHEMA)
        elif fmt_name == "csv":
            writer = CsvWriter(out, lambda res: flatten(res, angle_unit, options.elements))
        else:
            con = console(out)

        def emit(batch: list[tuple[str, Any, bool]]) -> bool:
            """Write one chunk's records; False: stop (--fail-fast)."""
            nonlocal failed, total
            flush_warnings()
            stop = len(batch)
            for k, (_text, bad, ok) in enumerate(batch):
                if not ok:
                    failed += 1
                    error(f"model '{bad.model}' failed: {bad.error}")
                    if fail_fast:
                        stop = k + 1
                        break
            batch = batch[:stop]
            total += len(batch)
            bar.advance(len(batch), sum(not ok for _, _, ok in batch))
            if digest is not None:
                for text, _, _ in batch:
                    digest.add(json.loads(text))
            elif fmt_name == "jsonl":
                for lo in range(0, len(batch), 256):  # small joins: full records are large
                    write_text(out, "\n".join(text for text, _, _ in batch[lo:lo + 256])
                               + "\n")
                out.flush()  # JSON Lines stream out as chunks complete
            elif fmt_name == "json":
                for text, _, _ in batch:
                    _json_text(writer, text)
            else:
                for _, res, _ in batch:
                    if writer is not None:
                        writer.write(res)
                    else:
                        render_adjust(con, res, angle_unit, residuals, verbose=verbose)
            return stop == len(batch) and not (fail_fast and failed)

        try:
            if first is not None and emit(first):
                for batch in batches:
                    if not emit(batch):
                        break
        except RoorientError:
            # a later input is unreadable (exit 2): -o keeps its old target, but
            # what already went to stdout (or a FIFO) is closed so that it stays valid JSON
            if not out_ctx.atomic and isinstance(writer, JsonWriter):
                writer.close()
            raise
        flush_warnings()
        if digest is not None:
            from roorient.cli.strip import write_summary

            write_summary(digest.result(), fmt_name, out)
        elif writer is not None:
            writer.close()
        else:
            out.flush()
        if failed == total:  # exit 1: -o keeps its old target (docs/output.md)
            out_ctx.keep("no model was adjusted")
        elif failed:
            out_ctx.partial(f"{failed} of {total} models failed")
    return 1 if failed else 0


def _json_text(writer: Any, text: str) -> None:
    """``JsonWriter.write`` for a record that is already JSON text."""
    writer.stream.write("\n" if writer.first else ",\n")
    writer.first = False
    writer.stream.write(text)
