"""An output that is one of the inputs: refused before anything is read.

``roorient adjust s2.csv -o s2.csv`` would replace the measurements with the
records.  Every command that reads files and writes ``-o`` calls
``check_output(output, inputs)`` first; the files are compared by ``os.stat``
(device and inode), so symlinks and hard links to an input count.
"""

from __future__ import annotations

import os
import stat
import sys
from collections.abc import Iterable


def check_output(output: str | os.PathLike[str] | None,
                 inputs: Iterable[str | os.PathLike[str] | None]) -> None:
    """A usage error (exit 2) when ``output`` is one of ``inputs``.

    Compared by ``os.stat`` (device and inode), so symlinks and hard links to an
    input count; ``-`` as an input is stdin.  Character devices (a terminal,
    /dev/null) may be read and written at once.  Inputs that do not exist are
    left to the reader, which names them.
    """
    import click

    if output is None or str(output) == "-":
        return
    try:
        target = os.stat(output)
    except (OSError, ValueError):
        return  # a new file (or an unwritable one: the writer says why)
    if stat.S_ISCHR(target.st_mode):
        return
    for path in inputs:
        if path is None:
            continue
        try:
            if str(path) == "-":
                if sys.stdin is None:
                    continue
                st = os.fstat(sys.stdin.fileno())
            else:
                st = os.stat(path)
        except (OSError, ValueError, AttributeError):
            continue
        if (st.st_dev, st.st_ino) == (target.st_dev, target.st_ino):
            if str(path) == "-":
                same = " (stdin reads it)"
            elif str(path) == str(output):
                same = ""
            else:
                same = f" (the same file as {path})"
            raise click.UsageError(f"the output {output} is one of the inputs{same}; "
                                   "expected another file for the output (the input is left "
                                   "as it is)")
