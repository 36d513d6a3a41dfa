"""``roorient strip``: a strip of photos joined by successive model connection."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options


def _num(v: Any, digits: int = 6) -> str:
    return "—" if v is None else f"{v + 0.0:.{digits}g}"  # + 0.0: no "-0"


def flatten(rec: dict[str, Any]) -> list[dict[str, Any]]:
    """CSV: one row per photo."""
    return [dict(p) for p in rec["photos"]]


def render(con: Any, rec: dict[str, Any]) -> None:
    from roorient.cli.columns import print_table
    from roorient.cli.report_format import show_id

    u = rec["units"]
    s0 = rec["sigma0"]
    con.print(f"[bold]strip of {len(rec['photos'])} photos, {len(rec['models'])} models[/]  "
              f"(sigma0 = {_num(s0['value'], 4)}, {s0['source']})")
    con.print(f"  lengths in {u['length']}, angles in {u['angle']}")
    cols = [(c, "left" if c == "model" else "right") for c in
            ("model", "N", "m0", "scale", "s(scale)", "transfer", "max |discrepancy|")]
    rows = []
    for m in rec["models"]:
        disc = [max(abs(d["dX"]), abs(d["dY"]), abs(d["dZ"])) for d in m["discrepancies"]]
        rows.append([show_id(f"{m['left']}-{m['right']}"), str(m["n"]), _num(m["m0"], 4),
                     _num(m["scale"]["value"], 8), _num(m["scale"]["std"], 3),
                     str(len(m["transfer_points"])), _num(max(disc), 3) if disc else "—"])
    print_table(con, cols, rows, title="models")
    photos = [show_id(ph["photo"]) for ph in rec["photos"]]  # position and angles apart
    for what, keys, digits in (("projection centres", ("X", "Y", "Z"), 7),
                               ("rotations", ("omega", "phi", "kappa"), 5)):
        names = [{"omega": "ω", "phi": "φ", "kappa": "κ"}.get(k, k) for k in keys]
        cols = [("photo", "left"), *((c, "right") for c in names),
                *((f"s{c}", "right") for c in names)]
        rows = [[name, *(_num(ph[k], digits) for k in keys),
                 *(_num(ph.get("s" + k), 3) for k in keys)]
                for name, ph in zip(photos, rec["photos"])]
        print_table(con, cols, rows, title=f"photos: {what} and their std")
    if rec.get("absolute"):
        from roorient.cli.absolute import render as render_absolute

        render_absolute(con, rec["absolute"])
    if rec["stopped"]:
        con.print(f"  [bold red]stopped:[/] {show_id(rec['stopped'])}")
    con.print()


def write(rec: dict[str, Any], fmt_name: str, out: Any) -> None:
    from roorient.cli.output import console, write_data

    if not write_data(out, rec, fmt_name, lambda: flatten(rec)):
        render(console(out), rec)


@click.command()
@click.argument("file")
@click.option("--photos", default=None, metavar="P1,P2,...",
              help="The photos in strip order (default: the order of their first rows).")
@options.focal_opt
@options.bx_opt
@options.camera_opt
@options.marks_opt
@options.transform_opt
@options.control_opt
@options.control_axes_opt
@options.absolute_angles_opt
@options.sigma0_opt
@options.sigma_image_opt
@options.criterion_opt
@options.snoop_opt
@options.robust_opt
@options.format_opt
@options.output_opt
@options.angle_unit_opt
@options.config_opt
@click.pass_context
def strip(ctx: click.Context, **_: Any) -> int:
    """Join the models of a strip by successive model connection.

    FILE is the long form photo, point, x, y (and optionally sigma, the std of
    each image coordinate); the principal distance from --focal or a
    '# focal: C' line, the first base (the strip's scale) from --bx or a
    '# bx: B' line, by default the first pair's mean x-parallax.  Every consecutive pair
    is oriented as roorient orient does; each model's scale is transferred
    through the points it shares with the previous one, and the common
    projection centre joins them.  The std come from propagating every
    model's full covariance along the strip.  --criterion, --snoop and --robust
    are orient's, for every pair; a point a pair rejects is named in the record
    and is not used in that model or its scale transfer.
    """
    from roorient.absolute.result import orient_absolute
    from roorient.cli import settings
    from roorient.cli.absolute import read_control
    from roorient.cli.output import Output
    from roorient.cli.same_file import check_output
    from roorient.cli.stdin import once
    from roorient.errors import ModelError
    from roorient.io.model_input import Camera, ModelInput
    from roorient.strip.orient import orient_strip
    from roorient.strip.result import to_dict

    p = ctx.params
    check_output(p.get("output"), (p.get("file"), p.get("control"), p.get("camera"),
                                   p.get("marks"), p.get("config_path")))
    s = settings.resolve(ctx)
    photos = None
    if s["photos"]:
        photos = tuple(p.strip() for p in s["photos"].split(",") if p.strip())
        if len(set(photos)) != len(photos):
            raise click.BadParameter(f"{s['photos']!r}; expected each photo once",
                                     param_hint="--photos")
    unit = settings.angle_unit(s)
    fmt_name = settings.text_format(s)
    warnings: list[str] = []
    once(FILE=s["file"], **{"--marks": s["marks"], "--control": s["control"]})
    obs, camera_focal = observations(s, warnings)
    focal = s["focal"] if s["focal"] is not None else camera_focal
    from roorient.plausible import observation_warnings

    warnings += observation_warnings(obs, focal if focal is not None else obs.focal)
    for w in warnings:
        settings.warn(w)
    control = read_control(s["control"], s["control_axes"]) if s["control"] else None
    for value, name in ((s["focal"], "--focal"), (s["bx"], "--bx")):
        if value is not None and not (value > 0 and value < float("inf")):
            raise click.BadParameter(f"{value}; expected a positive number", param_hint=name)
    robust = s["robust"] if s["robust"] not in (None, "none") else None
    res = orient_strip(obs, photos, focal=focal, bx=s["bx"], sigma0=s["sigma0"],
                       sigma_image=s["sigma_image"],
                       criterion=s["criterion"], snoop=bool(s["snoop"]), robust=robust,
                       full_cov=control is not None,
                       interior=obs.cov_factor)
    from roorient.cli.orient import rejected_lines

    for g, rejected in zip(res.geometry, res.rejected):
        for line in rejected_lines({"rejected": rejected}):
            settings.warn(f"model {g.left}-{g.right}: {line}; not used in the model or the "
                          "scale transfer")
    for g, pair in zip(res.geometry, res.models):  # each pair's verdict, when it is not
        adj = pair.adjustment                       # "accepted" (the parallax criterion)
        verdict = adj.verdict if adj is not None else None
        if verdict is not None and verdict["status"] != "accepted":
            settings.warn(f"model {g.left}-{g.right}: {verdict['text']}")
    absolute = None
    control_failed: str | None = None
    if control is not None and res.chained is not None:
        ch = res.chained
        cams = tuple(Camera(p, ch.centres[j], ch.rotations[j]) for j, p in enumerate(res.photos))
        model = ModelInput(obs.source, "strip", ch.points, ch.xyz, cams)
        k = len(res.models)  # the strip's covariance without its k scales
        model_cov = None if res.cov is None else res.cov[k:, k:]
        try:
            absolute = orient_absolute(model, control, sigma0=s["sigma0"],
                                       model_cov=model_cov, angles=s["angles"])
            for w in absolute.warnings:
                settings.warn(w)
        except ModelError as exc:  # the strip itself is still written (exit 1)
            control_failed = (f"{s['control']}: the strip could not be oriented to this "
                              f"control: {exc}")
            settings.error(control_failed)
    rec = to_dict(res, unit, absolute)
    rec["source"] = obs.source
    swap = swapped_columns(obs, res, rec, focal, s)
    if swap:
        settings.warn(swap)
        rec.setdefault("warnings", []).append(swap)
    if control_failed is not None:  # the partial record says what failed
        rec["status"] = "partial"
        rec["error"] = control_failed
    if res.stopped:
        settings.error(f"the strip stopped: {res.stopped}")
    out_ctx = Output(s["output"], inputs=(s["file"],))
    if not res.models:  # exit 1: -o keeps its old target (docs/output.md)
        out_ctx.keep("no model was oriented")
    elif res.stopped is not None or control_failed:
        out_ctx.partial("the strip stopped" if res.stopped is not None
                        else "the strip was not oriented to the control")
    with out_ctx as out:
        write(rec, fmt_name, out)
    return 0 if res.stopped is None and not control_failed else 1


def swapped_columns(obs: Any, res: Any, rec: dict[str, Any], focal: float | None,
                    s: Any) -> str | None:
    """x and y swapped in FILE (``roorient.plausible.swapped_warning``): the strip's first
    pair, when it failed or its m0 is implausible, oriented again with x and y exchanged
    (the parallax criterion, as orient does)."""
    from roorient import plausible
    from roorient.relative.iterate import orient_pair

    order = res.requested or obs.photo_order()
    if s["criterion"] != "parallax" or len(order) < 2:
        return None
    first = rec["models"][0] if rec["models"] else None
    m0 = first.get("m0") if first is not None else None
    weighted = obs.sigma is not None or s["sigma_image"] is not None
    if not plausible.suspect(first is None, m0, weighted, obs.unit):
        return None
    c = focal if focal is not None else obs.focal
    pair = obs.pair(order[0], order[1], focal=c)

    def swapped_m0(p: Any) -> float | None:
        r = orient_pair(p, focal=c, bx=s["bx"], std=False)
        return r.m0 if r.converged else None

    return plausible.swapped_warning(pair, m0, swapped_m0)


def observations(s: Any, warnings: list[str]) -> tuple[Any, float | None]:
    """FILE's observations (long form, through the one reader roorient.io.observations)
    and the camera's focal length: with --camera the raw chain (refinement; with --marks
    the interior orientation first), else as read.  '-' reads stdin (once).  Used by
    strip and bundle."""
    from roorient.cli.stdin import source
    from roorient.io.observations import read_observations

    if s["camera"] is not None:
        from roorient.interior.raw import interior_of, refined_observations
        from roorient.io.camera import read_camera
        from roorient.io.marks import read_marks
        from roorient.plausible import camera_warnings

        camera = read_camera(s["camera"])
        warnings += camera_warnings(camera)
        src, name = source(s["file"])
        rows = list(read_observations(src, name=name, warnings=warnings).photos)
        interiors = None
        if s["marks"] is not None:
            msrc, mname = source(s["marks"])
            interiors = {m.photo: interior_of(camera, m, transform=s["transform"])
                         for m in read_marks(msrc, name=mname, warnings=warnings)}
        return refined_observations(camera, rows, interiors, s["marks"]), camera.focal
    if s["marks"] is not None:
        raise click.UsageError("--marks needs --camera: the calibrated fiducials are in it")
    if "transform" in s.given:
        raise click.UsageError("--transform needs --marks and --camera")
    src, name = source(s["file"])
    return read_observations(src, name=name, warnings=warnings).observations(), None
