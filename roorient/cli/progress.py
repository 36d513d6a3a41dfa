"""A progress line on stderr, only when stderr is a terminal (rich, imported lazily)."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class _Quiet:
    def advance(self, done: int, failed: int = 0) -> None:
        pass


class _Bar:
    def __init__(self, prog: Any, task: Any) -> None:
        self.prog = prog
        self.task = task
        self.done = 0
        self.failed = 0

    def advance(self, done: int, failed: int = 0) -> None:
        self.done += done
        self.failed += failed
        self.prog.update(self.task, completed=self.done,
                             description=f"adjusted {self.done} models, {self.failed} failed")


def _tty(stream: Any) -> bool:
    try:
        return stream is not None and bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


@contextmanager
def progress(enabled: bool | None = None, *, stdout_used: bool = True) -> Iterator[Any]:
    """A bar with ``advance(models, failed)``; a no-op unless stderr is a terminal.

    Not when the records go to stdout and stdout is a terminal too (``stdout_used``):
    the report then shows the progress itself, and the spinner's line on stderr would
    be joined by the first line of the report (``⠋ adjusting 0:00:00model gruber6``).
    """
    if enabled is None:
        enabled = _tty(sys.stderr) and not (stdout_used and _tty(sys.stdout))
    if not enabled:
        yield _Quiet()
        return
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as prog:
        task = prog.add_task("adjusting", total=None)
        bar = _Bar(prog, task)
        yield bar
        prog.update(task, completed=bar.done)
