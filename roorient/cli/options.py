"""Shared option decorators and the flag > env > config > default resolution."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from roorient.units import ANGLE_UNITS

FORMATS = ("auto", "table", "json", "jsonl", "csv")


def output_options(f: Callable[..., Any]) -> Callable[..., Any]:
    f = click.option(
        "--angle-unit", type=click.Choice(list(ANGLE_UNITS)), default=None,
        help="Unit of the angles in the output (default rad; config key angle_unit).",
    )(f)
    f = click.option(
        "-o", "--output", type=click.Path(dir_okay=False, writable=False), default=None,
        help="Write to FILE (atomically: an existing file is replaced only on success). "
        "'-' is stdout.",
    )(f)
    f = click.option(
        "--format", "fmt", type=click.Choice(FORMATS), default=None,
        help="auto: a table on a terminal, JSON Lines otherwise (or from the -o extension).",
    )(f)
    return f


def config_option(f: Callable[..., Any]) -> Callable[..., Any]:
    return click.option(
        "--config", "config_path", type=click.Path(dir_okay=False), default=None,
        help="YAML config file (default ./roorient.yaml, then the user config).",
    )(f)


def resolve(flag: Any, cfg: Any, key: str, default: Any) -> Any:
    """flag > environment/config (already merged in ``cfg``) > default."""
    if flag is not None:
        return flag
    return cfg.get(key, default)


def parse_centre(text: str) -> str | tuple[float, float, float]:
    t = text.strip().lower()
    if t in ("diagonal", "base"):
        return t
    parts = text.split(",")
    if len(parts) == 3:
        try:
            x, y, z = (float(p) for p in parts)
            return (x, y, z)
        except ValueError:
            pass
    raise click.BadParameter(f"{text!r}; expected 'diagonal', 'base' or X,Y,Z",
                             param_hint="--centre")
