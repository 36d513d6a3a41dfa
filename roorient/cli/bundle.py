"""``roorient bundle``: a strip or a block adjusted at once (docs/bundle.md)."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options

PRETTY = {"omega": "ω", "phi": "φ", "kappa": "κ"}
#: rows of the worst points and observations in the table
WORST = 5


def _num(v: Any, digits: int = 6) -> str:
    return "—" if v is None else f"{v + 0.0:.{digits}g}"


def _say(con: Any, text: str) -> None:
    """A line of text wrapped at 80 columns (the console of a pipe is wider)."""
    import textwrap

    con.print(textwrap.fill(text, width=80, subsequent_indent="  "), highlight=False)


def rows(rec: dict[str, Any], what: str) -> list[dict[str, Any]]:
    """CSV: one row per photo (or per point with --csv points)."""
    return [dict(r) for r in rec[what]]


def render(con: Any, rec: dict[str, Any]) -> None:
    """The table (80 columns): verdict, sigma0 and m0, the datum, the photos, the worst
    points and observations."""
    from rich.table import Table

    from roorient.cli.report_format import show_id

    st, u = rec["statistics"], rec["units"]
    ang = u["angle"]
    con.print(f"[bold]bundle of {len(rec['photos'])} photos, {len(rec['points'])} points[/]"
              f"  ({st['n_image']} image coordinates, f = {st['dof']})")
    _say(con, f"verdict: {show_id(rec['verdict']['text'])}")
    s0 = st["sigma0"]
    con.print(f"sigma0 = {_num(s0['value'], 4)} ({s0['source']}), m0 = {_num(st['m0'], 4)}"
              f" (image unit {u['image']})")
    gt = st["global_test"]
    if gt is not None:
        con.print(f"global test: T = {_num(gt['statistic'], 5)}, interval "
                  f"{_num(gt['chi2_interval'][0], 5)}..{_num(gt['chi2_interval'][1], 5)}: "
                  + ("passed" if gt["passed"] else "failed"))
    con.print(f"datum: {rec['datum']['kind']}"
              + (f" (over the {rec['datum']['over']})" if "over" in rec["datum"] else ""))
    for title, keys, digits in (
            (f"photos: projection centres ({u['length']})", ("X", "Y", "Z"), None),
            (f"photos: rotations ({ang})", ("omega", "phi", "kappa"), 4)):
        t = Table(title=title, show_edge=False, pad_edge=False)
        t.add_column("photo")
        for k in keys:
            t.add_column(PRETTY.get(k, k), justify="right")
        for k in keys:
            t.add_column("s" + PRETTY.get(k, k), justify="right")
        for ph in rec["photos"]:
            t.add_row(show_id(ph["photo"]),
                      *(f"{ph[k]:.3f}" if digits is None else _num(ph[k], digits)
                        for k in keys), *(_num(ph["s" + k], 3) for k in keys))
        con.print(t)
    pts = sorted(rec["points"], key=lambda p: -max(p[k] or 0.0 for k in ("sX", "sY", "sZ")))
    p = Table(title=f"the {min(WORST, len(pts))} least precise points", show_edge=False,
              pad_edge=False)
    for col in ("point", "role", "rays", "X", "Y", "Z", "sX", "sY", "sZ"):
        p.add_column(col, justify="left" if col in ("point", "role") else "right")
    for q in pts[:WORST]:
        p.add_row(show_id(q["point"]), q["role"], str(q["n_rays"]),
                  *(f"{q[k]:.2f}" for k in ("X", "Y", "Z")),
                  *(_num(q[k], 2) for k in ("sX", "sY", "sZ")))
    con.print(p)
    obs = rec.get("observations")
    if obs:
        def worst(o: dict[str, Any]) -> float:
            return max(abs(o["wx"] or 0.0), abs(o["wy"] or 0.0))
        o = Table(title=f"the {min(WORST, len(obs))} largest tests of the image points",
                  show_edge=False, pad_edge=False)
        sym = "w" if st["test"] == "baarda_w" else "τ"  # Pope's tau without --sigma0
        for col in ("photo", "point", "vx", "vy", "rx", "ry", sym + "x", sym + "y"):
            o.add_column(col, justify="left" if col in ("photo", "point") else "right")
        for r in sorted(obs, key=worst, reverse=True)[:WORST]:
            o.add_row(show_id(r["photo"]), show_id(r["point"]),
                      *(_num(r[k], 3) for k in ("vx", "vy", "rx", "ry", "wx", "wy")))
        con.print(o)
    chk = rec.get("check")
    if chk:
        _say(con, "check points: rmse " + ", ".join(
            f"{a} {_num(chk['rmse'][a], 3)}" for a in "XYZ") + "; predicted " + ", ".join(
            f"{a} {_num(chk['predicted'][a], 3)}" for a in "XYZ"))
    con.print()


@click.command()
@click.argument("file")
@options.focal_opt
@options.camera_opt
@options.marks_opt
@options.transform_opt
@options.control_opt
@options.control_axes_opt
@click.option("--approx", "approx", type=click.Path(dir_okay=False), default=None,
              help="Approximate exterior orientations (CSV photo,X,Y,Z,omega,phi,kappa; "
              "radians) instead of the automatic ones.")
@click.option("--centres", "centres", type=click.Path(dir_okay=False), default=None,
              help="Measured camera centres (CSV photo,X,Y,Z,sx,sy,sz), as observations.")
@click.option("--datum", "datum", type=click.Choice(["points", "photos"]), default="points",
              show_default=True, help="Without control (a free network): the inner "
              "constraints over the points or over the photos' centres (the minimum trace "
              "of their covariance).")
@click.option("--covariance", "covariance", default=None, metavar="IDS",
              help="Photos and points (comma-separated ids) whose full covariance, with "
              "the cross blocks, the record keeps (\"covariance\").")
@options.sigma_image_opt
@options.sigma0_opt
@options.alpha_opt
@options.alpha0_opt
@options.beta_opt
@options.snoop_opt
@options.robust_opt
@options.residuals_opt
@click.option("--csv", "csv_what", type=click.Choice(["photos", "points"]), default="photos",
              show_default=True, help="What --format csv writes.")
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def bundle(ctx: click.Context, **_: Any) -> int:
    """Adjust a strip or a block of photos at once (a bundle adjustment).

    FILE is the long form photo, point, x, y (and optionally sigma), image
    coordinates reduced to the principal point; the principal distance from
    --focal, the camera file or a '# focal: C' line.  Without --control the
    block is a free network (inner constraints over the points, or the photos'
    centres with --datum photos).  Exit 1 when
    the adjustment does not converge or the block cannot be adjusted.
    """
    from roorient.bundle import run_bundle
    from roorient.bundle.result import encode
    from roorient.cli import settings
    from roorient.cli.absolute import read_control
    from roorient.cli.output import Output, console, write_data
    from roorient.cli.same_file import check_output
    from roorient.cli.strip_command import observations
    from roorient.errors import ModelError
    from roorient.io.exterior import read_centres, read_exterior
    from roorient.stats import Levels

    p = ctx.params
    check_output(p.get("output"), (p.get("file"), p.get("control"), p.get("camera"),
                                   p.get("marks"), p.get("approx"), p.get("centres"),
                                   p.get("config_path")))
    s = settings.resolve(ctx)
    warnings: list[str] = []
    focal = s["focal"]
    if focal is not None and not (focal > 0 and focal < float("inf")):
        raise click.BadParameter(f"{focal}; expected a positive number", param_hint="--focal")
    obs, camera_focal = observations(s, warnings)
    focal = focal if focal is not None else camera_focal
    if focal is None:
        focal = obs.focal
    if focal is None:
        raise click.UsageError(f"{obs.source}: no principal distance; expected --focal C, "
                               "--camera or a '# focal: C' line in it")
    from roorient.plausible import observation_warnings

    warnings += observation_warnings(obs, focal)
    control = read_control(s["control"], s["control_axes"]) if s["control"] else None
    centres = read_centres(s["centres"], warnings=warnings) if s["centres"] else None
    approx = read_exterior(s["approx"], warnings=warnings) if s["approx"] else None
    for w in warnings:
        settings.warn(w)
    warnings.clear()
    robust = s["robust"] if s["robust"] not in (None, "none") else None
    if robust is not None and s["snoop"]:
        raise click.UsageError("--snoop and --robust: expected one of them")
    try:
        res = run_bundle(obs, focal, control=control, centres=centres, approx=approx,
                         sigma_image=s["sigma_image"], sigma0=s["sigma0"],
                         snoop=bool(s["snoop"]), robust=robust, angle_unit=settings.angle_unit(s),
                         levels=Levels(**{k: s[k] for k in ("alpha", "alpha0", "beta")
                                          if s[k] is not None}),
                         datum=s["datum"] or "points", warnings=warnings,
                         covariance=tuple(x.strip() for x in (s["covariance"] or "").split(",")
                                          if x.strip()))
    except ModelError as exc:  # exit 1: -o keeps its old target (docs/output.md)
        settings.error(f"{obs.source}: {exc.message}")
        nothing = Output(s["output"], inputs=(s["file"],))
        nothing.keep("the block was not adjusted")
        with nothing:
            pass
        return 1
    for w in warnings:
        settings.warn(w)
    rec = encode(res, residuals=s["residuals"] is not False)
    for r in rec["rejected"]:
        settings.warn(f"rejected: {r['coordinate']} of point {r['point']}"
                      + (f" on photo {r['photo']}" if r["photo"] else ""))
    if rec["verdict"]["status"] not in ("accepted", "failed"):
        settings.warn(rec["verdict"]["text"])
    if rec["status"] != "ok":
        settings.error(rec["error"])
    fmt_name = settings.text_format(s)
    out_ctx = Output(s["output"], inputs=(s["file"],))
    if rec["status"] != "ok":  # nothing succeeded: -o keeps its old target
        out_ctx.keep("the block was not adjusted")
    with out_ctx as out:
        if not write_data(out, rec, fmt_name, lambda: rows(rec, s["csv_what"])):
            render(console(out), rec)
    return 0 if rec["status"] == "ok" else 1

