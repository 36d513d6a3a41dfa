"""``roorient absolute``: a model oriented to ground control (7-parameter similarity)."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options


def _num(v: Any, digits: int = 6) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def flatten(rec: dict[str, Any]) -> dict[str, Any]:
    """One CSV row: the seven parameters and their std."""
    row: dict[str, Any] = {"model": rec.get("model"), "status": rec.get("status"),
                           "n_control": rec.get("n_control"), "dof": rec.get("dof"),
                           "scale": rec["scale"]["value"], "scale_std": rec["scale"]["std"]}
    for a in ("omega", "phi", "kappa"):
        row[a], row[a + "_std"] = rec["rotation"][a]["value"], rec["rotation"][a]["std"]
    for a in ("x", "y", "z"):
        row["t" + a] = rec["translation"][a]["value"]
        row["t" + a + "_std"] = rec["translation"][a]["std"]
    row["m0"] = rec.get("m0")
    row["outliers"] = ";".join(f"{o['point']}.{o['coordinate']}"
                               for o in rec["statistics"]["outliers"])
    row["angle_unit"] = rec["units"]["angle"]
    row["angles"] = (rec.get("convention") or {}).get("angles")
    return row


def render(con: Any, rec: dict[str, Any]) -> None:
    """The human-readable report."""
    from rich.table import Table

    from roorient.cli.report_format import show_id

    u = rec["units"]
    con.print(f"[bold]absolute orientation of {show_id(rec['model'])}[/]  "
              f"({show_id(rec['source'])})")
    con.print(f"  to the control {show_id(rec['control_source'])}")
    st = rec["statistics"]
    gt = st["global_test"]
    con.print(f"  {rec['n_control']} control points, {rec['n_observations']} coordinates, "
              f"redundancy {rec['dof']}, m0 = {_num(rec['m0'], 4)}")
    start, _, how = str(rec["start"]["method"]).partition(": ")
    con.print(f"  {rec['iterations']} iterations from the {start}" + (":" if how else ""))
    if how:
        con.print(f"    {how}")
    if gt is not None:
        from roorient.cli.report_format import p_text

        con.print(f"  global test: T = {_num(gt['statistic'], 4)}, p {p_text(gt['p_value'])}"
                  f" -> {'passed' if gt['passed'] else 'FAILED'}")
    conv = (rec.get("convention") or {}).get("angles", "object-to-model")
    from roorient.cli.report import wrapped

    wrapped(con, "r_o = scale R r_m + t, " + (
        "R = Mᵀ, M = R3(κ) R2(φ) R1(ω) object to model (--angles object-to-model)"
        if conv == "object-to-model" else
        "R = R3(κ) R2(φ) R1(ω) model to object (--angles model-to-object)"))
    t = Table(show_edge=False, pad_edge=False)
    for col, j in (("parameter", "left"), ("unit", "left"), ("value", "right"),
                   ("std", "right")):
        t.add_column(col, justify=j)  # type: ignore[arg-type]
    t.add_row("scale", "", _num(rec["scale"]["value"], 10), _num(rec["scale"]["std"], 3))
    for a, lab in (("omega", "ω"), ("phi", "φ"), ("kappa", "κ")):
        e = rec["rotation"][a]
        t.add_row(lab, u["angle"], _num(e["value"], 8), _num(e["std"], 3))
    for a in ("x", "y", "z"):
        e = rec["translation"][a]
        t.add_row("t" + a, u["length"], _num(e["value"], 10), _num(e["std"], 3))
    con.print(t)
    c = Table(title="control (v = transformed - known; (v): not used in the fit)",
              show_edge=False, pad_edge=False)
    for col in ("point", "role", "vx", "vy", "vz", "w max"):
        c.add_column(col, justify="left" if col in ("point", "role") else "right")
    for row in rec["control"]:
        ws = [abs(row[k]) for k in ("wx", "wy", "wz") if row.get(k) is not None]
        used = row.get("used") or {}
        cells = [_num(row[f"v{a}"], 4) if used.get(a, True) else f"({_num(row[f'v{a}'], 4)})"
                 for a in ("x", "y", "z")]  # a horizontal point's vz is no residual
        c.add_row(show_id(row["point"]), row["role"], *cells, _num(max(ws), 3) if ws else "—")
    con.print(c)
    r = rec["rmse"]
    con.print(f"  rmse: x {_num(r['x'], 4)}  y {_num(r['y'], 4)}  z {_num(r['z'], 4)}")
    if rec["check"]:
        k = Table(title="check points (e = transformed - known; s: its predicted std)",
                  show_edge=False, pad_edge=False)
        std = {p["point"]: p for p in rec["points"] if p.get("sX") is not None}
        cols = ("point", "ex", "ey", "ez", *(("sX", "sY", "sZ") if std else ()))
        for col in cols:
            k.add_column(col, justify="left" if col == "point" else "right")
        for row in rec["check"]:
            s = std.get(row["point"])
            k.add_row(show_id(row["point"]), _num(row["ex"], 4), _num(row["ey"], 4),
                      _num(row["ez"], 4),
                      *((_num(s["sX"], 3), _num(s["sY"], 3), _num(s["sZ"], 3)) if s else
                        ("—",) * (len(cols) - 4)))
        con.print(k)
        r = rec["check_rmse"]
        con.print(f"  check rmse: x {_num(r['x'], 4)}  y {_num(r['y'], 4)}  "
                  f"z {_num(r['z'], 4)}")
    if st["outliers"]:
        crit = _num(st["critical_value"], 3)
        from roorient.cli.report import wrapped

        wrapped(con, f"[bold red]outliers[/] (|{st['test']}| > {crit}): "
                  + ", ".join(f"{show_id(o['point'])} {o['coordinate']} (w = {o['w']:.2f}, "
                              f"estimated blunder {o['blunder']:.4g})" for o in st["outliers"]))
    elif st.get("redundancy") == 0:
        con.print("  outliers: no test (f = 0)")
    else:
        con.print(f"  no outlier (|{st['test']}| <= {_num(st['critical_value'], 3)})")
    photos(con, rec["photos"], u)
    if rec.get("object_std"):
        con.print("  object-space std: " + (
            "the control's and the model's covariance through the fit"
            if rec.get("with_model") else "the control fit's alone (model error-free)"))
    if rec.get("model_precision"):
        wrapped(con, f"model precision: {show_id(rec['model_precision'])}")
    con.print()


def photos(con: Any, rows: list[dict[str, Any]], units: dict[str, str]) -> None:
    """The photos' projection centres and rotations (with their std when the record has
    them) in two tables that fit 80 columns."""
    if not rows:
        return
    from roorient.cli.columns import print_table
    from roorient.cli.report_format import show_id

    for what, keys, digits, unit in (("projection centres", ("X", "Y", "Z"), 9, "length"),
                                     ("rotations", ("omega", "phi", "kappa"), 6, "angle")):
        names = [{"omega": "ω", "phi": "φ", "kappa": "κ"}.get(k, k) for k in keys]
        std = any(p.get("s" + keys[0]) is not None for p in rows)
        cols = [("photo", "left"), *((c, "right") for c in names),
                *(((f"s{c}", "right") for c in names) if std else ())]
        print_table(con, cols, [
            [show_id(p["photo"]), *(_num(p.get(k), digits) for k in keys),
             *((_num(p.get("s" + k), 3) for k in keys) if std else ())] for p in rows],
            title=f"  photos: {what} ({units.get(unit, '')})")


def write(rec: dict[str, Any], fmt_name: str, out: Any) -> None:
    from roorient.cli.output import console, write_data

    if not write_data(out, rec, fmt_name, lambda: [flatten(rec)]):
        render(console(out), rec)


def read_control(path: str, axes: str | None = None) -> Any:
    """The control table (``-``: stdin), its reader's warnings on stderr."""
    import sys

    from roorient.cli import settings
    from roorient.io.ground import read_control as read

    warnings: list[str] = []
    if path == "-":
        table = read(sys.stdin.buffer, name="<stdin>", warnings=warnings, axes=axes)
    else:
        table = read(path, warnings=warnings, axes=axes)
    for w in warnings:
        settings.warn(w)
    return table


@click.command()
@click.argument("model")
@options.control_opt
@options.control_axes_opt
@options.absolute_angles_opt
@options.sigma0_opt
@options.alpha_opt
@options.alpha0_opt
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def absolute(ctx: click.Context, **_: Any) -> int:
    """Orient MODEL to ground control by a 7-parameter similarity.

    MODEL is an orient record (roorient orient --format json or jsonl; its model
    points, both projection centres and their precision are used) or a CSV point,
    X, Y, Z in model coordinates (taken as error-free); '-' reads stdin (MODEL or
    --control, not both).  r_o = scale R r_m + t; the angles are those of
    M = R3(κ) R2(φ) R1(ω) with R = Mᵀ (--angles object-to-model, the default) or of
    R itself (model-to-object).  Solved by least squares from a closed-form start
    (SVD), weighted by the control's sigmas and the model's covariance, with the
    statistics of adjust.
    """
    from roorient.absolute.result import orient_absolute
    from roorient.cli import settings
    from roorient.cli.output import Output
    from roorient.cli.same_file import check_output
    from roorient.errors import ModelError
    from roorient.io.model_input import read_model
    from roorient.stats import Levels

    check_output(ctx.params.get("output"), (ctx.params.get("model"), ctx.params.get("control"),
                                            ctx.params.get("config_path")))
    s = settings.resolve(ctx)
    if s["control"] is None:
        raise click.UsageError("Missing option '--control' (the ground control CSV)")
    if s["model"] == "-" and s["control"] == "-":
        raise click.UsageError("MODEL and --control are both '-'; expected stdin for at most "
                               "one of them")
    unit = settings.angle_unit(s)
    fmt_name = settings.text_format(s)
    model = read_model(s["model"])
    control = read_control(s["control"], s["control_axes"])
    lv = Levels(**{k: s[k] for k in ("alpha", "alpha0") if s[k] is not None})
    try:
        result = orient_absolute(model, control, sigma0=s["sigma0"], levels=lv,
                                 angles=s["angles"])
    except ModelError as exc:  # the files it concerns; exit 1, -o keeps its old target
        if exc.source is None:
            exc.source = f"{model.source} to {control.source}"
        settings.error(str(exc))
        nothing = Output(s["output"], inputs=(s["model"], s["control"]))
        nothing.keep("the model was not oriented")
        with nothing:
            pass
        return 1
    for w in result.warnings:
        settings.warn(w)
    rec = result.to_dict(angle_unit=unit)
    with Output(s["output"], inputs=(s["model"], s["control"])) as out:
        write(rec, fmt_name, out)
    return 0
