"""``roorient adjust``: the five elements of relative orientation from y-parallaxes."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import click

from roorient.cli import options

#: adjust has one mode; --summary replaces the records by the strip summary
MODES = {
    "the records": ("residuals", "effects"),
    "--summary": ("summary",),
}
COMMON = ("files", "base", "height", "centre", "elements", "sigma0", "method", "alpha",
          "alpha0", "beta", "snoop", "robust", "fail_fast", "fmt", "output", "angle_unit",
          "config_path", "verbose")


@click.command()
@click.argument("files", nargs=-1, required=True)
@options.base_opt
@options.height_opt
@options.centre_opt
@options.elements_opt
@options.sigma0_opt
@options.method_opt
@options.alpha_opt
@options.alpha0_opt
@options.beta_opt
@options.snoop_opt
@options.robust_opt
@options.residuals_opt
@options.effects_opt
@options.verbose_opt
@click.option("--fail-fast", is_flag=True, default=False,
              help="Stop at the first failed model (the records before it are written).")
@click.option("--summary", is_flag=True, default=False,
              help="Write the strip summary (one row per model, the strip-wide distribution "
              "of m0 and the elements, the models whose m0 stands out) instead of the records.")
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def adjust(ctx: click.Context, **_: Any) -> int:
    """Adjust the models in FILES and report the elements.

    FILES are parallax CSV files, directories (their *.csv files), glob
    patterns, YAML strip manifests (.yaml/.yml) or '-' for stdin.

    Observation equation (1) of Jochmann about the diagonalising rotation
    centre; elements db_y, db_z, dκ, dφ, dω with mean square errors, and the
    base-centred elements of eq. (2).  --elements independent solves for κ′, φ′
    (left) and κ″, φ″, ω″ (right) instead, eq. (1i).
    """
    from roorient.cli import settings
    from roorient.cli.same_file import check_output

    p = ctx.params
    check_output(p.get("output"), (*p["files"], p.get("config_path")))  # before any read
    from roorient.cli.batchrun import run_batch

    s = settings.resolve(ctx)
    settings.check_mode(s, "--summary" if s["summary"] else "the records", MODES, COMMON)
    if s["effects"] and s["residuals"] is False:
        settings.error("--effects adds to the residuals; it cannot be used with "
                       "--no-residuals")
        return 2
    options = settings.adjust_options(s)
    # flag > manifest entry > environment > config > the file's own: a base or height that
    # is not a flag is applied per input (inputs.with_defaults), below a manifest entry's
    defaults = tuple(None if name in s.given else getattr(options, name)
                     for name in ("base", "height"))
    options = replace(options, **{name: None for name, value in zip(("base", "height"),
                                                                    defaults)
                                  if value is not None})
    return run_batch(s["files"], options, defaults=defaults,  # type: ignore[arg-type]
                     fmt_name=settings.text_format(s),
                     output=s["output"], angle_unit=settings.angle_unit(s),
                     residuals=s["residuals"] is not False, effects=bool(s["effects"]),
                     fail_fast=s["fail_fast"],
                     summary=s["summary"], verbose=bool(s["verbose"]))
