"""``roorient design``: weight numbers of a layout before measuring; Table 1; Figure 2."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli.options import output_options

PAPER_NS = ("6", "12", "20", "42", "110")


def _grid(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    parts = text.replace("x", ",").split(",")
    try:
        nx, ny = (int(p) for p in parts)
    except ValueError:
        raise click.BadParameter(f"{text!r}; expected NX,NY such as 9,9",
                                 param_hint="--grid") from None
    if nx < 2 or ny < 2 or nx * ny > 1_000_000:
        raise click.BadParameter(f"{text!r}; expected 2 <= NX, NY and NX*NY <= 1e6",
                                 param_hint="--grid")
    return nx, ny


def build_layout(
    file: str | None, layout: str | None, case: str, b: float, k: float, z: float | None,
    d: float | None, e: float | None, d_prime: float | None, e_prime: float | None,
    grid: tuple[int, int] | None, base: float | None, height: float | None, unit: str,
) -> Any:
    """The layout the options describe (shared with ``roorient simulate``)."""
    from roorient.design.layouts import (
        TYPICAL_Z,
        counts_from_spacing,
        grid_layout,
        paper_layout,
        section2,
    )
    from roorient.io.layout import read_layout

    zz = z if z is not None else (height if height is not None else TYPICAL_Z)
    chosen = [name for name, v in (("FILE", file), ("--layout", layout), ("--grid", grid))
              if v is not None]
    explicit = any(v is not None for v in (d, e, d_prime, e_prime))
    if explicit:
        chosen.append("--d/--e/--d-prime/--e-prime")
    if len(chosen) > 1:
        raise click.UsageError(f"{' and '.join(chosen)} both describe the layout; expected one")
    if not (b > 0 and k > 0 and zz > 0):
        raise click.BadParameter(f"b={b}, k={k}, z={zz}; expected positive lengths")
    try:
        if file is not None:
            warnings: list[str] = []
            lay = read_layout(file, base=base, height=height, warnings=warnings)
            for w in warnings:
                click.echo(f"roorient: warning: {w}", err=True)
            return lay
        if grid is not None:
            return grid_layout(b, k, grid[0], grid[1], zz, unit=unit)
        if explicit:
            dd = d if d is not None else 0.0
            ee = e if e is not None else 0.0
            dp = d_prime if d_prime is not None else dd
            ep = e_prime if e_prime is not None else ee
            rows, cols = counts_from_spacing(dd, ee, dp, ep)
            return section2(b, k, dd, ee, rows, cols, zz, unit=unit)
        return paper_layout(int(layout or 20), case, b, k, zz, unit=unit)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


def layout_options(f: Any) -> Any:
    """Options describing a layout (also used by ``roorient simulate``)."""
    opts = [
        click.option("--layout", type=click.Choice(PAPER_NS), default=None,
                     help="The paper's layout of N points (section 2); default 20."),
        click.option("--case", type=click.Choice(["A", "M", "a", "m"]), default="M",
                     help="Case A (areas shrunk to their corners) or M (section 2.7)."),
        click.option("--b", "b", type=float, default=90.0, show_default=True,
                     help="Base b (model units)."),
        click.option("--k", "k", type=float, default=80.0, show_default=True,
                     help="Half-width k: the outer points are at y = +-k."),
        click.option("--z", "z", type=float, default=None,
                     help="Model height z (flat terrain; default 152)."),
        click.option("--d", "d", type=float, default=None, help="Area extent d in y."),
        click.option("--e", "e", type=float, default=None, help="Area extent e in x."),
        click.option("--d-prime", type=float, default=None, help="Spacing d' in y (default d)."),
        click.option("--e-prime", type=float, default=None, help="Spacing e' in x (default e)."),
        click.option("--grid", "grid_text", default=None,
                     help="A regular NX,NY grid over x in [0, b], y in [-k, k]."),
        click.option("--base", type=float, default=None, help="Base of a layout FILE."),
        click.option("--height", type=float, default=None,
                     help="z of a layout FILE without a z column."),
        click.option("--unit", default="mm", show_default=True,
                     help="Length unit label of parametric layouts."),
    ]
    for o in reversed(opts):
        f = o(f)
    return f


@click.command()
@click.argument("file", required=False)
@layout_options
@click.option("--sigma0", type=float, default=None,
              help="Std of one parallax reading: gives the std of each element.")
@click.option("--table1", is_flag=True, help="Reproduce the paper's Table 1.")
@click.option("--sweep", "do_sweep", is_flag=True,
              help="Figure 2: N = 20 as the areas grow from case A to case M.")
@click.option("--steps", type=click.IntRange(2, 10001), default=11, show_default=True,
              help="Number of t values of --sweep.")
@click.option("--optimize", "optimize_n", type=click.IntRange(5, 100_000), default=None,
              help="Choose N points from the candidates (grid or FILE).")
@click.option("--objective", type=click.Choice(["dphi", "dkappa", "domega", "trace", "det"]),
              default="dphi", show_default=True, help="What --optimize minimises.")
@output_options
def design(
    file: str | None, layout: str | None, case: str, b: float, k: float, z: float | None,
    d: float | None, e: float | None, d_prime: float | None, e_prime: float | None,
    grid_text: str | None, base: float | None, height: float | None, unit: str,
    sigma0: float | None, table1: bool, do_sweep: bool, steps: int, optimize_n: int | None,
    objective: str, fmt: str | None, output: str | None, angle_unit: str | None,
) -> int:
    """Weight numbers of a planned layout (FILE: point,x,y,z), before measuring.

    Reports N, the rotation centre (numeric and eq. (11)), how diagonal A^T A
    is, the weight numbers Q_ii of the centred and base-centred elements, the
    coefficients a_bz, a_kappa, a_phi, a_omega of eq. (20) and, with --sigma0,
    the std of each element.  --table1 reproduces the paper's Table 1,
    --sweep the data of Figure 2, --optimize N chooses N points.
    """
    from roorient.cli import design_report as render
    from roorient.cli.output import Output, choose_format

    unit_a = angle_unit or "rad"
    fmt_name = choose_format(fmt or "auto", output)
    if sigma0 is not None and not sigma0 > 0:
        raise click.BadParameter(f"{sigma0}; expected a positive number", param_hint="--sigma0")
    modes = [m for m, on in (("--table1", table1), ("--sweep", do_sweep),
                             ("--optimize", optimize_n is not None)) if on]
    if len(modes) > 1:
        raise click.UsageError(f"{' and '.join(modes)}: expected one of them")
    grid = _grid(grid_text)
    if table1:
        from roorient.design.table1 import table1 as make_table

        zz = z if z is not None else 152.0
        doc = make_table(b, k, zz).to_dict()
        with Output(output) as out:
            render.emit_table1(out, doc, fmt_name)
        return 0
    if do_sweep:
        from roorient.design.weights import sweep

        zz = z if z is not None else 152.0
        doc = sweep(steps, b=b, k=k, z=zz).to_dict()
        with Output(output) as out:
            render.emit_sweep(out, doc, fmt_name)
        return 0
    if optimize_n is not None:
        from roorient.design.layouts import grid_layout
        from roorient.design.optimize import optimize

        if layout is not None or any(v is not None for v in (d, e, d_prime, e_prime)):
            raise click.UsageError("--optimize chooses from a candidate grid (--grid) or a "
                                   "candidate FILE; expected no --layout or --d/--e")
        if file is not None:
            cands = build_layout(file, None, case, b, k, z, None, None, None, None, None,
                                 base, height, unit)
        else:
            zz = z if z is not None else 152.0
            nx, ny = grid or (13, 13)
            cands = grid_layout(b, k, nx, ny, zz, unit=unit)
        try:
            res = optimize(cands, optimize_n, objective, sigma0=sigma0)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--optimize") from None
        doc = res.to_dict(unit_a)
        with Output(output) as out:
            render.emit_optimize(out, doc, fmt_name)
        return 1 if doc["design"]["singular"] else 0

    from roorient.design.weights import weight_numbers

    lay = build_layout(file, layout, case.upper(), b, k, z, d, e, d_prime, e_prime, grid,
                       base, height, unit)
    if lay.n < 5:
        from roorient.errors import GeometryError

        raise GeometryError(f"layout has {lay.n} points; expected at least 5")
    result = weight_numbers(lay, sigma0=sigma0)
    rec = result.to_dict(unit_a)
    if rec["singular"]:
        click.echo("roorient: error: the layout leaves an element undetermined "
                   "(singular normal matrix)", err=True)
    with Output(output) as out:
        render.emit_design(out, rec, fmt_name)
    return 1 if rec["singular"] else 0
