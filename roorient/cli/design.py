"""``roorient design``: weight numbers of a layout before measuring; Table 1; Figure 2."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import design_block, layout_args, options

#: the modes of design and the options each uses (besides COMMON)
_MEASURED = ("sigma0", "angle_unit")
OPT_GRID = "--optimize over a --grid"
OPT_FILE = "--optimize over a FILE"
MODES: dict[str, tuple[str, ...]] = {
    **{mode: (*names, *_MEASURED, "elements") for mode, names in layout_args.MODES.items()},
    "--table1": ("table1", "b", "k", "z", "elements"),
    "--sweep": ("do_sweep", "steps", "b", "k", "z"),
    OPT_GRID: ("optimize_n", "objective", "grid", *layout_args.PARAMETRIC, *_MEASURED),
    OPT_FILE: ("optimize_n", "objective", "file", "base", "height", *_MEASURED),
    "--strip": ("strip_k", "target", *{n for names in layout_args.MODES.values()
                                       for n in names if n not in ("base", "height")},
                *_MEASURED),
    "--block": (*design_block.PARAMS, "do_sweep", "target_z", "target_xy"),
}
#: the value of a bare --sweep (Figure 2)
FIGURE2 = "figure2"
COMMON = ("fmt", "output", "config_path")


@click.command()
@click.argument("file", required=False)
@options.layout_options
@options.sigma0_opt
@options.elements_opt
@click.option("--table1", is_flag=True, help="Reproduce the paper's Table 1 (with "
              "--elements independent: Table 1i, the independent elements' weight numbers).")
@click.option("--sweep", "do_sweep", is_flag=False, flag_value=FIGURE2, default=None,
              metavar="[perimeter:I,J,...]",
              help="Figure 2: N = 20 as the areas grow from case A to case M; with --block "
              "perimeter:I,J,...: one line per perimeter control spacing.")
@click.option("--steps", type=click.IntRange(2, 10001), default=11, show_default=True,
              help="Number of t values of --sweep.")
@click.option("--optimize", "optimize_n", type=click.IntRange(5, 100_000), default=None,
              help="Choose N points from the candidates (grid or FILE).")
@click.option("--objective", type=click.Choice(["dphi", "dkappa", "domega", "trace", "det"]),
              default="dphi", show_default=True, help="What --optimize minimises.")
@click.option("--strip", "strip_k", type=click.IntRange(1, 200), default=None,
              help="Predict how the std grow along a strip of K models of the layout "
              "(sigma0: the image-coordinate std).")
@click.option("--target", type=float, default=None,
              help="With --strip: the smallest paper layout (--case, --b, --k, --z) whose "
              "end-of-strip std (last projection centre) is at most TARGET.")
@options.block_options
@options.relief_opt
@click.option("--target-z", type=float, default=None,
              help="With --block --sweep: the widest spacing whose max sZ is at most T (m).")
@click.option("--target-xy", type=float, default=None,
              help="With --block --sweep: the widest spacing whose max sX, sY are at most T "
              "(m).")
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def design(ctx: click.Context, **_: Any) -> int:
    """Weight numbers of a planned layout (FILE: point,x,y,z), before measuring.

    Reports N, the rotation centre (numeric and eq. (11)), how diagonal A^T A
    is, the weight numbers Q_ii of the centred and base-centred elements, the
    coefficients a_bz, a_kappa, a_phi, a_omega of eq. (20) and, with --sigma0,
    the std of each element.  The layout is the paper's (--layout N, default
    20), explicit (--d --e), a --grid or a FILE.  --table1 reproduces the
    paper's Table 1, --sweep the data of Figure 2, --optimize N chooses N
    points from a --grid or a FILE of candidates.  --block SxP predicts the
    precision and reliability of a planned block of S strips of P photos
    (docs/design.md#planning-a-block).
    """
    from roorient.cli import design_report as render
    from roorient.cli import settings
    from roorient.cli.output import Output
    from roorient.cli.same_file import check_output

    check_output(ctx.params.get("output"), (ctx.params.get("file"),
                                            ctx.params.get("config_path")))  # before any read
    s = settings.resolve(ctx)
    if s["block"] is not None:
        settings.check_mode(s, "--block", MODES, COMMON)
        return design_block.run(s, settings.text_format(s))
    if s["do_sweep"] not in (None, FIGURE2):
        raise click.UsageError(f"--sweep {s['do_sweep']}: a control spacing sweeps a --block; "
                               "expected a bare --sweep (Figure 2)")
    modes = [m for m, on in (("--table1", s["table1"]), ("--sweep", s["do_sweep"]),
                             ("--optimize", s["optimize_n"] is not None),
                             ("--strip", s["strip_k"] is not None)) if on]
    if len(modes) > 1:
        raise click.UsageError(f"{' and '.join(modes)}: expected one of them")
    fmt_name = settings.text_format(s)
    unit_a = settings.angle_unit(s)
    b, k = s["b"], s["k"]
    z = s["z"] if s["z"] is not None else 152.0
    elements = s["elements"] or "dependent"
    if s["table1"]:
        settings.check_mode(s, "--table1", MODES, COMMON)
        if elements == "independent":
            from roorient.design.table_independent import table1_independent

            doc = table1_independent(b, k, z).to_dict()
            with Output(s["output"]) as out:
                render.emit_table1i(out, doc, fmt_name)
            return 0
        from roorient.design.table1 import table1 as make_table

        doc = make_table(b, k, z).to_dict()
        with Output(s["output"]) as out:
            render.emit_table1(out, doc, fmt_name)
        return 0
    if s["do_sweep"]:
        from roorient.design.weights import sweep

        settings.check_mode(s, "--sweep", MODES, COMMON)
        doc = sweep(s["steps"], b=b, k=k, z=z).to_dict()
        with Output(s["output"]) as out:
            render.emit_sweep(out, doc, fmt_name)
        return 0
    if s["strip_k"] is not None or s["target"] is not None:
        return _strip_mode(s, fmt_name, unit_a)
    if s["optimize_n"] is not None:
        from roorient.design.layouts import grid_layout
        from roorient.design.optimize import optimize

        mode = OPT_FILE if s["file"] is not None else OPT_GRID
        settings.check_mode(s, mode, MODES, COMMON)
        if mode == OPT_FILE:
            if s["grid"] is not None:
                raise click.UsageError("FILE and --grid both give the candidates; expected one")
            cands = layout_args.build_layout(s, layout_args.FILE)
        else:
            nx, ny = s["grid"] or (13, 13)
            cands = grid_layout(b, k, nx, ny, z, unit=s["unit"])
        try:
            res = optimize(cands, s["optimize_n"], s["objective"], sigma0=s["sigma0"])
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--optimize") from None
        doc = res.to_dict(unit_a)
        out_ctx = Output(s["output"])
        if doc["design"]["singular"]:  # nothing succeeded: -o keeps its old target
            out_ctx.keep("the chosen layout is singular")
        if doc["design"]["singular"]:
            settings.failed()  # exit 1, also when stdout closes early
        with out_ctx as out:
            render.emit_optimize(out, doc, fmt_name)
        return 1 if doc["design"]["singular"] else 0

    from roorient.design.weights import weight_numbers

    mode = layout_args.layout_mode(s)
    settings.check_mode(s, mode, MODES, COMMON, label=layout_args.mode_label(s, mode))
    lay = layout_args.build_layout(s, mode)
    if lay.n < 5:
        from roorient.errors import GeometryError

        raise GeometryError(f"layout has {lay.n} points; expected at least 5")
    result = weight_numbers(lay, sigma0=s["sigma0"], elements=elements)
    rec = result.to_dict(unit_a)
    if rec["singular"]:
        settings.error("the layout leaves an element undetermined (singular normal matrix)")
    out_ctx = Output(s["output"])
    if rec["singular"]:  # nothing succeeded: -o keeps its old target
        out_ctx.keep("the layout is singular")
    with out_ctx as out:
        render.emit_design(out, rec, fmt_name)
    return 1 if rec["singular"] else 0


def _strip_mode(s: Any, fmt_name: str, unit_a: str) -> int:
    """``--strip K [--target T]`` (roorient.cli.design_strip)."""
    from roorient.cli import design_strip, settings
    from roorient.cli.output import Output
    from roorient.design.layouts import TYPICAL_Z
    from roorient.design.strip_growth import points_for_target, strip_growth

    if s["strip_k"] is None:
        raise click.UsageError("--target needs --strip K (the number of models)")
    mode = layout_args.layout_mode(s)  # --base and --height belong to a layout FILE
    settings.check_mode(s, "--strip", {**MODES, "--strip": (*MODES["--strip"], "base",
                                                             "height")}, COMMON)
    settings.check_mode(s, mode, MODES, (*COMMON, "strip_k", "target", *_MEASURED),
                        label=f"--strip over {layout_args.mode_label(s, mode)}")
    sigma0 = s["sigma0"] if s["sigma0"] is not None else 1.0
    k_models = s["strip_k"]
    try:
        if s["target"] is not None:
            if not s["target"] > 0:
                raise click.BadParameter(f"{s['target']}; expected a positive length",
                                         param_hint="--target")
            if mode != layout_args.PAPER or s["layout"] is not None:
                raise click.UsageError("--target chooses among the paper's layouts; expected "
                                       "no layout FILE, --layout, --grid or --d/--e")
            z = s["z"] if s["z"] is not None else TYPICAL_Z
            n, tried = points_for_target(s["case"].upper(), s["b"], s["k"], z, k_models,
                                         sigma0, s["target"], unit=s["unit"])
            shown = next((g for g in tried if g.n == n), tried[-1])
            doc = design_strip.document(shown, unit_a, s["target"], n, tried)
        else:
            lay = layout_args.build_layout(s, mode)
            doc = design_strip.document(strip_growth(lay, k_models, sigma0), unit_a)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--strip") from None
    out_ctx = Output(s["output"])
    if s["target"] is not None and doc["target"]["n"] is None:
        settings.failed()  # exit 1, also when stdout closes early
        out_ctx.partial("no paper layout meets the target")  # -o keeps its old target
    with out_ctx as out:
        design_strip.emit(out, doc, fmt_name)
    return 0 if s["target"] is None or doc["target"]["n"] is not None else 1
