"""The ``roorient`` command group.

Commands are imported only when they run (``LazyGroup``), so that a single
``roorient adjust`` call starts about as fast as ``import numpy``.
Errors raised by the library become one line on stderr and an exit code:
0 all good, 1 some model failed, 2 usage or unreadable input, 130 interrupted.
No traceback unless ``--debug``.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

import click

from roorient import __version__

#: command name -> "module:attribute"
COMMANDS: dict[str, str] = {
    "adjust": "roorient.cli.adjust:adjust",
    "design": "roorient.cli.design:design",
    "simulate": "roorient.cli.simulate:simulate",
    "orient": "roorient.cli.orient:orient",
    "plot": "roorient.cli.plot:plot",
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


def error(message: str) -> None:
    """One line on stderr."""
    click.echo(f"roorient: error: {message}", err=True)


def main(argv: list[str] | None = None) -> None:
    """Console entry point: run the group and map every error to an exit code."""
    from roorient.errors import RoorientError

    args = sys.argv[1:] if argv is None else argv
    debug = "--debug" in args
    try:
        rv: Any = cli.main(args=args, prog_name="roorient", standalone_mode=False)
    except click.exceptions.Abort:
        error("interrupted")
        sys.exit(130)
    except KeyboardInterrupt:
        if debug:
            raise
        error("interrupted")
        sys.exit(130)
    except click.ClickException as exc:
        if debug:
            raise
        text = exc.format_message().replace("\n", " ")
        error(text)
        sys.exit(exc.exit_code)
    except RoorientError as exc:
        if debug:
            raise
        error(str(exc).replace("\n", " "))
        sys.exit(exc.exit_code)
    except BrokenPipeError:
        # the reader of our stdout went away (e.g. `| head`): not an error of ours
        try:
            sys.stdout = None
        finally:
            sys.exit(0)
    except MemoryError:
        if debug:
            raise
        error("out of memory; process the input in smaller parts")
        sys.exit(2)
    except Exception as exc:  # a bug of ours: still one line, unless --debug
        if debug:
            raise
        error(f"internal error: {type(exc).__name__}: {exc} (run with --debug for a traceback "
              "and report it)")
        sys.exit(70)
    sys.exit(rv if isinstance(rv, int) else 0)
