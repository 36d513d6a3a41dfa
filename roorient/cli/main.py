"""The ``roorient`` command group.

Commands are imported only when they run (``LazyGroup``), so that a single
``roorient adjust`` call starts about as fast as ``import numpy``.
Errors raised by the library become one line on stderr and an exit code:
0 all good, 1 some model failed, 2 usage or unreadable input or an output that
cannot be written, 70 a bug of ours, 130 interrupted (Ctrl-C), 143 SIGTERM,
129 SIGHUP.  A reader of stdout that goes away (``| head``) ends the run quietly
with 0.  No traceback unless ``--debug`` (given before the command); with it the
traceback comes first and the exit code stays the documented one.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

import click

from roorient import __version__
from roorient.cli import settings
from roorient.cli.settings import error

#: command name -> "module:attribute"
COMMANDS: dict[str, str] = {
    "absolute": "roorient.cli.absolute:absolute",
    "adjust": "roorient.cli.adjust:adjust",
    "bundle": "roorient.cli.bundle:bundle",
    "design": "roorient.cli.design:design",
    "simulate": "roorient.cli.simulate:simulate",
    "strip": "roorient.cli.strip_command:strip",
    "orient": "roorient.cli.orient:orient",
    "plot": "roorient.cli.plot:plot",
    "interior": "roorient.cli.interior:interior",
    "refine": "roorient.cli.refine:refine",
}


class LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = COMMANDS.get(cmd_name)
        if target is None:
            return None
        module, attr = target.split(":")
        cmd: click.Command = getattr(importlib.import_module(module), attr)
        return cmd


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="roorient")
@click.option("--debug", is_flag=True, help="Show a traceback for errors (for bug reports).")
@click.pass_context
def cli(ctx: click.Context, debug: bool) -> None:
    """Relative orientation of stereo models from measured y-parallaxes.

    Jochmann's observation equation (1) about the diagonalising rotation
    centre, solved by least squares, with mean square errors and reliability.
    """
    ctx.ensure_object(dict)
    ctx.obj["debug"] = debug


def _debug_requested(args: list[str]) -> bool:
    """``--debug`` among the group's options (before the command name)."""
    for arg in args:
        if arg == "--debug":
            return True
        if not arg.startswith("-"):
            return False
    return False


def _fail(message: str, code: int, debug: bool) -> None:
    """One line on stderr (after the traceback under --debug) and the documented exit code."""
    if debug:
        import traceback

        traceback.print_exc()
    error(message)
    sys.exit(code)


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised where the program is, as Ctrl-C raises KeyboardInterrupt.

    A ``BaseException`` so that it unwinds like Ctrl-C: every ``with Output``
    on the way removes its temporary file and keeps the old target.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum: int, frame: Any) -> None:
    raise Terminated(signum)


@contextmanager
def _signals() -> Iterator[None]:
    """SIGTERM and SIGHUP unwind like SIGINT; an ignored signal (nohup) stays ignored."""
    import signal

    saved: list[tuple[int, Any]] = []
    for name in ("SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is None:
            continue
        try:
            if signal.getsignal(sig) == signal.SIG_DFL:
                saved.append((sig, signal.signal(sig, _raise_terminated)))
        except (OSError, ValueError):  # not the main thread
            pass
    try:
        yield
    finally:
        for sig, handler in saved:
            signal.signal(sig, handler)


def _guard_standard_fds() -> None:
    """A closed stdin/stdout/stderr gets /dev/null underneath.

    Python then has ``sys.std*`` None (handled where they are used), and no
    file roorient opens can land on descriptor 0, 1 or 2 by accident.
    """
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            try:
                null = os.open(os.devnull, os.O_RDWR)
            except OSError:
                return
            if null != fd:
                os.dup2(null, fd)
                os.close(null)
    if sys.stdin is None:
        sys.stdin = open(os.devnull, encoding="utf-8")  # noqa: SIM115 -- lives with the process


def _quiet_stdout() -> None:
    """The reader of stdout went away: what is still buffered goes to /dev/null."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (AttributeError, OSError, ValueError):
        pass


def _closed_early() -> NoReturn:
    """The exit of a run whose stdout closed early (``| head``): 1 when a model, photo,
    pair or point failed before (``settings.failed``), else 0."""
    _quiet_stdout()
    sys.exit(1 if settings.failures() else 0)


@contextmanager
def _numeric_warnings(debug: bool) -> Iterator[None]:
    """numpy's RuntimeWarnings (overflow, invalid value) as one line each, without the
    source path and the code line, once per message; under --debug as Python shows them."""
    import warnings

    shown: set[str] = set()

    def show(message: Any, category: Any, *args: Any, **kwargs: Any) -> None:
        text = str(message)
        if text not in shown:
            shown.add(text)
            from roorient.cli.settings import warn

            warn(f"numerical: {text}")

    with warnings.catch_warnings():
        if not debug:
            warnings.simplefilter("default", RuntimeWarning)
            warnings.showwarning = show
        yield


#: click >= 8.2 raises this for a group called without a command (older clicks print the
#: help and exit 0 themselves)
_NO_ARGS_IS_HELP: type[click.UsageError] = getattr(click.exceptions, "NoArgsIsHelpError",
                                                   type("_Never", (click.UsageError,), {}))


def main(argv: list[str] | None = None) -> None:
    """Console entry point: run the group and map every error to an exit code."""
    from roorient.cli.writer import StdoutClosed
    from roorient.errors import RoorientError

    args = sys.argv[1:] if argv is None else argv
    settings.reset()
    debug = _debug_requested(args)
    _guard_standard_fds()
    try:
        with _signals(), _numeric_warnings(debug):
            rv: Any = cli.main(args=args, prog_name="roorient", standalone_mode=False)
    except Terminated as exc:
        import signal

        error(f"terminated by {signal.Signals(exc.signum).name}")
        sys.exit(128 + exc.signum)
    except StdoutClosed:
        # the reader of our stdout went away (e.g. `| head`): not an error of ours, but
        # what failed before it still fails the run
        _closed_early()
    except SystemExit as exc:
        if exc.code == 1 and type(sys.stdout).__name__ == "_PacifyFlushWrapper":
            # click met EPIPE on stdout (click.echo) and chose exit 1, which means
            # "a model failed" here: a closed pipe is exit 0 unless something failed
            _closed_early()
        raise
    except click.exceptions.Abort:
        _fail("interrupted", 130, debug)
    except _NO_ARGS_IS_HELP as exc:
        # `roorient` alone: the usage and help as click prints them (stderr, exit 2)
        exc.show()
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        _fail("interrupted", 130, debug)
    except click.ClickException as exc:
        _fail(exc.format_message().replace("\n", " "), exc.exit_code, debug)
    except RoorientError as exc:
        _fail(str(exc).replace("\n", " "), exc.exit_code, debug)
    except BrokenPipeError:
        _closed_early()  # the reader of our stdout went away (e.g. `| head`)
    except MemoryError:
        _fail("out of memory; process the input in smaller parts", 2, debug)
    except Exception as exc:  # a bug of ours: still one line, unless --debug
        _fail(f"internal error: {type(exc).__name__}: {exc} (run with --debug for a traceback "
              "and report it)", 70, debug)
    sys.exit(rv if isinstance(rv, int) else 0)
