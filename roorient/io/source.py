"""Where the table reader's text comes from: opening a source and decoding its lines.

Part of the one table reader (``roorient.io.table`` re-exports these names): a path or
a stream becomes numbered lines of text.  The first line may carry a UTF-8 BOM; a file
that starts with a UTF-16 BOM (LE or BE) is decoded as it is read (``_recoded``); UTF-16
text without a BOM, a NUL byte and a line longer than ``MAX_LINE`` are refused
(``InputError``); text that is not UTF-8 is read as Latin-1 with one warning.  Lines
are read with a limit, so input without newlines is refused without being held in memory.
"""

from __future__ import annotations

import codecs
import io
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO

from roorient.errors import InputError

MAX_LINE = 1 << 20  # characters; longer lines are refused
_MEASURE = 64 << 20  # how far an over-long line is measured for its message


def open_source(
    source: str | Path | IO[bytes] | IO[str], name: str | None = None
) -> tuple[IO[bytes], str, bool]:
    """A binary stream for a path or a stream, its label for messages, and whether
    the caller owns (must close) it.  Unopenable paths raise ``InputError``."""
    if isinstance(source, (str, Path)):
        label = str(source)
        try:
            return _recoded(open(source, "rb")), label, True  # noqa: SIM115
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
    return _recoded(source), str(label), False  # type: ignore[arg-type]


_UTF16_BOMS = (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)


def _recoded(stream: IO[bytes]) -> IO[bytes]:
    """The stream itself, or, when it starts with a UTF-16 BOM (LE or BE: a spreadsheet's
    'Unicode text'), a stream of the same text as UTF-8, decoded as it is read (the
    BOM dropped; bytes that are no UTF-16 become U+FFFD, which no cell accepts).  A
    stream that can neither peek nor seek is left as it is (``Lines`` then refuses
    UTF-16 text in one line)."""
    head = b""
    peek = getattr(stream, "peek", None)
    try:
        if peek is not None:
            head = peek(2)[:2]
        elif stream.seekable():
            at = stream.tell()
            head = stream.read(2)
            stream.seek(at)
    except (OSError, ValueError, AttributeError):
        return stream
    if head in _UTF16_BOMS:
        return codecs.EncodedFile(stream, "utf-8", "utf-16", "replace")
    return stream


class LongLine(bytes):
    """The first bytes of a line longer than ``MAX_LINE``, with the line's ``size``."""

    size: int


def stream_lines(stream: IO[bytes], head: bytes = b"") -> Iterator[tuple[int, bytes]]:
    """The raw lines of a binary stream (after ``head``, bytes already read from it),
    numbered from 1, each read with a limit: a line longer than ``MAX_LINE`` comes as a
    ``LongLine`` (its first bytes and its size, measured up to ``_MEASURE`` bytes) for
    ``Lines`` to refuse, never whole."""
    number = 0
    partial = b""
    if head:
        lines = split_lines(head)
        if not lines[-1].endswith(b"\n"):
            partial = lines.pop()
        for number, raw in enumerate(lines, start=1):
            yield number, raw
    readline = getattr(stream, "readline", None)
    if readline is None:  # any iterable of lines
        yield from enumerate(stream, start=number + 1)
        return
    while True:
        if partial:
            raw = partial
            if len(raw) <= MAX_LINE:
                raw += readline(MAX_LINE + 1 - len(raw))
            partial = b""
        else:
            raw = readline(MAX_LINE + 1)
        if not raw:
            return
        number += 1
        if len(raw) > MAX_LINE and not raw.endswith(b"\n"):
            size = len(raw)
            while size <= _MEASURE:
                more = readline(1 << 16)
                size += len(more)
                if not more or more.endswith(b"\n"):
                    break
            raw = LongLine(raw)
            raw.size = size
            if size > _MEASURE:
                yield number, raw  # no end in sight: the reader refuses the file
                return
        yield number, raw


def split_lines(data: bytes) -> list[bytes]:
    """Lines as a binary file iterates them: split at b'\\n' only, ends kept."""
    if not data:
        return []
    parts = data.split(b"\n")
    last = parts.pop()
    out = [p + b"\n" for p in parts]
    if last:
        out.append(last)
    return out


class BadLine(str):
    """A line that is no text (a NUL byte, or too long), in place of its text, with its
    ``raw`` bytes (of an over-long line the first ones): the reader fails the group named
    on it, or both groups beside it when its id cannot be read (``roorient.io.table``)."""

    message: str
    raw: bytes


def line_problem(raw: bytes) -> str | None:
    """Why a raw line is no CSV text (a NUL byte, longer than ``MAX_LINE``), or None."""
    if b"\x00" in raw:
        return "found a NUL byte: this looks like a binary file; expected a CSV text file"
    size = getattr(raw, "size", len(raw))
    if size > MAX_LINE:
        length = f"over {_MEASURE}" if size > _MEASURE else str(size)
        return f"line is {length} bytes long; expected a CSV row of at most {MAX_LINE}"
    return None


def recode(data: bytes) -> bytes:
    """Bytes read whole (``roorient plot``): UTF-16 text with a BOM as UTF-8, as
    ``open_source`` decodes a stream; other bytes as they are."""
    if data[:2] in _UTF16_BOMS:
        return data.decode("utf-16", errors="replace").encode("utf-8", errors="replace")
    return data


def _utf16_without_bom(raw: bytes) -> bool:
    """Whether a first line looks like UTF-16 text without a BOM: ASCII characters with
    a NUL byte beside each (every other byte NUL)."""
    if b"\x00" not in raw[:64]:
        return False
    body = raw.rstrip(b"\r\n\x00")[:256]
    if len(body) < 4:
        return False
    half = len(body) // 2
    return body[1::2].count(0) >= 0.9 * half or body[0::2].count(0) >= 0.9 * half


class Lines:
    """Decoded lines (without their line end) of numbered raw lines, with the numbers.

    A line that is no text raises ``InputError`` (the file is not a text file), unless
    ``tolerant`` is set (the data rows of a parallax file): then it comes as a
    ``BadLine``.  A line without end (over ``_MEASURE`` bytes) always raises."""

    def __init__(self, numbered: Iterable[tuple[int, bytes]], source: str) -> None:
        self.numbered = numbered
        self.source = source
        self.warnings: list[str] = []
        self.tolerant = False
        self._latin1_warned = False

    @classmethod
    def of_stream(cls, stream: IO[bytes], source: str) -> Lines:
        return cls(stream_lines(stream), source)

    def __iter__(self) -> Iterator[tuple[int, str]]:
        for number, raw in self.numbered:
            if number == 1 and raw.startswith(b"\xef\xbb\xbf"):
                size = getattr(raw, "size", None)
                raw = raw[3:]
                if size is not None:
                    raw = LongLine(raw)
                    raw.size = size - 3
            if number == 1 and (raw.startswith((b"\xff\xfe", b"\xfe\xff"))
                                or _utf16_without_bom(raw)):
                # a BOM here: a stream that could not be peeked (``_recoded``)
                what = "" if raw.startswith((b"\xff\xfe", b"\xfe\xff")) else " without a BOM"
                raise InputError(
                    f"the file is UTF-16 text{what} (a spreadsheet's 'Unicode text'?); "
                    "expected UTF-8, Latin-1 or UTF-16 with a BOM: save it as 'CSV UTF-8'",
                    source=self.source, line=1,
                )
            problem = line_problem(raw) if b"\x00" in raw or len(raw) > MAX_LINE else None
            if problem is not None:
                if not self.tolerant or getattr(raw, "size", 0) > _MEASURE:
                    raise InputError(problem, source=self.source, line=number)
                bad = BadLine()
                bad.message = problem
                bad.raw = raw
                yield number, bad
                continue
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
