"""``roorient simulate``: a synthetic parallax CSV, ready for ``roorient adjust``."""

from __future__ import annotations

import click

from roorient.cli.design import build_layout, layout_options

DEFAULT_TRUTH = "db_y=0.012,db_z=-0.018,dkappa=1.2e-4,dphi=-2.1e-4,domega=1.6e-4"


@click.command()
@click.argument("file", required=False)
@layout_options
@click.option("--truth", "truth_text", default=DEFAULT_TRUTH, show_default=True,
              help="True elements NAME=VALUE,... (lengths in the layout unit; angles in "
                   "--truth-angle-unit); missing elements are 0.")
@click.option("--truth-frame", type=click.Choice(["centre", "base"]), default="base",
              show_default=True,
              help="The truth is about the diagonalising centre, or base-centred (eq. 2).")
@click.option("--truth-angle-unit", default="rad", show_default=True,
              help="Unit of the angles in --truth (rad, mrad, gon, mgon, cc, ...).")
@click.option("--sigma", type=float, default=0.003, show_default=True,
              help="Std of the normal reading noise (layout unit; 0.003 mm = 3 um).")
@click.option("--relief", type=float, default=0.0, show_default=True,
              help="Terrain relief amplitude (layout unit): z varies by up to +-RELIEF.")
@click.option("--seed", type=int, default=None, help="Seed of the random numbers.")
@click.option("--models", type=click.IntRange(1, 1_000_000), default=1, show_default=True,
              help="Number of models (a strip; adds a 'model' column).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write to FILE (atomically). Default stdout.")
def simulate(
    file: str | None, layout: str | None, case: str, b: float, k: float, z: float | None,
    d: float | None, e: float | None, d_prime: float | None, e_prime: float | None,
    grid_text: str | None, base: float | None, height: float | None, unit: str,
    truth_text: str, truth_frame: str, truth_angle_unit: str, sigma: float, relief: float,
    seed: int | None, models: int, output: str | None,
) -> int:
    """Write y-parallaxes of eq. (1) with known elements and noise for a layout.

    The layout is the paper's (--layout, --case), explicit (--b --k --d --e
    --d-prime --e-prime --z), a --grid, or a layout FILE (point,x,y,z).  The
    truth (in both frames) and the settings go into '# key: value' metadata.
    """
    from roorient.cli.design import _grid
    from roorient.cli.output import Output, check_output
    from roorient.design.simulate import parse_truth
    from roorient.design.simulate import simulate as run
    from roorient.units import angle_factor

    check_output(output, (file,))  # before anything is read
    try:
        factor = angle_factor(truth_angle_unit)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--truth-angle-unit") from None
    try:
        truth = parse_truth(truth_text, factor)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--truth") from None
    lay = build_layout(file, layout, case.upper(), b, k, z, d, e, d_prime, e_prime,
                       _grid(grid_text), base, height, unit)
    try:
        sim = run(lay, truth, frame=truth_frame, sigma=sigma, relief=relief, seed=seed,
                  models=models)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None
    with Output(output) as out:
        sim.write_csv(out)
    return 0
