"""``roorient refine``: measured image points -> refined image coordinates."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options

COLUMNS = ("photo", "point", "x_fiducial", "y_fiducial", "dx_radial", "dy_radial",
           "dx_decentering", "dy_decentering", "dx_refraction", "dy_refraction",
           "dx_curvature", "dy_curvature", "x", "y")
#: with --marks: the interior orientation's part of the std of x, y (the JSON rows also
#: have ``interior_factor``, which keeps the correlation of the points of one photo)
INTERIOR = ("sx_interior", "sy_interior")


#: the corrections, each added to the fiducial coordinate (the -v table)
CORRECTIONS = COLUMNS[4:12]


def render(con: Any, rows: list[dict[str, Any]], camera: Any, verbose: bool = False) -> None:
    """The refined coordinates with the sum of the corrections (dx, dy); ``verbose``: each
    correction in a table of its own."""
    from roorient.cli.columns import print_table
    from roorient.cli.report_format import show_id

    con.print(f"[bold]refined image coordinates[/] (mm; camera {show_id(camera.source)})")
    con.print(f"  c = {camera.focal:g}, principal point {camera.principal_point[0]:g}, "
              f"{camera.principal_point[1]:g}; x = x_fiducial - xp + dx")
    ids = [[show_id(row["photo"]), show_id(row["point"])] for row in rows]
    cols = [("photo", "left"), ("point", "left"),
            *((c, "right") for c in ("x_fid", "y_fid", "dx [µm]", "dy [µm]", "x", "y"))]
    print_table(con, cols, [
        [*k, f"{row['x_fiducial']:.4f}", f"{row['y_fiducial']:.4f}",
         f"{1000 * sum(row[c] for c in CORRECTIONS[0::2]):.2f}",
         f"{1000 * sum(row[c] for c in CORRECTIONS[1::2]):.2f}", f"{row['x']:.4f}",
         f"{row['y']:.4f}"]
        for k, row in zip(ids, rows)], keys=2)
    if not verbose:
        con.print("  dx, dy: the sum of the corrections, µm (-v: each of them, mm)")
        return
    con.print("  the corrections (mm): rad radial, dec decentering, ref refraction,")
    con.print("  curv earth curvature")
    cols = [("photo", "left"), ("point", "left"), *(
        (c.replace("decentering", "dec").replace("refraction", "ref").replace(
            "curvature", "curv").replace("radial", "rad"), "right") for c in CORRECTIONS)]
    print_table(con, cols, [[*k, *(f"{row[c]:.5f}" for c in CORRECTIONS)]
                            for k, row in zip(ids, rows)], keys=2,
                groups=[[2, 3, 4, 5], [6, 7, 8, 9]])


@click.command()
@click.argument("file")
@options.camera_opt
@options.marks_opt
@options.transform_opt
@options.mark_sigma_opt
@options.sigma0_opt
@options.verbose_opt
@options.format_opt
@options.output_opt
@options.config_opt
@click.pass_context
def refine(ctx: click.Context, **_: Any) -> int:
    """Refined image coordinates of the points in FILE.

    FILE is a CSV with columns photo, point, x, y (one row per measured image point;
    '-' reads stdin).  With --marks each photo first goes through its interior
    orientation (--transform, default affine); without, x, y are in the fiducial
    system, mm.  Then the corrections of the camera file: radial and decentering
    distortion, refraction, earth curvature; the result is reduced to the principal
    point.  One row per point (schema roorient/refine/1); with --marks each has the
    std of x, y from the interior orientation (sx_interior, sy_interior) and, in JSON,
    the factor that keeps their correlation within a photo; --sigma0 is the a priori
    std of unit weight of that adjustment, as in `roorient interior`.
    """
    from roorient.cli import settings
    from roorient.cli.output import CsvWriter, JsonLinesWriter, JsonWriter, Output, console
    from roorient.cli.same_file import check_output
    from roorient.cli.stdin import once, source
    from roorient.interior.raw import interior_of, refine_photos
    from roorient.io.camera import read_camera
    from roorient.io.marks import read_marks
    from roorient.io.observations import read_observations

    check_output(ctx.params.get("output"), (ctx.params.get("file"), ctx.params.get("camera"),
                                            ctx.params.get("marks"),
                                            ctx.params.get("config_path")))
    s = settings.resolve(ctx)
    if s["camera"] is None:
        raise click.UsageError("--camera is required")
    settings.check_mode(s, "no marks" if s["marks"] is None else "--marks",
                        {"--marks": ("marks", "transform", "mark_sigma", "sigma0"), "no marks": ()},
                        common=("file", "camera", "fmt", "output", "config_path", "verbose"),
                        label="coordinates already in the fiducial system (no --marks)")
    camera = read_camera(s["camera"])
    warnings: list[str] = []
    file = s["file"]
    once(FILE=file, **{"--marks": s["marks"]})
    src, name = source(file)
    photos = list(read_observations(src, name=name, warnings=warnings).photos)
    interiors = None
    if s["marks"] is not None:
        msrc, mname = source(s["marks"])
        marks = {ph.photo: ph for ph in read_marks(msrc, name=mname, warnings=warnings)}
        interiors = {}
        for ph in photos:  # only the photos observed; one without marks fails below
            if ph.photo in marks and ph.photo not in interiors:
                interiors[ph.photo] = interior_of(camera, marks[ph.photo],
                                                  transform=s["transform"],
                                                  sigma_measured=s["mark_sigma"],
                                                  sigma0=s["sigma0"])
    from roorient import plausible

    warnings += plausible.camera_warnings(camera)
    if interiors is None:  # the coordinates should be mm in the fiducial system
        import numpy as np

        where = str(s["file"]) if file != "-" else "<stdin>"
        warnings.append(plausible.format_warning(
            np.concatenate([ph.x for ph in photos]) if photos else [],
            np.concatenate([ph.y for ph in photos]) if photos else [], camera, where,
            "give --marks (the measured fiducial marks) to transform them") or "")
    for w in warnings:
        if w:
            settings.warn(w)
    refined = refine_photos(camera, photos, interiors, marks_source=s["marks"])
    rows = []
    for rp in refined:
        for row, line in zip(rp.rows(), rp.lines):
            rows.append({"schema": "roorient/refine/1", **row, "line": line})
    fmt_name = settings.text_format(s)
    with Output(s["output"], inputs=(file,)) as out:
        if fmt_name == "table":
            render(console(out), rows, camera, verbose=bool(s["verbose"]))
            return 0
        if fmt_name == "json":
            writer: Any = JsonWriter(out, "roorient/refine/1", key="points")
        elif fmt_name == "jsonl":
            writer = JsonLinesWriter(out)
        else:
            writer = CsvWriter(out, lambda r: {c: r[c] for c in (*COLUMNS, *INTERIOR)
                                               if c in r})
        for row in rows:
            writer.write(row)
        writer.close()
    return 0
