"""How every command takes its settings, and what a command says on stderr.

``resolve(ctx)`` is the one resolution of every command: for each option,
the flag on the command line, else the environment (``ROORIENT_KEY``), else
``--config FILE`` or ``./roorient.yaml``, else the user config (the last three
merged by ``roorient.cli.config.load_config``), else ``None`` or the option's
default, which leaves the input file's own metadata (``# base:``) and then the
library's default to decide.

``check_mode`` makes a flag that the command cannot use in the current mode a
usage error naming both.  Only flags given on the command line count: a
config file is shared between commands and modes, so a key that does not
apply is simply not used.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import click
from click.core import ParameterSource


class _Run:
    """What this run has reported so far: ``failures`` counts the models, photos, pairs and
    points said to have failed (``error``, ``failed``)."""

    failures = 0


def reset() -> None:
    """A new run (``roorient.cli.main.main``; tests run many in one process)."""
    _Run.failures = 0


def failed() -> None:
    """Note that something of this run failed (its exit code is 1): a run whose stdout
    closes early (``| head``) still exits 1 then (``roorient.cli.main``)."""
    _Run.failures += 1


def failures() -> int:
    """How many failures this run has noted so far (``failed``, ``error``)."""
    return _Run.failures


#: a quoted value this long in a message is cut (``readable``)
LONG_QUOTED = 100


def readable(message: str) -> str:
    """A message with every quoted value over ``LONG_QUOTED`` characters without a space
    in it (a number, an id; never the prose between two quotes) cut to a few dozen,
    saying how long it was (``roorient.errors.shown``): a 5000-character point id
    or number stays one readable line."""
    if len(message) <= LONG_QUOTED:
        return message
    import re

    from roorient.errors import shown

    pattern = "'([^'\\s]{" + str(LONG_QUOTED) + ",})'"  # no space: a value, not prose
    return re.sub(pattern, lambda m: shown(m.group(1)), message)


def error(message: str) -> None:
    """One line on stderr, control characters shown escaped (``output.printable``), long
    quoted values cut (``readable``); a failure of the run (``failed``)."""
    from roorient.cli.output import printable

    failed()
    click.echo(f"roorient: error: {printable(readable(message))}", err=True)


def warn(message: str) -> None:
    """One warning line on stderr, control characters shown escaped, long values cut."""
    from roorient.cli.output import printable

    click.echo(f"roorient: warning: {printable(readable(message))}", err=True)


@dataclass(frozen=True)
class Settings:
    """The resolved value of every parameter of one command run."""

    command: click.Command
    values: dict[str, Any]
    given: frozenset[str]  # the parameters given on the command line
    origin: dict[str, str]  # parameter -> where a config value came from
    notes: tuple[str, ...] = ()  # which config file (and environment) gave settings

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def flag(self, name: str) -> str:
        """How the user writes the parameter ``name``: '--d-prime', 'FILE'."""
        for p in self.command.params:
            if p.name == name:
                if isinstance(p, click.Argument):
                    return p.human_readable_name
                if p.secondary_opts and self.values.get(name) is False:
                    return max(p.secondary_opts, key=len)
                return max(p.opts, key=len)
        raise KeyError(name)


def resolve(ctx: click.Context) -> Settings:
    """flag > environment > --config / ./roorient.yaml > user config > None/default."""
    from roorient.cli.config import load_config

    cfg = load_config(ctx.params.get("config_path"))
    for w in cfg.warnings:
        warn(w)
    values: dict[str, Any] = {}
    given: set[str] = set()
    origin: dict[str, str] = {}
    used: set[str] = set()  # the config keys this run takes
    flagged: dict[str, str] = {}  # config key -> the flag that overrides it
    for p in ctx.command.params:
        name = p.name
        if name is None:
            continue
        value = ctx.params.get(name)
        key = getattr(p, "config_key", None)
        if ctx.get_parameter_source(name) is ParameterSource.COMMANDLINE:
            given.add(name)
            if key is not None and isinstance(p, click.Option):
                flagged[key] = max(p.secondary_opts if p.secondary_opts and value is False
                                   else p.opts, key=len)
        else:
            if key is not None and key in cfg.values:
                value = cfg.values[key]
                origin[name] = cfg.origin[key]
                used.add(key)
        values[name] = value
    notes = config_notes(cfg, used, flagged, ctx.command.name or "roorient")
    for n in notes:
        warn(n)
    return Settings(ctx.command, values, frozenset(given), origin, notes)


def config_notes(cfg: Any, used: set[str], flagged: dict[str, str], command: str
                 ) -> tuple[str, ...]:
    """One line naming the config files read (and the ROORIENT_* variables set), the
    settings this command took from them, those a flag overrode and those it has no use
    for (issue 12: a ``./roorient.yaml`` must not change sigma0 and the base silently)."""
    if not cfg.files and not cfg.origin:
        return ()

    def describe(keys: list[str], label: Any) -> str:
        took = [f"{label(k)} = {cfg.values[k]}" for k in keys if k in used]
        text = ", ".join(took) if took else "no setting used"
        over = [f"{label(k)} by {flagged[k]}" for k in keys if k not in used and k in flagged]
        idle = [label(k) for k in keys if k not in used and k not in flagged]
        if over:
            text += f" (overridden: {', '.join(over)})"
        if idle:
            text += f" (not used by {command}: {', '.join(idle)})"
        return text

    parts = []
    for f in cfg.files:
        mine = [k for k, where in cfg.origin.items() if where == f or where.startswith(f + ":")]
        parts.append(f"config file {f} read: {describe(mine, str)}")
    env = sorted(k for k, where in cfg.origin.items() if where.startswith("ROORIENT_"))
    if env:
        parts.append("from the environment: "
                     + describe(env, lambda k: f"ROORIENT_{k.upper()}"))
    return ("; ".join(parts),)


def check_mode(s: Settings, mode: str, modes: Mapping[str, Iterable[str]],
               common: Iterable[str] = (), *, label: str | None = None) -> None:
    """A flag given on the command line that ``mode`` cannot use is a usage error.

    ``modes`` maps each mode's name (as the user selects it: '--table1', 'a
    layout FILE') to the parameters it uses; ``common`` are used by every mode.
    ``label`` names the current mode in the message (default: ``mode``).
    """
    allowed = set(common) | set(modes[mode])
    for p in s.command.params:
        name = p.name
        if name is None or name not in s.given or name in allowed:
            continue
        flag = s.flag(name)
        where = [m for m, names in modes.items() if name in set(names) and m != flag]
        hint = f"; {flag} is for {' or '.join(where)}" if 0 < len(where) <= 3 else ""
        raise click.UsageError(f"{flag} cannot be used with {label or mode}{hint}")


def adjust_options(s: Settings) -> Any:
    """The ``AdjustOptions`` of the settings (adjust, plot): unset ones keep the library's."""
    from roorient.adjustment.stream import AdjustOptions
    from roorient.cli.options import parse_centre

    kwargs: dict[str, Any] = {}
    for name in ("base", "height", "sigma0", "method", "alpha", "alpha0", "beta", "snoop",
                 "robust", "elements"):
        value = s.values.get(name)
        if value is not None and not (name == "robust" and value == "none"):
            kwargs[name] = value
    centre = s.values.get("centre")
    if centre is not None:
        if kwargs.get("elements") == "independent" and "centre" in s.given:
            raise click.UsageError("--centre is for the dependent elements: the independent "
                                   "ones turn about the projection centres")
        kwargs["centre"] = parse_centre(centre)
    return AdjustOptions(notes=s.notes, **kwargs)


def text_format(s: Settings) -> str:
    """The output format: --format, else the config's, else from -o and the terminal."""
    from roorient.cli.output import choose_format

    return choose_format(s.values.get("fmt") or "auto", s.values.get("output"))


def angle_unit(s: Settings) -> str:
    """The unit of the angles in the output (default rad)."""
    unit: str = s.values.get("angle_unit") or "rad"
    return unit
