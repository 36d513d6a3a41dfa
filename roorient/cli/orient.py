"""``roorient orient``: relative orientation of a stereo pair from image coordinates."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options

PRETTY = {"by": "by", "bz": "bz", "omega": "ω", "phi": "φ", "kappa": "κ"}


def _num(v: Any, digits: int = 6) -> str:
    if v is None:
        return "—"
    return f"{v:.{digits}g}"


def flatten(rec: dict[str, Any]) -> dict[str, Any]:
    """One CSV row per pair."""
    row: dict[str, Any] = {"model": rec.get("model"), "status": rec.get("status"),
                           "n": rec.get("n"), "redundancy": rec.get("redundancy"),
                           "focal": rec.get("focal"), "bx": rec.get("bx")}
    els = rec.get("elements") or {}
    for name in PRETTY:
        e = els.get(name) or {}
        row[name] = e.get("value")
        row[name + "_std"] = e.get("std")
        if e.get("std_interior") is not None:  # the raw chain: the two parts of the std
            row[name + "_std_image"] = e.get("std_image")
            row[name + "_std_interior"] = e.get("std_interior")
    for key in ("m0", "iterations", "converged", "tolerance"):
        row[key] = rec.get(key)
    row["angle_unit"] = (rec.get("units") or {}).get("angle")
    row["error"] = rec.get("error")
    row["criterion"] = rec.get("criterion")
    if "n_accepted" in rec:
        row["n_accepted"] = rec["n_accepted"]
    return row


def rejected_lines(rec: dict[str, Any]) -> list[str]:
    """One line per rejected point: its id, line and test value."""
    out = []
    for e in rec.get("rejected") or []:
        where = f" (line {e['line']})" if e.get("line") else ""
        if e.get("w") is None:
            why = e.get("reason") or "no test value"
        else:
            why = f"test value {e['w']:.3g}, residual {e['v']:.4g}"
        out.append(f"point {e['point']}{where} rejected: {why}")
    return out


def render(con: Any, rec: dict[str, Any], result: Any = None) -> None:
    """The human-readable report of one orientation, in 80 columns: the verdict, the
    global test and the outliers of the final differential adjustment
    (``result.adjustment``, the object its JSON comes from), then the elements, the
    iterations and the model points."""
    from rich.markup import escape
    from rich.table import Table

    from roorient.cli.report import global_line, m0_text, wrapped
    from roorient.cli.report_format import num, show_id

    title = f"pair {show_id(rec.get('model'))}"
    if rec.get("source"):
        title += f"  ({show_id(rec['source'])})"
    if "elements" not in rec:
        con.print(f"[bold red]{title}: FAILED[/]  {show_id(rec.get('error'))}")
        return
    units = rec["units"]
    state = "converged" if rec["converged"] else "[bold red]NOT CONVERGED[/]"
    criterion = rec.get("criterion", "parallax")
    con.print(f"[bold]{title}[/]  {state}")
    if criterion != "parallax":
        con.print(f"  criterion: {criterion}")
    adj = result.adjustment if result is not None else None
    if adj is not None:
        verdict = dict(adj.verdict)
        # orient has no --snoop (yet): the adjust hint does not apply here
        verdict["text"] = verdict["text"].replace("; rerun with --snoop", "")
        style = {"accepted": "green", "not_testable": "yellow"}.get(verdict["status"], "red")
        wrapped(con, f"verdict: [{style}]{verdict['text']}[/]")
    con.print(f"  N = {rec['n']}   f = {rec['redundancy']}   focal c = {_num(rec['focal'])}   "
              f"bx = {_num(rec['bx'])} {units['image']} (fixed)")
    if adj is not None:
        con.print(f"  m0 = {m0_text(adj.m0, rec['units']['image'], adj.weighting)}"
                  + (f"   σ0 = {num(adj.sigma0, 4)} (a priori)"
                     if adj.sigma0_source == "a priori" else ""))
        con.print(f"  {global_line(adj)}")
        obs = adj.obs_stats
        out = [f"{show_id(p)} ({'w' if obs.test == 'baarda_w' else 'τ'} = {obs.w[i]:.2f})"
               for i, p in enumerate(adj.points) if obs.outlier[i]]
        none = "no test (f = 0)" if rec["redundancy"] == 0 else "none"
        wrapped(con, f"outliers: {', '.join(out) if out else none}")
    else:
        s0 = rec.get("sigma0") or {}
        wrapped(con, f"m0 = {_num(rec.get('m0'))} {escape('[' + units['m0'] + ']')}   "
                f"sigma0 used = {_num(s0.get('value'))} ({s0.get('source') or 'none'})")
    for w in rec.get("warnings") or []:
        wrapped(con, f"[yellow]warning:[/] {show_id(w)}")
    con.print(f"  iterations = {rec['iterations']} (max {rec['max_iter']}), tolerance "
              f"{_num(rec['tolerance'], 3)} (|db_y|/bx, |db_z|/bx, rad)")
    con.print("  convention: image z = -c; M = Mκ·Mφ·Mω (object to image); left image "
              "fixed;")
    con.print("  model X along bx, Z up")
    t = Table(show_edge=False, pad_edge=False)
    inner = (rec.get("precision") or {}).get("interior")  # std = image (+) interior part
    for col, justify in (("element", "left"), ("unit", "left"), ("value", "right"),
                         ("std", "right"), *((("image", "right"), ("interior", "right"))
                                            if inner else ())):
        t.add_column(col, justify=justify)
    for name, label in PRETTY.items():
        e = rec["elements"][name]
        unit = units["angle"] if name in ("omega", "phi", "kappa") else units["image"]
        t.add_row(label, unit, _num(e["value"], 8), _num(e["std"], 3),
                  *((_num(e.get("std_image"), 3), _num(e.get("std_interior"), 3))
                    if inner else ()))
    con.print(t)
    if rec.get("history"):
        h = Table(title="iterations", show_edge=False, pad_edge=False)
        for col in ("k", "largest correction", "rms p_y", "m0"):
            h.add_column(col, justify="right")
        for row in rec["history"]:
            h.add_row(str(row["iteration"]), _num(row["max_correction"], 3),
                      _num(row["rms_py"], 4), _num(row.get("m0"), 4))
        con.print(h)
    corr = rec.get("correlation")
    if corr and rec.get("criterion", "parallax") != "parallax":
        names = [PRETTY[n] for n in PRETTY]
        con.print(f"  correlation (lower triangle of {', '.join(names)}):")
        con.print("    " + "  ".join(
            f"{names[i]}: " + " ".join(f"{corr[i][j]:.2f}" for j in range(i))
            for i in range(1, 5)))
    if rec.get("image_rms"):
        rms = rec["image_rms"]
        con.print(f"  image residual rms: all {_num(rms['all'], 4)}")
        con.print(f"    left x1 {_num(rms['x1'], 4)}  y1 {_num(rms['y1'], 4)}   "
                  f"right x2 {_num(rms['x2'], 4)}  y2 {_num(rms['y2'], 4)}")
    if rec.get("independent"):
        _render_independent(con, rec["independent"], units)
    for line in rejected_lines(rec):
        con.print(f"  {line}")
    if rec.get("points"):
        _points(con, rec, adj)
    if rec.get("error"):
        con.print(f"  [bold red]error:[/] {show_id(rec['error'])}")
    con.print()


def _independent_record(pair: Any, result: Any, s: Any, unit: str) -> dict[str, Any]:
    """``--elements independent``: the record's ``independent`` block
    (``roorient.relative.independent.independent_record``)."""
    from roorient.relative.independent import independent_record
    from roorient.relative.iterate import MAX_ITER, TOL
    from roorient.relative.rays import check_pair

    p = check_pair(pair, s["focal"], s["bx"])
    return independent_record(p, result, unit, sigma0=s["sigma0"],
                              tol=s["tol"] if s["tol"] is not None else TOL,
                              max_iter=s["max_iter"] if s["max_iter"] is not None
                              else MAX_ITER)


def _render_independent(con: Any, block: dict[str, Any], units: dict[str, Any]) -> None:
    """The independent elements of ``--elements independent``: base fixed along X."""
    from rich.table import Table

    con.print(f"  independent totals: base fixed, b = {_num(block['b'], 8)} {units['image']}; "
              f"m0 = {_num(block.get('m0'), 4)}")
    t = Table(show_edge=False, pad_edge=False)
    for col, justify in (("element", "left"), ("unit", "left"), ("value", "right"),
                         ("std", "right")):
        t.add_column(col, justify=justify)  # type: ignore[arg-type]
    for name, label in (("kappa1", "κ′"), ("phi1", "φ′"), ("kappa2", "κ″"), ("phi2", "φ″"),
                        ("omega2", "ω″")):
        e = block["elements"][name]
        t.add_row(label, units["angle"], _num(e["value"], 8), _num(e["std"], 3))
    con.print(t)


def _points(con: Any, rec: dict[str, Any], adj: Any) -> None:
    """The model points with their std (σX, σY, σZ), then the final residuals: y-parallax
    v (µm when the image unit is mm), r, test value and markers; the four image residuals
    for the collinearity criterion.  Two tables, so that each fits 80 columns."""
    from rich.table import Table

    from roorient.cli.report_format import fixed, show_id
    from roorient.verdict import readable_unit

    ru, kv = readable_unit(rec["units"]["image"])
    p = Table(title="model points (Kraus: X along bx, Z up) and their std",
              show_edge=False, pad_edge=False)
    p.add_column("point", overflow="fold")
    for col in ("X", "Y", "Z", "σX", "σY", "σZ"):
        p.add_column(col, justify="right", no_wrap=True)
    for row in rec["points"]:
        p.add_row(show_id(row["point"]), *(_num(row.get(k), 6) for k in ("X", "Y", "Z")),
                  *(_num(row.get(k), 3) for k in ("sX", "sY", "sZ")))
    con.print(p)
    collinear = rec.get("criterion") == "collinearity"
    if rec.get("criterion") == "coplanarity":
        _coplanarity_residuals(con, rec, ru, kv)
        return
    obs = adj.obs_stats if adj is not None else None
    at = {pt: i for i, pt in enumerate(adj.points)} if adj is not None else {}
    q = Table(title="final residuals", show_edge=False, pad_edge=False)
    q.add_column("point", overflow="fold")
    cols = ([f"{k} [{ru}]" for k in ("vx1", "vy1", "vx2", "vy2")] if collinear
            else [f"v [{ru}]", "r", "w" if obs is not None and obs.test == "baarda_w" else "τ"])
    for col in cols:
        q.add_column(show_id(col), justify="right", no_wrap=True)
    q.add_column("markers", overflow="fold")
    for row in rec["points"]:
        marks = [] if row.get("accepted", True) else ["rejected"]
        if collinear:
            cells = ["—" if row.get(k) is None else fixed(row[k] * kv, 0.005, 2)
                     for k in ("vx1", "vy1", "vx2", "vy2")]
        else:
            v = row.get("v")
            cells = ["—" if v is None else fixed(v * kv, 0.005, 2)]  # no "-0.00"
            i = at.get(row["point"])
            if obs is not None and i is not None:
                w = obs.w[i]
                cells += [f"{obs.r[i]:.2f}", "—" if w != w else f"{w:.2f}"]
                marks = list(obs.markers(i)) + marks
            else:
                cells += ["", ""]
        q.add_row(show_id(row["point"]), *cells, " ".join(marks))
    con.print(q)


def _coplanarity_residuals(con: Any, rec: dict[str, Any], ru: str, kv: float) -> None:
    """The coplanarity criterion's final residuals: the paper's y-parallax p_y (µm when
    the image unit is mm), the determinant f = B . (r_L x r_R) in its own unit (mm^3 at
    model scale, not a length), its r and test value."""
    from rich.table import Table

    from roorient.cli.report_format import fixed, show_id

    unit = str(rec["units"].get("m0", "")).split(" ")[0] or "1"
    q = Table(title="final residuals", show_edge=False, pad_edge=False)
    q.add_column("point", overflow="fold")
    for col in (f"p_y [{ru}]", f"f [{unit}]", "r", "τ" if rec["points"][0].get("test")
                != "baarda_w" else "w"):
        q.add_column(show_id(col), justify="right", no_wrap=True)
    q.add_column("markers", overflow="fold")
    for row in rec["points"]:
        py, f, r, w = row.get("py"), row.get("f"), row.get("r"), row.get("w")
        marks = (["outlier"] if row.get("outlier") else []) + \
            ([] if row.get("accepted", True) else ["rejected"])
        q.add_row(show_id(row["point"]), "—" if py is None else fixed(py * kv, 0.005, 2),
                  _num(f, 4), "—" if r is None else f"{r:.2f}",
                  "—" if w is None else f"{w:.2f}", " ".join(marks))
    con.print(q)


@click.command()
@click.argument("file")
@options.focal_opt
@options.bx_opt
@click.option("--left", default=None, help="Long form (photo, point, x, y): the left photo "
              "(default: the first in the file).")
@click.option("--right", default=None, help="Long form: the right photo (default: the second).")
@options.camera_opt
@options.marks_opt
@options.transform_opt
@options.sigma0_opt
@options.sigma_image_opt
@options.criterion_opt
@options.elements_opt
@options.snoop_opt
@options.robust_opt
@click.option("--tol", type=float, default=None,
              help="Stop when every correction is below TOL: |db_y|/bx, |db_z|/bx and the "
              "angles in rad (default 1e-10).")
@click.option("--max-iter", type=int, default=None, help="Most iterations (default 50).")
@options.residuals_opt
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def orient(ctx: click.Context, **_: Any) -> int:
    """Relative orientation of the stereo pair in FILE from image coordinates.

    FILE is a CSV with columns point, x1, y1, x2, y2 (left and right image,
    reduced to the principal point, in the unit of c) and optionally sigma
    (the std of each image coordinate); '-' reads stdin.  Dependent relative
    orientation (by, bz, ω, φ, κ; bx fixed), by default by iterating
    Jochmann's eq. (1) about the diagonalising centre until the model is free of
    y-parallax (--criterion picks another estimator).  --snoop / --robust reject
    mismatched points through the same code as `roorient adjust`.
    """

    from roorient.cli import settings
    from roorient.cli.orient_input import read_pair
    from roorient.cli.output import CsvWriter, JsonLinesWriter, Output, console
    from roorient.cli.output import dumps as json_dumps
    from roorient.cli.same_file import check_output
    from roorient.errors import ModelError
    from roorient.relative.iterate import MAX_ITER, TOL, orient_pair
    from roorient.relative.result import SCHEMA

    check_output(ctx.params.get("output"), (ctx.params.get("file"), ctx.params.get("camera"),
                                            ctx.params.get("marks"),
                                            ctx.params.get("config_path")))  # before any read
    s = settings.resolve(ctx)
    file, focal, bx, tol, max_iter = s["file"], s["focal"], s["bx"], s["tol"], s["max_iter"]
    for value, name in ((focal, "--focal"), (tol, "--tol"), (bx, "--bx")):
        if value is not None and not value > 0:
            raise click.BadParameter(f"{value}; expected a positive number", param_hint=name)
    if max_iter is not None and max_iter < 1:
        raise click.BadParameter(f"{max_iter}; expected at least 1", param_hint="--max-iter")
    unit = settings.angle_unit(s)
    fmt_name = settings.text_format(s)
    no_residuals = s["residuals"] is False
    warnings: list[str] = []
    pair = read_pair(s, warnings)  # a pair file, or the long form (cli/orient_input.py)
    from roorient.relative.sanity import focal_warning

    unit_warning = focal_warning(pair, focal)
    if unit_warning:
        warnings.append(unit_warning)
    for w in warnings:
        settings.warn(w)
    rec: dict[str, Any]
    result: Any = None
    try:
        robust = s["robust"] if s["robust"] not in (None, "none") else None
        result = orient_pair(pair, focal=focal, bx=bx, sigma0=s["sigma0"],
                             sigma_image=s["sigma_image"],
                             tol=tol if tol is not None else TOL,
                             max_iter=max_iter if max_iter is not None else MAX_ITER,
                             criterion=s["criterion"], snoop=bool(s["snoop"]), robust=robust)
        for w in result.warnings:
            settings.warn(w)
        rec = result.to_dict(angle_unit=unit, residuals=not no_residuals)
        from roorient.relative.weighting import sigma0_hint

        gt = result.adjustment.global_test if result.adjustment is not None else None
        hint = sigma0_hint(s["sigma0"], s["sigma_image"], pair.sigma is not None,
                           s["criterion"], None if not gt else bool(gt.passed))
        if hint:
            settings.warn(hint)
            warnings.append(hint)
        noted = [*s.notes, *warnings, *rec.get("warnings", [])]  # in the record, as on stderr
        if noted:
            rec["warnings"] = noted
        for line in rejected_lines(rec):
            settings.warn(f"pair '{rec['model']}': {line}")
        if s["elements"] == "independent" and result.converged:
            rec["independent"] = _independent_record(pair, result, s, unit)
        if no_residuals:
            rec.pop("adjustment", None)
    except ModelError as exc:
        rec = {"schema": SCHEMA, "model": pair.name, "source": pair.source,
               "status": "failed", "error": str(exc), "line": exc.line,
               "criterion": s["criterion"], "n": pair.n,
               "redundancy": max(pair.n - 5, 0), "units": {"angle": unit}}
    from roorient import plausible

    if s["criterion"] == "parallax" and plausible.suspect(
            rec["status"] != "ok", rec.get("m0"), pair.sigma is not None, pair.unit):
        def swapped_m0(p: Any) -> float | None:
            r = orient_pair(p, focal=focal, bx=bx, std=False)
            return r.m0 if r.converged else None

        swap = plausible.swapped_warning(pair, rec.get("m0") if rec["status"] == "ok"
                                         else None, swapped_m0)
        if swap:
            settings.warn(swap)
            rec.setdefault("warnings", []).append(swap)
    if rec["status"] != "ok":
        settings.error(f"pair '{rec['model']}' failed: {rec['error']}")
    out_ctx = Output(s["output"], inputs=(file,))
    if rec["status"] != "ok":  # nothing succeeded: -o keeps its old target
        out_ctx.keep("the pair was not oriented")
    with out_ctx as out:
        if fmt_name == "json":
            out.write(json_dumps(rec) + "\n")
        elif fmt_name == "jsonl":
            writer: Any = JsonLinesWriter(out)
            writer.write(rec)
            writer.close()
        elif fmt_name == "csv":
            writer = CsvWriter(out, flatten)
            writer.write(rec)
            writer.close()
        else:
            render(console(out), rec, result if rec["status"] == "ok" else None)
    return 0 if rec["status"] == "ok" else 1
