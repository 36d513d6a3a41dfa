"""``-`` as an input path: standard input, read once.

``source(path)`` is what a reader of ``roorient.io`` takes for a path argument: the path
itself, or for ``-`` the bytes of stdin, named ``<stdin>`` in messages.  Standard input
can feed one input of a run only: ``once`` refuses two ``-`` in one command.
"""

from __future__ import annotations

import io
import sys
from typing import IO

import click

#: how much of stdin ``with_head`` reads ahead (a preamble and a header fit in it)
HEAD = 1 << 16


def source(path: str) -> tuple[str | IO[bytes], str | None]:
    """(source, name) for a reader: ``-`` is stdin (``<stdin>``), else the path."""
    if path == "-":
        return sys.stdin.buffer, "<stdin>"
    return path, None


def once(**inputs: str | None) -> None:
    """A usage error (exit 2) when more than one of ``inputs`` (flag -> path) is ``-``."""
    dashes = [flag for flag, path in inputs.items() if path == "-"]
    if len(dashes) > 1:
        raise click.UsageError(f"{' and '.join(dashes)} are all '-'; stdin can feed one "
                               "input only: give the others as files")


class _Replay(io.RawIOBase):
    """The bytes already read from a stream, then the rest of it."""

    def __init__(self, head: bytes, rest: IO[bytes]) -> None:
        self.head = head
        self.rest = rest

    def readable(self) -> bool:
        return True

    def readinto(self, b: memoryview) -> int:  # type: ignore[override]
        if self.head:
            n = min(len(b), len(self.head))
            b[:n] = self.head[:n]
            self.head = self.head[n:]
            return n
        data = self.rest.read(len(b))
        b[:len(data)] = data
        return len(data)


def with_head() -> tuple[bytes, IO[bytes]]:
    """The first ``HEAD`` bytes of stdin (fewer at its end) and a stream of all of it,
    those bytes included: a command can look at the header before it picks a reader."""
    stream = sys.stdin.buffer
    head = b""
    while len(head) < HEAD:
        more = stream.read(HEAD - len(head))
        if not more:
            break
        head += more
    return head, io.BufferedReader(_Replay(head, stream))
