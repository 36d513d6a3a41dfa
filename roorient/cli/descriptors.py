"""The descriptors under the one writer: our own /proc and /dev/fd paths, Unix
sockets, and the streams over a descriptor (``roorient.cli.writer``)."""

from __future__ import annotations

import os
import re
from typing import IO, Any

#: /proc/self/fd/N, /proc/<pid>/fd/N, /proc/thread-self/fd/N, /dev/fd/N
SELF_FD = re.compile(r"^/(?:proc/(?:self|thread-self|\d+)(?:/task/\d+)?|dev)/fd/(\d+)$")


def self_fd(path: str) -> tuple[int | None, bool]:
    """(N when the path is, or links to, one of our own descriptors; whether it is in /proc)."""
    p = os.path.abspath(path)
    in_proc = False
    for _ in range(40):
        m = SELF_FD.match(p)
        if m is not None:
            own = not p.startswith("/proc/") or p.split("/")[2] in (
                "self", "thread-self", str(os.getpid()))
            return (int(m.group(1)) if own else None), True
        if p.startswith("/proc/") or os.path.realpath(os.path.dirname(p)).startswith("/proc/"):
            in_proc = True
        try:
            link = os.readlink(p)
        except OSError:
            break
        p = os.path.normpath(os.path.join(os.path.dirname(p), link))
    return None, in_proc


def connect(path: str) -> int:
    """A descriptor connected to the Unix stream socket at ``path`` (open() cannot)."""
    import socket

    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(path)
    except BaseException:
        sock.close()
        raise
    return sock.detach()


def fdopen(fd: int, binary: bool) -> IO[Any]:
    """The stream over a descriptor: UTF-8 text with "\\n" line ends, or bytes."""
    if binary:
        return os.fdopen(fd, "wb")
    return os.fdopen(fd, "w", encoding="utf-8", newline="\n")


def write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]
