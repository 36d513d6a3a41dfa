"""The layout that the options of ``roorient design`` and ``roorient simulate`` describe.

A layout is described one way: a layout FILE (with ``--base``/``--height``
for what the file lacks), the paper's ``--layout N`` with ``--case``, an
explicit ``--d/--e`` spacing, or a ``--grid``; ``--b``, ``--k``, ``--z`` and
``--unit`` belong to the three parametric ways.  ``MODES`` says which
options each way uses (``roorient.cli.settings.check_mode``).
"""

from __future__ import annotations

from typing import Any

import click

from roorient.cli.settings import Settings

FILE = "a layout FILE"
PAPER = "--layout"
GRID = "--grid"
EXPLICIT = "--d/--e"

PARAMETRIC = ("b", "k", "z", "unit")
MODES: dict[str, tuple[str, ...]] = {
    FILE: ("file", "base", "height"),
    PAPER: ("layout", "case", *PARAMETRIC),
    GRID: ("grid", *PARAMETRIC),
    EXPLICIT: ("d", "e", "d_prime", "e_prime", *PARAMETRIC),
}


def layout_mode(s: Settings) -> str:
    """Which way the options describe the layout (the paper's --layout 20 by default)."""
    chosen = [mode for mode, name in ((FILE, "file"), (PAPER, "layout"), (GRID, "grid"))
              if s[name] is not None]
    if any(s[name] is not None for name in ("d", "e", "d_prime", "e_prime")):
        chosen.append(EXPLICIT)
    if len(chosen) > 1:
        names = ["FILE" if m == FILE else ("--d/--e/--d-prime/--e-prime" if m == EXPLICIT
                                           else m) for m in chosen]
        raise click.UsageError(f"{' and '.join(names)} both describe the layout; "
                               "expected one")
    return chosen[0] if chosen else PAPER


def mode_label(s: Settings, mode: str) -> str:
    """The mode as the user selected it, for messages."""
    if mode == PAPER:
        return f"--layout {s['layout']}" if s["layout"] is not None else "--layout 20 (the default)"
    return mode


def build_layout(s: Settings, mode: str) -> Any:
    """The layout of ``mode`` (``layout_mode``) from the settings."""
    from roorient.cli.settings import warn
    from roorient.design.layouts import (
        TYPICAL_Z,
        counts_from_spacing,
        grid_layout,
        paper_layout,
        section2,
    )
    from roorient.io.layout import read_layout

    if mode == FILE:
        warnings: list[str] = []
        try:
            lay = read_layout(s["file"], base=s["base"], height=s["height"], warnings=warnings)
        except ValueError as exc:
            raise click.BadParameter(str(exc)) from None
        for w in warnings:
            warn(w)
        return lay
    b, k, unit = s["b"], s["k"], s["unit"]
    z = s["z"] if s["z"] is not None else TYPICAL_Z
    if not (b > 0 and k > 0 and z > 0):
        raise click.BadParameter(f"b={b}, k={k}, z={z}; expected positive lengths")
    try:
        if mode == GRID:
            nx, ny = s["grid"]
            return grid_layout(b, k, nx, ny, z, unit=unit)
        if mode == EXPLICIT:
            d = s["d"] if s["d"] is not None else 0.0
            e = s["e"] if s["e"] is not None else 0.0
            dp = s["d_prime"] if s["d_prime"] is not None else d
            ep = s["e_prime"] if s["e_prime"] is not None else e
            rows, cols = counts_from_spacing(d, e, dp, ep)
            return section2(b, k, d, e, rows, cols, z, unit=unit)
        return paper_layout(int(s["layout"] or 20), s["case"].upper(), b, k, z, unit=unit)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None
