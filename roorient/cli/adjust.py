"""``roorient adjust``: the five elements of relative orientation from y-parallaxes."""

from __future__ import annotations

import click

from roorient.cli.options import config_option, output_options, parse_centre, resolve


@click.command()
@click.argument("files", nargs=-1, required=True)
@click.option("--base", type=float, default=None, help="Base b (overrides the file's '# base:').")
@click.option("--height", type=float, default=None,
              help="Model height z for files without a z column (flat terrain).")
@click.option("--centre", "centre_text", default=None,
              help="Rotation centre: diagonal (default), base, or X,Y,Z.")
@click.option("--sigma0", type=float, default=None,
              help="A priori standard deviation of unit weight (std then uses it, not m0).")
@click.option("--method", type=click.Choice(["qr", "cholesky"]), default=None,
              help="Solver for the column-scaled system (default qr).")
@click.option("--no-residuals", is_flag=True, default=False,
              help="Lean records: no residuals and no matrices.")
@click.option("--fail-fast", is_flag=True, default=False,
              help="Stop at the first failed model (the records before it are written).")
@click.option("--summary", is_flag=True, default=False,
              help="Write the strip summary (one row per model, the strip-wide distribution "
              "of m0 and the elements, the models whose m0 stands out) instead of the records.")
@output_options
@config_option
def adjust(
    files: tuple[str, ...],
    base: float | None,
    height: float | None,
    centre_text: str | None,
    sigma0: float | None,
    method: str | None,
    no_residuals: bool,
    fail_fast: bool,
    summary: bool,
    fmt: str | None,
    output: str | None,
    angle_unit: str | None,
    config_path: str | None,
) -> int:
    """Adjust the models in FILES and report the elements.

    FILES are parallax CSV files, directories (their *.csv files), glob
    patterns, YAML strip manifests (.yaml/.yml) or '-' for stdin.

    Observation equation (1) of Jochmann about the diagonalising rotation
    centre; elements db_y, db_z, dκ, dφ, dω with mean square errors, and the
    base-centred elements of eq. (2).
    """
    from roorient.api import AdjustOptions
    from roorient.cli.output import choose_format
    from roorient.config import load_config

    cfg = load_config(config_path)
    for w in cfg.warnings:
        click.echo(f"roorient: warning: {w}", err=True)
    centre_raw = resolve(centre_text, cfg, "centre", "diagonal")
    if sigma0 is not None and not sigma0 > 0:
        raise click.BadParameter(f"{sigma0}; expected a positive number", param_hint="--sigma0")
    options = AdjustOptions(
        base=resolve(base, cfg, "base", None),
        height=resolve(height, cfg, "height", None),
        centre=parse_centre(centre_raw),
        sigma0=resolve(sigma0, cfg, "sigma0", None),
        method=resolve(method, cfg, "method", "qr"),
    )
    unit = resolve(angle_unit, cfg, "angle_unit", "rad")
    from roorient.units import ANGLE_UNITS

    if unit not in ANGLE_UNITS:
        raise click.BadParameter(f"{unit!r}; expected one of {', '.join(ANGLE_UNITS)}",
                                 param_hint="angle_unit")
    fmt_name = choose_format(resolve(fmt, cfg, "format", "auto"), output)
    residuals = not no_residuals

    from roorient.cli.batchrun import run_batch

    return run_batch(files, options, fmt_name=fmt_name, output=output, angle_unit=unit,
                     residuals=residuals, fail_fast=fail_fast, summary=summary)
