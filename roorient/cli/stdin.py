"""``-`` as an input path: standard input, read once.

``source(path)`` is what a reader of ``roorient.io`` takes for a path argument: the path
itself, or for ``-`` the bytes of stdin, named ``<stdin>`` in messages.  Standard input
can feed one input of a run only: ``once`` refuses two ``-`` in one command.
"""

from __future__ import annotations

import sys
from typing import IO

import click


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
