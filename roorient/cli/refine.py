"""``roorient refine``: measured image points -> refined image coordinates."""

from __future__ import annotations

from typing import Any

import click

from roorient.cli import options

COLUMNS = ("photo", "point", "x_fiducial", "y_fiducial", "dx_radial", "dy_radial",
           "dx_decentering", "dy_decentering", "dx_refraction", "dy_refraction",
           "dx_curvature", "dy_curvature", "x", "y")


def render(con: Any, rows: list[dict[str, Any]], camera: Any) -> None:
    from rich.table import Table

    from roorient.cli.report_format import show_id

    con.print(f"[bold]refined image coordinates[/] (mm; camera {show_id(camera.source)}, c = "
              f"{camera.focal:g}, principal point {camera.principal_point[0]:g}, "
              f"{camera.principal_point[1]:g}); corrections are added: x = x_fiducial - xp + dx")
    con.print("  rad radial, dec decentering, ref refraction, curv earth curvature")
    t = Table(show_edge=False, pad_edge=False)
    for col in COLUMNS:
        label = col.replace("_fiducial", "_fid").replace("decentering", "dec").replace(
            "refraction", "ref").replace("curvature", "curv").replace("radial", "rad")
        t.add_column(label, justify="left" if col in ("photo", "point") else "right")
    for row in rows:
        t.add_row(show_id(row["photo"]), show_id(row["point"]), *(
            f"{row[c]:.4f}" if c in ("x_fiducial", "y_fiducial", "x", "y") else f"{row[c]:.5f}"
            for c in COLUMNS[2:]))
    con.print(t)


@click.command()
@click.argument("file")
@options.camera_opt
@options.marks_opt
@options.transform_opt
@options.mark_sigma_opt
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
    point.  One row per point (schema roorient/refine/1).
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
                        {"--marks": ("marks", "transform", "mark_sigma"), "no marks": ()},
                        common=("file", "camera", "fmt", "output", "config_path"),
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
                                                  sigma_measured=s["mark_sigma"])
    for w in warnings:
        settings.warn(w)
    refined = refine_photos(camera, photos, interiors, marks_source=s["marks"])
    rows = []
    for rp in refined:
        for row, line in zip(rp.rows(), rp.lines):
            rows.append({"schema": "roorient/refine/1", **row, "line": line})
    fmt_name = settings.text_format(s)
    with Output(s["output"], inputs=(file,)) as out:
        if fmt_name == "table":
            render(console(out), rows, camera)
            return 0
        if fmt_name == "json":
            writer: Any = JsonWriter(out, "roorient/refine/1", key="points")
        elif fmt_name == "jsonl":
            writer = JsonLinesWriter(out)
        else:
            writer = CsvWriter(out, lambda r: {c: r[c] for c in COLUMNS})
        for row in rows:
            writer.write(row)
        writer.close()
    return 0
