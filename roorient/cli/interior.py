"""``roorient interior``: the interior orientation of photos from their measured marks."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options


def _num(v: Any, digits: int = 6) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def flatten(rec: dict[str, Any]) -> dict[str, Any]:
    """One CSV row per photo."""
    row: dict[str, Any] = {k: rec.get(k) for k in ("photo", "status", "transform", "n",
                                                   "redundancy")}
    for name, p in (rec.get("parameters") or {}).items():
        row[name], row[name + "_std"] = p["value"], p["std"]
    for key, value in (rec.get("derived") or {}).items():
        row[key] = value
    row["s0"] = rec.get("s0")
    row["std_from"] = rec.get("std_from")
    rmse = rec.get("rmse") or {}
    row["rmse_x"], row["rmse_y"] = rmse.get("x"), rmse.get("y")
    st = rec.get("statistics") or {}
    row["outliers"] = " ".join(st.get("outliers") or [])
    row["angle_unit"] = (rec.get("units") or {}).get("angle")
    row["error"] = rec.get("error")
    return row


def render(con: Any, rec: dict[str, Any]) -> None:
    """The report of one photo."""
    from rich.table import Table

    from roorient.cli.report_format import show_id

    title = f"photo {show_id(rec.get('photo'))}  ({show_id(rec.get('source'))})"
    if rec["status"] != "ok":
        con.print(f"[bold red]{title}: FAILED[/]  {show_id(rec.get('error'))}")
        return
    units = rec["units"]
    con.print(f"[bold]{title}[/]")
    con.print(f"  {rec['transform']}: measured (u, v) -> fiducial (x, y) mm")
    st = rec["statistics"]
    gt = st.get("global_test")
    con.print(f"  N = {rec['n']} fiducials   redundancy = {rec['redundancy']}   s0 = "
              f"{_num(rec['s0'], 4)} ({units['s0']})")
    con.print(f"  rmse x = {_num(rec['rmse']['x'], 4)}  y = {_num(rec['rmse']['y'], 4)} mm")
    if gt is not None:
        con.print(f"  global test: T = {_num(gt['statistic'], 4)}, chi2({gt['dof']}) interval "
                  f"[{_num(gt['chi2_interval'][0], 4)}, {_num(gt['chi2_interval'][1], 4)}]: "
                  f"{'passed' if gt['passed'] else 'REJECTED'}")
    std_from = rec.get("std_from")
    if std_from is not None:
        con.print("  std from " + (f"the a priori sigma0 = {_num(rec['sigma0']['value'], 4)}"
                                   if std_from == "sigma0" else "s0 (no a priori sigma0)"))
    t = Table(show_edge=False, pad_edge=False)
    for col in ("parameter", "value", "std"):
        t.add_column(col, justify="left" if col == "parameter" else "right")
    for name, p in rec["parameters"].items():
        t.add_row(name, _num(p["value"], 10), _num(p["std"], 3))
    con.print(t)
    d = rec["derived"]
    con.print(f"  scale x = {_num(d['scale_x'], 8)}  y = {_num(d['scale_y'], 8)} mm per unit")
    if d["mirrored"]:
        con.print("  mirrored (left-handed marks)")
    con.print(f"  rotation = {_num(d['rotation'], 6)}   non-orthogonality = "
              f"{_num(d['non_orthogonality'], 4)} {units['angle']}")
    if rec.get("residuals"):
        test = "w" if st["test"] == "baarda_w" else "tau"
        from roorient.cli.columns import print_table

        cols = [("fiducial", "left"), *((c, "right") for c in (
            "vx", "vy", "r_x", "r_y", f"{test}_x", f"{test}_y")), ("", "left")]
        print_table(con, cols, [
            [show_id(row["fiducial"]), f"{row['vx']:.4f}", f"{row['vy']:.4f}",
             f"{row['r_x']:.3f}", f"{row['r_y']:.3f}", _num(row["w_x"], 3),
             _num(row["w_y"], 3), "outlier" if row["outlier"] else ""]
            for row in rec["residuals"]],
            title=f"  residuals (fitted - calibrated, mm); |{test}| critical "
                  f"{_num(st['critical_value'], 4)}")
    for rej in st.get("rejected") or []:
        con.print(f"  rejected by snooping: fiducial {show_id(rej['fiducial'])} "
                  f"(line {rej['line']}), "
                  f"|{rej['test']}| = {abs(rej['value']):.3g} > {rej['critical']:.3g}")
    if st.get("outliers"):
        con.print(f"  [bold red]outliers:[/] {show_id(', '.join(st['outliers']))}")
    if st.get("note"):
        con.print(f"  note: {st['note']}")
    con.print()


@click.command()
@click.argument("file")
@options.camera_opt
@options.transform_opt
@options.mark_sigma_opt
@options.sigma0_opt
@options.alpha_opt
@options.alpha0_opt
@options.snoop_opt
@options.residuals_opt
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def interior(ctx: click.Context, **_: Any) -> int:
    """Interior orientation of every photo in FILE from its measured fiducial marks.

    FILE is a CSV with columns photo, fiducial, x, y (the marks as measured, in
    comparator or pixel units; several photos per file); '-' reads stdin.  The
    calibrated fiducials come from --camera.  Least squares from the measured to the
    calibrated coordinates, one record per photo (schema roorient/interior/1), with the
    statistics of adjust (global test with --sigma0, redundancy numbers, w/tau,
    outliers; --snoop removes bad marks).
    """
    import sys

    from roorient.cli import settings
    from roorient.cli.output import CsvWriter, JsonLinesWriter, JsonWriter, Output, console
    from roorient.cli.same_file import check_output
    from roorient.errors import ModelError
    from roorient.interior.raw import interiors_of
    from roorient.interior.record import to_dict
    from roorient.interior.transform import SCHEMA
    from roorient.io.camera import read_camera
    from roorient.io.marks import read_marks
    from roorient.stats import Levels

    check_output(ctx.params.get("output"), (ctx.params.get("file"), ctx.params.get("camera"),
                                            ctx.params.get("config_path")))
    s = settings.resolve(ctx)
    if s["camera"] is None:
        raise click.UsageError("--camera is required: the calibrated fiducials are in it")
    camera = read_camera(s["camera"])
    from roorient.plausible import camera_warnings

    warnings: list[str] = camera_warnings(camera)
    file = s["file"]
    photos = read_marks(sys.stdin.buffer if file == "-" else file,
                        name="<stdin>" if file == "-" else None, warnings=warnings)
    for w in warnings:
        settings.warn(w)
    levels = Levels(**{k: s[k] for k in ("alpha", "alpha0") if s[k] is not None})
    unit = settings.angle_unit(s)
    lean = s["residuals"] is False
    records = []
    fits = interiors_of(camera, photos, transform=s["transform"],
                        sigma_measured=s["mark_sigma"], sigma0=s["sigma0"],
                        snoop=bool(s["snoop"]), levels=levels)
    for ph, res in zip(photos, fits):
        try:
            if isinstance(res, ModelError):
                raise res
            rec = to_dict(res, angle_unit=unit, residuals=not lean)
        except ModelError as exc:
            settings.error(str(exc))
            rec = {"schema": SCHEMA, "photo": ph.photo, "source": ph.source,
                   "status": "failed", "error": str(exc), "line": exc.line, "n": ph.n,
                   "units": {"angle": unit}}
        records.append(rec)
    ok = any(r["status"] == "ok" for r in records)
    fmt_name = settings.text_format(s)
    out_ctx = Output(s["output"], inputs=(file,))
    if not ok:  # exit 1: -o keeps its old target (docs/output.md)
        out_ctx.keep("no photo was oriented")
    elif not all(r["status"] == "ok" for r in records):
        out_ctx.partial("a photo was not oriented")
    with out_ctx as out:
        if fmt_name == "json":
            writer: Any = JsonWriter(out, SCHEMA, key="photos")
        elif fmt_name == "jsonl":
            writer = JsonLinesWriter(out)
        elif fmt_name == "csv":
            writer = CsvWriter(out, flatten)
        else:
            con = console(out)
            for rec in records:
                render(con, rec)
            writer = None
        if writer is not None:
            for rec in records:
                writer.write(rec)
            writer.close()
    return 0 if all(r["status"] == "ok" for r in records) else 1
