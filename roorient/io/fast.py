"""The fast, chunked path of the table reader for big strip files.

``roorient.io.parallax.read_models`` reads every parallax file through ``read_blocks``.
The careful row-by-row reader (``roorient.io.careful``) defines what a file means and
every message; this path reads a large file in chunks of bytes and parses a *clean*
chunk with numpy (``roorient.io.clean_chunk``); a chunk with anything unusual in it is
handed to the careful reader instead, with the file's own line numbers, so messages
and line numbers are exactly the careful reader's.  Both use the rules of
``roorient.io.table`` (blank rows, magnitudes, ids, duplicates, the base, sigma) and
one record of the models seen (``roorient.io.seen.SeenIds``).

How a file is read:

* the preamble (metadata lines and the header) and the first small chunk
  always go through the careful reader: it validates the header, reports
  unknown columns and raises the whole-file errors;
* the rest is cut into chunks of about ``CHUNK_BYTES`` at *model
  boundaries* (the trailing rows of the last model move on to the next
  chunk), so no model straddles two chunks; a model larger than a chunk
  makes that chunk larger.  A row that is no data (blank, a comment, bare
  delimiters: ``table.data_fields``) is no boundary;
* a clean chunk becomes a ``ParsedBlock``, any other one ``ParsedModel`` objects.

Only files delimited by ``,`` with a ``model`` column take the fast path; any
other file is read by the careful reader from start to end.  Peak memory is a
few chunks, whatever the number of models.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from itertools import chain
from typing import IO

from roorient.errors import InputError
from roorient.io import table
from roorient.io.blocks import CHUNK_END, MAX_ID, ChunkEnd, ParsedBlock
from roorient.io.careful import ParsedModel, default_model_name, read_careful
from roorient.io.clean_chunk import FastHeader, parse_clean
from roorient.io.kinds import PARALLAX
from roorient.io.seen import SeenIds

__all__ = ["CHUNK_BYTES", "CHUNK_END", "FIRST_BYTES", "MAX_ID", "ChunkEnd", "ParsedBlock",
           "read_blocks"]

#: bytes per chunk after the first
CHUNK_BYTES = 4 << 20
#: bytes of the first chunk (read carefully)
FIRST_BYTES = 64 << 10


def _fast_header(preamble: list[bytes], label: str) -> FastHeader | None:
    """The header when the file may take the fast path, else None (the careful reader
    then reads the whole file and gives its messages)."""
    try:
        for raw in preamble:
            raw.decode("utf-8")
        lines = table.Lines(enumerate(preamble, start=1), label)
        pre = table.read_preamble(iter(lines))
        if pre.header is None or '"' in pre.header_text or pre.delim != ",":
            return None
        header = table.resolve_header(PARALLAX, pre, label, [])
        header.require()
        base = table.meta_float(pre, "base", label)
        height = table.meta_float(pre, "height", label)
    except (UnicodeDecodeError, InputError):
        return None
    i_model = header.col("model")
    if i_model is None:
        return None
    return FastHeader(
        ncols=header.ncols, i_model=i_model, i_point=header.col("point"),
        numeric=header.numeric, default_name=default_model_name(pre, label),
        base=None if "base" in header.index else base, height=height,
        unit=pre.meta.get("unit", "unspecified"), meta=pre.meta, shifts=header.shifts,
    )


def _preamble(buf: bytes) -> int | None:
    """Offset just after the header line in ``buf``, or None if it is not in there
    (or the preamble is unreadable: the careful reader then says why)."""
    raw = table.split_lines(buf)
    try:
        pre = table.read_preamble(iter(table.Lines(enumerate(raw, start=1), "")))
    except InputError:
        return None
    if pre.header is None or not raw[pre.header_line - 1].endswith(b"\n"):
        return None
    return sum(len(r) for r in raw[:pre.header_line])


def read_blocks(
    stream: IO[bytes], label: str, sink: list[str], *, chunk_bytes: int | None = None,
    first_bytes: int | None = None,
) -> Iterator[ParsedBlock | ParsedModel | ChunkEnd]:
    """Yield ``ParsedBlock`` (clean chunks) and ``ParsedModel`` (the rest), in file order,
    with ``CHUNK_END`` after the models of each carefully read chunk.  ``chunk_bytes``
    and ``first_bytes`` replace ``CHUNK_BYTES`` and ``FIRST_BYTES`` (tests use small ones)."""
    size = chunk_bytes or CHUNK_BYTES
    first_size = first_bytes or FIRST_BYTES
    read = getattr(stream, "read", None)
    if read is None:
        yield from read_careful(table.stream_lines(stream), label, sink)
        return
    buf: bytes = read(first_size)
    hend = _preamble(buf)
    while hend is None and buf:
        more = read(first_size)
        if not more:
            break
        buf += more
        hend = _preamble(buf)
        if len(buf) > 4 * first_size and hend is None:
            break
    head = None
    if hend is not None and not buf.startswith((b"\xff\xfe", b"\xfe\xff")):
        preamble = table.split_lines(buf[:hend])
        head = _fast_header(preamble, label)
    if head is None or hend is None:
        yield from read_careful(table.stream_lines(stream, buf), label, sink)
        return
    yield from _Chunked(stream, label, sink, head, preamble, buf[hend:], size).run(first_size)


class _Chunked:
    def __init__(self, stream: IO[bytes], label: str, sink: list[str], head: FastHeader,
                 preamble: list[bytes], rest: bytes, size: int) -> None:
        self.stream = stream
        self.label = label
        self.sink = sink
        self.head = head
        self.preamble = preamble
        self.header_line = len(preamble)
        self.pending = rest
        self.size = size
        self.seen = SeenIds()
        self.latin1_warned = False
        self.careful_read = False  # the first chunk went through the careful reader
        self._same_upto = 0  # pending[:this] is known to hold one model only
        self._same_id: str | None = None

    # -- cutting the stream into chunks of whole models ---------------------------------
    def _model_of(self, raw: bytes) -> str | None:
        """The model id of a raw line, None for a line that is no data row.  A line that
        is no text goes with the model named on it (``table.bad_row_group``), or where
        that id cannot be read with the rows before it (the careful reader then fails
        the models on both sides: ``SeenIds.pending`` carries it to the next chunk)."""
        if table.line_problem(raw) is not None:
            return table.bad_row_group(raw, self.head.i_model, ",", self.head.default_name)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")
        fields = table.data_fields(text.rstrip("\r\n"), ",")
        if fields is None:
            return None
        while len(fields) > self.head.ncols and fields[-1] == "":
            fields.pop()
        i = self.head.i_model
        if i < len(fields) and fields[i] != "":
            return fields[i]
        return self.head.default_name

    def _cut(self) -> int | None:
        """Offset in ``pending`` of the first row of the last model, or None.

        The lines that are no data rows between two models (blank, comments, bare
        delimiters, lines that are no text) stay with the model before them."""
        data = self.pending
        end = data.rfind(b"\n") + 1
        if end == 0:
            return None
        last: str | None = None
        pos = end
        start = end  # the first row of model ``last`` met so far
        stop = self._same_upto
        while pos > stop:
            s = data.rfind(b"\n", 0, pos - 1) + 1
            mid = self._model_of(data[s:pos])
            if mid is not None:
                if last is None:
                    last = mid
                elif mid != last:
                    self._same_upto, self._same_id = 0, None
                    return start
                start = s
            pos = s
        if last is None:
            last = self._same_id
        elif self._same_id is not None and last != self._same_id:
            # the new lines hold another model than the run scanned before them
            self._same_upto, self._same_id = 0, None
            return start
        self._same_upto, self._same_id = end, last
        return None

    def _has_data(self, chunk: bytes) -> bool:
        return table.has_data(table.split_lines(chunk), ",")

    def run(self, first_size: int) -> Iterator[ParsedBlock | ParsedModel | ChunkEnd]:
        line0 = self.header_line + 1
        first = True
        eof = False
        want = first_size
        while True:
            if not eof and len(self.pending) < want:
                data = self.stream.read(max(want - len(self.pending), 1 << 16))
                if data:
                    self.pending += data
                    if len(self.pending) - self.pending.rfind(b"\n") - 1 > table.MAX_LINE:
                        # a line over the limit: the careful reader reads the rest, each
                        # line with a limit (an endless line is not held in memory)
                        rest = table.stream_lines(self.stream, self.pending)
                        yield from self._careful(((line0 + k - 1, raw) for k, raw in rest), first)
                        yield CHUNK_END
                        return
                    continue
                eof = True
            if eof:
                chunk, self.pending = self.pending, b""
            else:
                cut = self._cut()
                if cut is None or (first and not self._has_data(self.pending[:cut])):
                    want = len(self.pending) + self.size
                    continue
                chunk, self.pending = self.pending[:cut], self.pending[cut:]
                self._same_upto = max(0, self._same_upto - cut)
            want = self.size
            if chunk or first:
                block = None
                if not first and self.seen.pending is None:  # else the careful reader
                    block = parse_clean(chunk, line0, self.head, self.seen, self.label)
                if block is None:
                    if first or self._has_data(chunk):
                        rows = enumerate(table.split_lines(chunk), start=line0)
                        yield from self._careful(rows, first)
                    yield CHUNK_END
                    line0 += chunk.count(b"\n")
                else:
                    yield block
                    line0 += int(block.offsets[-1])  # a clean chunk: one line per row
                first = False
            if eof:
                return

    # -- the careful reader for one chunk -----------------------------------------------
    def _careful(self, rows: Iterable[tuple[int, bytes]], first: bool) -> Iterator[ParsedModel]:
        """The models of numbered raw rows, read by the careful reader after the preamble."""
        local: list[str] = []
        numbered = chain(enumerate(self.preamble, start=1), rows)
        yield from read_careful(numbered, self.label, local, self.seen)
        header_prefix = f"{self.label}:{self.header_line}:"
        for w in local:
            if not first and w.startswith(header_prefix):
                continue  # header remarks were given with the first chunk
            if "read as Latin-1" in w:
                if self.latin1_warned:
                    continue
                self.latin1_warned = True
            self.sink.append(w)
