"""The fast, chunked path of the CSV reader (``roorient.io.parallax.read_models`` uses it).

The careful line-by-line reader in ``roorient.io.parallax`` is the reference: it defines
what a file means and every error message.  This module reads a large file in
chunks of bytes and parses a *clean* chunk with numpy (``numpy.loadtxt`` for the
numbers, byte arrays for the model and point ids); a chunk with anything
unusual in it is handed to the careful reader instead, with the file's own
line numbers, so messages and line numbers are exactly the careful reader's.

How a file is read:

* the preamble (metadata lines and the header) and the first small chunk
  always go through the careful reader: it validates the header, reports
  unknown columns and raises the whole-file errors;
* the rest is cut into chunks of about ``CHUNK_BYTES`` at *model
  boundaries* (the trailing rows of the last model move on to the next
  chunk), so no model straddles two chunks; a model larger than a chunk
  makes that chunk larger;
* a chunk is "clean" when it is ASCII, holds no quote, ``#``, blank line,
  space or control character other than the newline, every row has exactly the header's number
  of commas, the ids are short (<= ``MAX_ID`` bytes) and non-empty, every
  number parses and is finite and below ``io.MAX_MAGNITUDE`` in magnitude,
  sigma/weight are positive, a base column is constant within each model,
  point ids are unique within each model, and no model id of the chunk was
  seen before (a model appearing again after other models is the careful
  reader's failed block "appears again ... not merged").  Anything else: the
  careful reader parses that chunk.

Only files delimited by ``,`` with a ``model`` column take the fast path; any
other file is read by the careful reader from start to end.  Peak memory is a
few chunks, whatever the number of models.
"""

from __future__ import annotations

import io as _stdio
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import IO, Any

import numpy as np

from roorient.io import parallax as rio
from roorient.io.parallax import ParsedModel

#: bytes per chunk after the first
CHUNK_BYTES = 4 << 20
#: bytes of the first chunk (read carefully)
FIRST_BYTES = 64 << 10
#: longest model or point id the fast path handles (bytes)
MAX_ID = 48


@dataclass(frozen=True)
class ParsedBlock:
    """Consecutive complete models read by the fast path, as columns.

    Rows of model ``i`` are ``offsets[i]:offsets[i + 1]``; row ``r`` of the
    block is line ``line0 + r`` of the file (a clean chunk has no blank or
    comment lines).  ``points`` are the point ids as bytes (None when the file
    has no point column: then the ids are 1, 2, ... within each model).
    """

    source: str
    names: list[str]
    offsets: np.ndarray
    line0: int
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray | None
    py: np.ndarray
    sigma: np.ndarray | None
    weight: np.ndarray | None
    base: np.ndarray | None  # (M,) from a base column, else None
    base_meta: float | None
    height: float | None
    unit: str
    chunk: bytes = b""  # the chunk's text, for the point ids
    point_span: tuple[np.ndarray, np.ndarray] | None = None  # byte offsets of point ids
    meta: dict[str, str] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.names)

    @property
    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)

    def point_ids(self, i: int) -> tuple[str, ...]:
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        if self.point_span is None:
            return tuple(str(k + 1) for k in range(b - a))
        s, e = self.point_span[0][a:b].tolist(), self.point_span[1][a:b].tolist()
        text = self.chunk
        return tuple(text[p:q].decode("ascii") for p, q in zip(s, e))

    def point_array(self) -> np.ndarray | None:
        """All point ids of the block as a fixed-width bytes array (None: no point column)."""
        if self.point_span is None:
            return None
        a = np.frombuffer(self.chunk + bytes(8), dtype=np.uint8)
        out = _padded(a, *self.point_span, limit=None)
        assert out is not None
        return out

    def model(self, i: int) -> ParsedModel:
        """Model ``i`` as the careful reader would have given it."""
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])

        def cut(arr: np.ndarray | None) -> np.ndarray | None:
            return None if arr is None else arr[a:b]

        base = float(self.base[i]) if self.base is not None else self.base_meta
        return ParsedModel(
            name=self.names[i], source=self.source, points=self.point_ids(i),
            x=self.x[a:b], y=self.y[a:b], z=cut(self.z), py=self.py[a:b],
            sigma=cut(self.sigma), weight=cut(self.weight), base=base, height=self.height,
            unit=self.unit, lines=tuple(range(self.line0 + a, self.line0 + b)),
            meta=dict(self.meta),
        )

    def models(self) -> Iterator[ParsedModel]:
        for i in range(len(self.names)):
            yield self.model(i)


class ChunkEnd:
    """Marks the end of the models of one carefully read chunk (``read_blocks`` only),
    so that a consumer can process them without waiting for more input."""

    def __repr__(self) -> str:
        return "CHUNK_END"


CHUNK_END = ChunkEnd()


class _Numbered:
    """Lines for the careful reader: the preamble, then one chunk, with file line numbers."""

    def __init__(self, preamble: list[bytes], chunk: bytes, line0: int) -> None:
        self.preamble = preamble
        self.chunk = chunk
        self.line0 = line0

    def numbered(self) -> Iterator[tuple[int, bytes]]:
        yield from enumerate(self.preamble, start=1)
        yield from enumerate(_split_lines(self.chunk), start=self.line0)

    def __iter__(self) -> Iterator[bytes]:  # pragma: no cover - the reader uses numbered()
        return (raw for _, raw in self.numbered())


class _Rest:
    """A stream with some bytes already read put back in front (for the careful reader)."""

    def __init__(self, head: bytes, stream: IO[bytes]) -> None:
        self.head = head
        self.stream = stream

    def __iter__(self) -> Iterator[bytes]:
        if not self.head.endswith(b"\n"):
            # the head ends inside a line: complete it from the stream
            tail = self.stream.readline()
            data = self.head + tail
        else:
            data = self.head
        yield from _split_lines(data)
        yield from self.stream


def _split_lines(data: bytes) -> list[bytes]:
    """Lines as a binary file iterates them: split at b'\\n' only, ends kept."""
    if not data:
        return []
    parts = data.split(b"\n")
    last = parts.pop()
    out = [p + b"\n" for p in parts]
    if last:
        out.append(last)
    return out


@dataclass
class _Layout:
    """What the fast path needs to know of the header."""

    ncols: int
    i_model: int
    i_point: int | None
    numeric: list[tuple[str, int]]
    default_name: str


def _layout(preamble_lines: list[bytes], label: str) -> _Layout | None:
    """The header's layout when the file may take the fast path, else None."""
    meta: dict[str, str] = {}
    header: str | None = None
    for raw in preamble_lines:
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            return None
        text = text.lstrip("\ufeff").rstrip("\r\n")
        stripped = text.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            m = rio.META_RE.match(stripped)
            if m:
                meta[m.group(1).lower()] = m.group(2)
            continue
        header = stripped
    if header is None or '"' in header or rio._detect_delimiter(header) != ",":
        return None
    names = rio._split(header, ",")
    while names and names[-1] == "":
        names.pop()
    columns: dict[str, int] = {}
    for i, raw_name in enumerate(names):
        canon = rio.ALIASES.get(raw_name.lower().replace(" ", "_"))
        if canon is None:
            continue
        if canon in columns:
            return None
        columns[canon] = i
    if "model" not in columns or any(c not in columns for c in ("x", "y", "py")):
        return None
    numeric = [(c, columns[c]) for c in rio.NUMERIC if c in columns]
    default_name = meta.get("model", _stem(label))
    return _Layout(len(names), columns["model"], columns.get("point"), numeric, default_name)


def _stem(label: str) -> str:
    from pathlib import Path

    return Path(label).stem if label != "<stream>" else "model"


def _preamble(buf: bytes) -> int | None:
    """Offset just after the header line in ``buf``, or None if it is not in there."""
    pos = 0
    start = 3 if buf.startswith(b"\xef\xbb\xbf") else 0
    pos = start
    while True:
        end = buf.find(b"\n", pos)
        if end < 0:
            return None
        line = buf[pos:end].strip()
        if line and not line.startswith(b"#"):
            return end + 1
        pos = end + 1


def read_models(stream: IO[bytes], label: str, sink: list[str]) -> Iterator[ParsedModel]:
    """Yield ``ParsedModel`` objects, exactly as ``roorient.io.parallax._read`` would."""
    for item in read_blocks(stream, label, sink):
        if isinstance(item, ParsedBlock):
            yield from item.models()
        elif not isinstance(item, ChunkEnd):
            yield item


def read_blocks(
    stream: IO[bytes], label: str, sink: list[str], *, chunk_bytes: int | None = None
) -> Iterator[ParsedBlock | ParsedModel | ChunkEnd]:
    """Yield ``ParsedBlock`` (clean chunks) and ``ParsedModel`` (the rest), in file order,
    with ``CHUNK_END`` after the models of each carefully read chunk."""
    size = chunk_bytes or CHUNK_BYTES
    read = getattr(stream, "read", None)
    if read is None:
        yield from rio._read(stream, label, sink)
        return
    buf: bytes = read(FIRST_BYTES)
    hend = _preamble(buf)
    while hend is None and buf:
        more = read(FIRST_BYTES)
        if not more:
            break
        buf += more
        hend = _preamble(buf)
        if len(buf) > 4 * FIRST_BYTES and hend is None:
            break
    layout = None
    if hend is not None and not buf.startswith((b"\xff\xfe", b"\xfe\xff")):
        preamble = _split_lines(buf[:hend])
        layout = _layout(preamble, label)
    if layout is None or hend is None:
        yield from rio._read(_Rest(buf, stream), label, sink)  # type: ignore[arg-type]
        return
    yield from _Chunked(stream, label, sink, layout, preamble, buf[hend:], size).run()


class _Chunked:
    def __init__(self, stream: IO[bytes], label: str, sink: list[str], layout: _Layout,
                 preamble: list[bytes], rest: bytes, size: int) -> None:
        self.stream = stream
        self.label = label
        self.sink = sink
        self.layout = layout
        self.preamble = preamble
        self.header_line = len(preamble)
        self.pending = rest
        self.size = size
        self.seen = SeenIds()
        self.latin1_warned = False
        self.meta: dict[str, Any] | None = None  # base/height/unit/meta from the careful read
        self._same_upto = 0  # pending[:this] is known to hold one model only
        self._same_id: str | None = None

    # -- cutting the stream into chunks of whole models ---------------------------------
    def _model_of(self, raw: bytes) -> str | None:
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")
        stripped = text.rstrip("\r\n").strip()
        if not stripped or stripped.startswith("#"):
            return None
        fields = rio._split(text.rstrip("\r\n"), ",")
        while len(fields) > self.layout.ncols and fields[-1] == "":
            fields.pop()
        i = self.layout.i_model
        if i < len(fields) and fields[i] != "":
            return fields[i]
        return self.layout.default_name

    def _cut(self) -> int | None:
        """Offset in ``pending`` after the last line of the last-but-one model, or None."""
        data = self.pending
        end = data.rfind(b"\n") + 1
        if end == 0:
            return None
        last: str | None = None
        pos = end
        stop = self._same_upto
        while pos > stop:
            s = data.rfind(b"\n", 0, pos - 1) + 1
            mid = self._model_of(data[s:pos])
            if mid is not None:
                if last is None:
                    last = mid
                elif mid != last:
                    self._same_upto, self._same_id = 0, None
                    return pos
            pos = s
        if last is None:
            last = self._same_id
        elif self._same_id is not None and last != self._same_id:
            # the new lines hold another model than the run scanned before them
            self._same_upto, self._same_id = 0, None
            return stop
        self._same_upto, self._same_id = end, last
        return None

    def run(self) -> Iterator[ParsedBlock | ParsedModel | ChunkEnd]:
        line0 = self.header_line + 1
        first = True
        eof = False
        want = FIRST_BYTES
        while True:
            if not eof and len(self.pending) < want:
                data = self.stream.read(max(want - len(self.pending), 1 << 16))
                if data:
                    self.pending += data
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
                block = None if first else self._fast(chunk, line0)
                if block is None:
                    yield from self._careful(chunk, line0)
                    yield CHUNK_END
                    line0 += chunk.count(b"\n")
                else:
                    yield block
                    line0 += int(block.offsets[-1])  # a clean chunk: one line per row
                first = False
            if eof:
                return

    @staticmethod
    def _has_data(chunk: bytes) -> bool:
        for raw in _split_lines(chunk):
            s = raw.strip()
            if s and not s.startswith(b"#"):
                return True
        return False

    # -- the careful reader for one chunk -----------------------------------------------
    def _careful(self, chunk: bytes, line0: int) -> Iterator[ParsedModel]:
        first = self.meta is None
        if not first and not self._has_data(chunk):
            return
        local: list[str] = []
        source = _Numbered(self.preamble, chunk, line0)
        for m in rio._read(source, self.label, local):  # type: ignore[arg-type]
            start = _first_line(m)
            before = self.seen.get(m.name)
            if before is not None and not first:
                m = replace(
                    m, error=(
                        f"model '{m.name}' appears again after other models (its first rows "
                        f"start at line {before}); expected the rows of a model to "
                        "be contiguous, so this block is not merged"
                    ), error_line=start,
                )
            elif before is None and start is not None:
                self.seen.add(m.name, start)
            if self.meta is None:
                self.meta = {"base": m.base if "base" not in dict(self.layout.numeric) else None,
                             "height": m.height, "unit": m.unit, "meta": m.meta}
            yield m
        header_prefix = f"{self.label}:{self.header_line}:"
        for w in local:
            if not first and w.startswith(header_prefix):
                continue  # header remarks were given with the first chunk
            if "read as Latin-1" in w:
                if self.latin1_warned:
                    continue
                self.latin1_warned = True
            self.sink.append(w)

    # -- the fast path ------------------------------------------------------------------
    def _fast(self, chunk: bytes, line0: int) -> ParsedBlock | None:
        if self.meta is None or not chunk.endswith(b"\n") or chunk.startswith(b"\n"):
            return None
        if not chunk.isascii() or any(c in chunk for c in _FORBIDDEN):
            return None
        lay = self.layout
        size = len(chunk)
        a = np.frombuffer(chunk + bytes(_PAD), dtype=np.uint8)
        nl = np.flatnonzero(a[:size] == 10)
        nrows = nl.size
        if np.count_nonzero(a[:size] < 32) != nrows:
            return None  # a control character other than the newline (the careful reader
            # strips some of them from fields)
        lengths = np.diff(nl, prepend=-1)
        if np.any(lengths == 1) or int(lengths.max()) > rio.MAX_LINE:
            return None  # a blank line, or a line too long
        starts = np.empty_like(nl)
        starts[0] = 0
        starts[1:] = nl[:-1] + 1
        cols = [c for _, c in lay.numeric]
        pkeys: np.ndarray | None = None
        if lay.i_model == 0 and lay.i_point in (None, 1) and max(cols) == lay.ncols - 1:
            # every row has >= ncols fields (loadtxt reads the last column below), so the
            # total number of commas shows that every row has exactly ncols
            if chunk.count(b",") != nrows * (lay.ncols - 1):
                return None
            got = _word(a, starts)
            if got is None:
                return None
            ids, id_len = got
            pspan = None
            if lay.i_point == 1:
                p0 = starts + id_len + 1
                got = _word(a, p0)
                if got is None:
                    return None
                pspan = (p0, p0 + got[1])
                pkeys = got[0]
            id_span = (starts, starts + id_len)
        else:
            flat = np.flatnonzero((a[:size] == 44) | (a[:size] == 10))
            if flat.size != nrows * lay.ncols:
                return None
            sep = flat.reshape(-1, lay.ncols)
            if not np.array_equal(sep[:, -1], nl):
                return None
            fstart = np.empty_like(sep)
            fstart[:, 0] = starts
            fstart[:, 1:] = sep[:, :-1] + 1
            id_span = (fstart[:, lay.i_model], sep[:, lay.i_model])
            ids_s = _padded(a, *id_span)
            if ids_s is None:
                return None
            ids = ids_s
            pspan = None
            if lay.i_point is not None:
                pspan = (fstart[:, lay.i_point], sep[:, lay.i_point])
                pkeys = _padded(a, *pspan)
                if pkeys is None:
                    return None
        bound = np.flatnonzero(ids[1:] != ids[:-1]) + 1
        offsets = np.concatenate(([0], bound, [nrows]))
        first = offsets[:-1]
        s0, e0 = id_span[0][first].tolist(), id_span[1][first].tolist()
        names = [chunk[s:e].decode("ascii") for s, e in zip(s0, e0)]
        seen = self.seen
        if len(set(names)) != len(names) or seen.any_of(ids[first]):
            return None
        if pspan is not None and pkeys is not None and _duplicates(pkeys, offsets):
            return None
        try:
            values = np.loadtxt(_stdio.BytesIO(chunk), delimiter=",", usecols=cols,
                                comments=None, quotechar=None, dtype=float, ndmin=2)
        except ValueError:
            return None
        if values.shape != (nrows, len(cols)):
            return None
        if not np.all(np.abs(values) <= rio.MAX_MAGNITUDE):  # also false for NaN
            return None
        col = {c: np.ascontiguousarray(values[:, k]) for k, (c, _) in enumerate(lay.numeric)}
        for key in ("sigma", "weight"):
            if key in col and not np.all(col[key] > 0):
                return None
        base = None
        if "base" in col:
            b = col["base"]
            if np.any(b != np.repeat(b[first], np.diff(offsets))):
                return None
            base = b[first].copy()
        seen.add_many(ids[first], line0 + first)
        meta = self.meta
        return ParsedBlock(
            source=self.label, names=names, offsets=offsets, line0=line0,
            x=col["x"], y=col["y"], z=col.get("z"), py=col["py"],
            sigma=col.get("sigma"), weight=col.get("weight"),
            base=base, base_meta=meta["base"], height=meta["height"], unit=meta["unit"],
            chunk=chunk if pspan is not None else b"",
            point_span=pspan, meta=meta["meta"],
        )


_FORBIDDEN = (b'"', b"#", b" ")
_PAD = 64  # padding bytes after a chunk, for the id windows (ids up to 63 bytes)


def _word(a: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The field at ``start`` (ending at the next comma) as a comparable key, and its length.

    Keys are uint64 for fields of up to 7 bytes, else fixed-width bytes of up to
    ``_PAD - 1``.  None when a field is empty, longer, or ends at a newline.
    ``a`` must have ``_PAD`` padding bytes at its end.
    """
    from numpy.lib.stride_tricks import as_strided

    # the usual case: every field of this column has the length of the first one
    first = int(start[0])
    n0 = int(np.argmax(a[first:first + _PAD] == 44))
    if 0 < n0 < _PAD and a[first + n0] == 44:
        window = as_strided(a, shape=(a.size - n0, n0 + 1), strides=(1, 1),
                            writeable=False)[start]
        if np.all(window[:, n0] == 44) and not np.any(window[:, :n0] < 48):
            # bytes below '0' include ',' and '\n' (and no field holds them here); ids
            # made of other characters take the general path below
            keys = np.ascontiguousarray(window[:, :n0]).view(f"S{n0}").ravel()
            return keys, np.full(start.size, n0)

    for width in (8, 16, 32, _PAD):
        window = as_strided(a, shape=(a.size - width + 1, width), strides=(1, 1),
                            writeable=False)[start]
        is_comma = window == 44
        length = np.argmax(is_comma, axis=1)
        if np.all(is_comma[np.arange(length.size), length]):
            break
    else:
        return None  # no comma within _PAD bytes
    if np.any(length == 0):
        return None  # an empty field
    outside = np.arange(width) >= length[:, None]
    if np.any((window == 10) & ~outside):
        return None
    window = np.where(outside, np.uint8(0), window)
    if width == 8:
        return window.view("<u8").ravel(), length
    return np.ascontiguousarray(window).view(f"S{width}").ravel(), length


class SeenIds:
    """The model ids met so far and the line where each began, compactly.

    Ids are kept as sorted fixed-width byte arrays with their lines (about
    16-30 bytes per model instead of ~150 for a dict of str), so that the check
    "this model appears again" costs little memory on files of millions of
    models.  Ids from the fast path arrive as byte arrays; others are encoded
    as UTF-8.  New ids collect in a small dict that is merged into the arrays.
    """

    def __init__(self) -> None:
        self.runs: list[tuple[np.ndarray, np.ndarray]] = []  # (sorted ids, lines)
        self.recent: dict[bytes, int] = {}

    @staticmethod
    def _key(name: str) -> bytes:
        return name.encode("utf-8")

    def get(self, name: str) -> int | None:
        key = self._key(name)
        if key in self.recent:
            return self.recent[key]
        probe = np.array([key])
        for ids, lines in self.runs:
            i = int(np.searchsorted(ids, probe)[0])
            if i < ids.size and ids[i] == key:
                return int(lines[i])
        return None

    def add(self, name: str, line: int) -> None:
        self.recent[self._key(name)] = line
        if len(self.recent) >= 4096:
            self._flush()

    def any_of(self, ids: np.ndarray) -> bool:
        """Whether any of these ids (a bytes array or uint64 words) was seen."""
        keys = _as_bytes(ids)
        if self.recent and any(k in self.recent for k in keys.tolist()):
            return True
        for run, _ in self.runs:
            i = np.searchsorted(run, keys)
            i[i >= run.size] = run.size - 1
            if np.any(run[i] == keys):
                return True
        return False

    def add_many(self, ids: np.ndarray, lines: np.ndarray) -> None:
        self._flush()
        keys = _as_bytes(ids)
        order = np.argsort(keys, kind="stable")
        self.runs.append((keys[order], np.asarray(lines, dtype=np.int64)[order]))
        self._merge()

    def _flush(self) -> None:
        if self.recent:
            keys = np.array(list(self.recent))
            lines = np.fromiter(self.recent.values(), dtype=np.int64, count=len(self.recent))
            self.recent = {}
            order = np.argsort(keys, kind="stable")
            self.runs.append((keys[order], lines[order]))
            self._merge()

    def _merge(self) -> None:
        # keep few runs: merge the two last while the last is not much smaller
        while len(self.runs) > 1 and self.runs[-1][0].size * 2 >= self.runs[-2][0].size:
            (a, la), (b, lb) = self.runs[-2], self.runs[-1]
            width = max(a.dtype.itemsize, b.dtype.itemsize)
            keys = np.concatenate([a.astype(f"S{width}"), b.astype(f"S{width}")])
            lines = np.concatenate([la, lb])
            order = np.argsort(keys, kind="stable")
            self.runs[-2:] = [(keys[order], lines[order])]


def _as_bytes(ids: np.ndarray) -> np.ndarray:
    """uint64 words of the word path (little-endian, NUL-padded) as a bytes array."""
    if ids.dtype.kind == "S":
        return ids
    return np.ascontiguousarray(ids).astype("<u8").view("S8")


def _first_line(m: ParsedModel) -> int | None:
    cands = [v for v in ((m.lines[0] if m.lines else None), m.error_line) if v is not None]
    return min(cands) if cands else None


def _padded(a: np.ndarray, start: np.ndarray, end: np.ndarray,
            limit: int | None = MAX_ID) -> np.ndarray | None:
    """The fields a[start:end] as a fixed-width bytes array, or None if unsuitable."""
    length = end - start
    if length.size == 0:
        return None
    w = int(length.max())
    if int(length.min()) == 0 or (limit is not None and w > limit):
        return None
    k = np.arange(w)
    idx = start[:, None] + k
    np.minimum(idx, a.size - 1, out=idx)
    mat = a[idx]
    mat[k >= length[:, None]] = 0
    return np.ascontiguousarray(mat).view(f"S{w}").ravel()


def _duplicates(points: np.ndarray, offsets: np.ndarray) -> bool:
    """Whether any model has a point id twice."""
    counts = np.diff(offsets)
    if counts.size and np.all(counts == counts[0]):
        s = np.sort(points.reshape(counts.size, int(counts[0])), axis=1)
        return bool(np.any(s[:, 1:] == s[:, :-1]))
    model = np.repeat(np.arange(counts.size), counts)
    order = np.lexsort((points, model))
    p, m = points[order], model[order]
    return bool(np.any((p[1:] == p[:-1]) & (m[1:] == m[:-1])))
