"""``roorient simulate``: a synthetic parallax CSV, ready for ``roorient adjust``."""

from __future__ import annotations

import math
from typing import Any

import click

from roorient.cli import layout_args, options

DEFAULT_TRUTH = "db_y=0.012,db_z=-0.018,dkappa=1.2e-4,dphi=-2.1e-4,domega=1.6e-4"
#: the same orientation in the independent elements (eq. (2i) at b = 90)
DEFAULT_TRUTH_INDEPENDENT = ("dkappa1=-1.3333e-4,dphi1=-2e-4,dkappa2=-1.3333e-5,"
                             "dphi2=-4.1e-4,domega2=1.6e-4")
COMMON = ("truth_text", "truth_frame", "truth_angle_unit", "sigma", "relief", "seed", "models",
          "output", "config_path", "elements")


@click.command(short_help="Write y-parallaxes of eq. (1) for a layout, with known elements.")
@click.argument("file", required=False)
@options.layout_options
@options.elements_opt
@click.option("--truth", "truth_text", default=None,
              help="True elements NAME=VALUE,... (lengths in the layout unit; angles in "
                   "--truth-angle-unit); missing elements are 0.  Default: "
                   f"{DEFAULT_TRUTH} (--elements independent: {DEFAULT_TRUTH_INDEPENDENT}).")
@click.option("--truth-frame", type=click.Choice(["centre", "base"]), default="base",
              show_default=True,
              help="The truth is about the diagonalising centre, or base-centred (eq. 2).")
@click.option("--truth-angle-unit", default="rad", show_default=True,
              help="Unit of the angles in --truth (rad, mrad, gon, mgon, cc, ...).")
@click.option("--sigma", type=float, default=0.003, show_default=True,
              help="Std of the normal reading noise (layout unit; 0.003 mm = 3 um).")
@options.relief_opt
@click.option("--seed", type=int, default=None, help="Seed of the random numbers.")
@click.option("--models", type=click.IntRange(1, 1_000_000), default=1, show_default=True,
              help="Number of models (a strip; adds a 'model' column).")
@options.block_options
@click.option("--out-dir", "out_dir", type=click.Path(file_okay=False), default=None,
              help="With --block: the folder of observations.csv, control.csv, "
              "truth-points.csv, truth-photos.csv (and centres.csv with --centres).")
@options.output_opt
@options.config_opt
@click.pass_context
def simulate(ctx: click.Context, **_: Any) -> int:
    """Write y-parallaxes of eq. (1) with known elements and noise for a layout.

    The layout is the paper's (--layout, --case), explicit (--b --k --d --e
    --d-prime --e-prime --z), a --grid, or a layout FILE (point,x,y,z).  The
    truth (in both frames) and the settings go into '# key: value' metadata.
    With --block SxP it writes a block of photos instead, with its control and truth,
    for roorient bundle (docs/design.md#planning-a-block).
    """
    from roorient.cli import settings
    from roorient.cli.output import Output
    from roorient.cli.same_file import check_output
    from roorient.design.simulate import parse_truth
    from roorient.design.simulate import simulate as run
    from roorient.units import angle_factor

    check_output(ctx.params.get("output"), (ctx.params.get("file"),
                                            ctx.params.get("config_path")))  # before any read
    s = settings.resolve(ctx)
    if s["block"] is not None:
        from roorient.cli import design_block

        settings.check_mode(s, "--block", {**layout_args.MODES, "--block": (
            *design_block.PARAMS, "seed", "out_dir")}, ("config_path",))
        return design_block.simulate_files(s)
    try:
        factor = angle_factor(s["truth_angle_unit"])
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--truth-angle-unit") from None
    elements = s["elements"] or "dependent"
    if elements == "independent" and "truth_frame" in s.given:
        raise click.UsageError("--truth-frame is for the dependent elements: the independent "
                               "ones turn about the projection centres")
    text = s["truth_text"]
    if text is None:
        text = DEFAULT_TRUTH_INDEPENDENT if elements == "independent" else DEFAULT_TRUTH
    try:
        truth = parse_truth(text, factor, elements)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--truth") from None
    mode = layout_args.layout_mode(s)
    settings.check_mode(s, mode, layout_args.MODES, COMMON,
                        label=layout_args.mode_label(s, mode))
    lay = layout_args.build_layout(s, mode)
    for name in ("sigma", "relief"):
        if not (math.isfinite(s[name]) and s[name] >= 0):
            raise click.BadParameter(f"{s[name]!r}; expected a finite number >= 0 (layout unit)",
                                     param_hint=f"--{name}")
    try:
        sim = run(lay, truth, frame=s["truth_frame"], sigma=s["sigma"], relief=s["relief"],
                  seed=s["seed"], models=s["models"], elements=elements)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None
    with Output(s["output"]) as out:
        sim.write_csv(out)
    return 0
