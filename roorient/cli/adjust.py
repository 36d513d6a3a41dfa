"""``roorient adjust``: the five elements of relative orientation from y-parallaxes."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli.options import config_option, output_options, parse_centre, resolve


def _stat_options(cfg: Any, alpha: float | None, alpha0: float | None, beta: float | None,
                  snoop: bool | None, robust: str | None) -> dict[str, Any]:
    """The statistics options (flag > environment/config > default), checked."""
    from roorient.stats import ALPHA, ALPHA0, BETA

    out: dict[str, Any] = {}
    for name, flag, default in (("alpha", alpha, ALPHA), ("alpha0", alpha0, ALPHA0),
                                ("beta", beta, BETA)):
        value = resolve(flag, cfg, name, default)
        if not 0 < value < 1:
            raise click.BadParameter(f"{value}; expected a probability between 0 and 1",
                                     param_hint=f"--{name}")
        out[name] = float(value)
    out["snoop"] = bool(resolve(snoop or None, cfg, "snoop", False))
    rob = resolve(robust, cfg, "robust", None)
    if rob is not None and rob not in ("huber", "danish", "igg3"):
        raise click.BadParameter(f"{rob!r}; expected huber, danish or igg3",
                                 param_hint="robust")
    out["robust"] = rob
    return out


@click.command()
@click.argument("files", nargs=-1, required=True)
@click.option("--base", type=float, default=None, help="Base b (overrides the file's '# base:').")
@click.option("--height", type=float, default=None,
              help="Model height z for files without a z column (flat terrain).")
@click.option("--centre", "centre_text", default=None,
              help="Rotation centre: diagonal (default), base, or X,Y,Z.")
@click.option("--sigma0", type=float, default=None,
              help="A priori standard deviation of unit weight (std then uses it, not m0).")
@click.option("--method", type=click.Choice(["auto", "qr", "cholesky"]), default=None,
              help="Solver for the column-scaled system: auto (default: Cholesky where the "
              "scaled condition number is <= 1e6, else QR), qr or cholesky.")
@click.option("--alpha", type=float, default=None,
              help="Significance level of the global chi-square test (default 0.05).")
@click.option("--alpha0", type=float, default=None,
              help="Significance level of the single-observation w/tau tests (default 0.001).")
@click.option("--beta", type=float, default=None,
              help="Power for the minimal detectable bias (default 0.80; delta0 = 4.13).")
@click.option("--snoop", is_flag=True, default=None,
              help="Iterative data snooping: remove the worst observation over critical, "
              "adjust again, until none is (f is kept >= 2).")
@click.option("--robust", type=click.Choice(["huber", "danish", "igg3"]), default=None,
              help="Robust IRLS weight function; final statistics from an ordinary "
              "adjustment of the accepted observations.")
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
    alpha: float | None,
    alpha0: float | None,
    beta: float | None,
    snoop: bool | None,
    robust: str | None,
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
    from roorient.adjustment.stream import AdjustOptions
    from roorient.cli.config import load_config
    from roorient.cli.output import check_output, choose_format

    check_output(output, (*files, config_path))  # before anything is read
    cfg = load_config(config_path)
    for w in cfg.warnings:
        click.echo(f"roorient: warning: {w}", err=True)
    centre_raw = resolve(centre_text, cfg, "centre", "diagonal")
    for hint, value in (("--sigma0", sigma0), ("--base", base), ("--height", height)):
        if value is not None and not value > 0:
            raise click.BadParameter(f"{value}; expected a positive number", param_hint=hint)
    options = AdjustOptions(
        base=resolve(base, cfg, "base", None),
        height=resolve(height, cfg, "height", None),
        centre=parse_centre(centre_raw),
        sigma0=resolve(sigma0, cfg, "sigma0", None),
        method=resolve(method, cfg, "method", "auto"),
        **_stat_options(cfg, alpha, alpha0, beta, snoop, robust),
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
