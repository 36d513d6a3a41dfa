"""``roorient design --block SxP`` (the predicted precision and reliability of a planned
block: a table, JSON, CSV) and ``roorient simulate --block SxP --out-dir DIR`` (the same
block's files, with noise): ``roorient.design.block``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import click

#: the parameters of --block (design and simulate)
PARAMS = ("block", "focal", "format_size", "scale", "height", "overlap", "sidelap",
          "points_per_model", "cross_strips", "control", "sigma_control",
          "centres_sigma", "sigma_image", "relief")


def record_schema() -> dict[str, Any]:
    """The JSON Schema of a design --block record, shipped in the package."""
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/design-block-record.json").read_text(
        "utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


def plan(s: Any) -> Any:
    """The ``BlockPlan`` of the settings (usage errors for what does not fit)."""
    from roorient.design.block import BlockPlan

    strips, photos = s["block"]
    c = s["focal"] if s["focal"] is not None else 152.0
    if s["scale"] is not None and s["height"] is not None:
        raise click.UsageError("--photo-scale and --height both give the photo scale; "
                               "expected one")
    scale = s["scale"] if s["scale"] is not None else 10000.0
    if s["height"] is not None:
        scale = s["height"] * 1000.0 / c
    control: Any = s["control"] if s["control"] is not None else "perimeter:4"
    text = str(control).strip().lower()
    if not (text in ("none", "corners") or text.startswith("perimeter")):
        from roorient.cli.absolute import read_control

        control = read_control(str(control))
    if not (math.isfinite(s["relief"]) and s["relief"] >= 0):
        raise click.BadParameter(f"{s['relief']!r}; expected a finite number >= 0 (m)",
                                 param_hint="--relief")
    for name, value, lo in (("--overlap", s["overlap"], 0.55), ("--sidelap", s["sidelap"], 0.1)):
        if not value > lo:
            raise click.BadParameter(f"{value:g}; expected more than {lo:g}: every point of a "
                                     "model is on both of its photos, and the strips share a "
                                     "row (a margin of 5 % of the format)", param_hint=name)
    sigma_image = s["sigma_image"] if s["sigma_image"] is not None else 0.005
    return BlockPlan(strips, photos, c=c, size=s["format_size"], scale=scale,
                     forward=s["overlap"], side=s["sidelap"],
                     layout=int(s["points_per_model"]), relief=s["relief"],
                     cross_strips=bool(s["cross_strips"]), control=control,
                     sigma_control=s["sigma_control"], sigma_centres=s["centres_sigma"],
                     sigma_image=sigma_image)


def _spacings(text: str) -> list[float]:
    key, _, values = text.partition(":")
    try:
        out = [float(v) for v in values.split(",")]
    except ValueError:
        out = []
    if key.strip() != "perimeter" or not out or not all(v > 0 for v in out):
        raise click.BadParameter(f"{text!r}; expected perimeter:I,J,... (bases, > 0)",
                                 param_hint="--sweep")
    return sorted(set(out))


def run(s: Any, fmt_name: str) -> int:
    """design --block (and --sweep perimeter:..., --target-z, --target-xy)."""
    from roorient.cli.output import Output
    from roorient.design.block import predict, sweep, widest

    p = plan(s)
    sweep_text = s["do_sweep"]
    tz, txy = s["target_z"], s["target_xy"]
    try:
        if sweep_text is None:
            if tz is not None or txy is not None:
                raise click.UsageError("--target-z and --target-xy need --sweep perimeter:...")
            doc = predict(p).to_dict()
        else:
            rows = sweep(p, _spacings(sweep_text))
            best = widest(rows, tz, txy) if (tz is not None or txy is not None) else None
            shown = best if best is not None else rows[0]
            doc = shown.prediction.to_dict()
            doc["sweep"] = [_sweep_row(r) for r in rows]
            if tz is not None or txy is not None:
                doc["target"] = {"z": tz, "xy": txy, "of": "the max over the points of sZ "
                                 "(and of sX, sY)",
                                 "spacing": None if best is None else best.spacing}
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--control") from None
    from roorient.record import clean

    doc = clean(doc)
    missed = doc.get("target", {}).get("spacing", 0) is None
    held = doc["summary"]["held"]
    if not held:
        from roorient.cli import settings

        mz = doc["summary"]["sZ"]["max"]
        settings.warn("the block is not held: max sZ "
                      + ("undetermined" if mz is None else f"= {_g(mz)} m") + " "
                      "(flat terrain: the strips turn about their rows of side-overlap "
                      "points); expected control at the ends of every strip, cross strips "
                      "or GNSS centres")
        missed = True
    if missed:
        from roorient.cli import settings

        settings.failed()
    out_ctx = Output(s["output"])
    if not held:  # nothing succeeded: -o keeps its old target (docs/output.md)
        out_ctx.keep("the block is not held")
    elif missed:  # the sweep is whole but no spacing meets the target: FILE.partial
        out_ctx.partial("no spacing meets the target")
    with out_ctx as out:
        emit(out, doc, fmt_name)
    return 1 if missed else 0


def _sweep_row(r: Any) -> dict[str, Any]:
    sm = r.prediction.summary()
    rel = r.prediction.reliability
    return {"spacing": r.spacing, "control_points": len(r.prediction.sim.control.points),
            **{f"{k}_{w}": sm[k][w] for k in ("sX", "sY", "sZ") for w in ("rms", "max")},
            "control_min_r": None if rel["control_min_r"] is None else rel["control_min_r"]["r"]}


def _say(con: Any, text: str) -> None:
    """A line wrapped at 80 columns (the console of a pipe is wider)."""
    import textwrap

    con.print(textwrap.fill(text, width=80, subsequent_indent="    "), highlight=False)


def _r(r: float, rel: dict[str, Any]) -> str:
    """A redundancy number below the uncontrolled bound is 0 but for rounding (its
    printed digits would be the processor's): printed as 0."""
    return "0" if r < rel["uncontrolled_r"] else _g(r)


def _g(v: Any, digits: int = 3) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def emit(out: Any, doc: dict[str, Any], fmt_name: str) -> None:
    from roorient.cli.output import console, write_data

    if write_data(out, doc, fmt_name, lambda: doc.get("sweep") or doc["points"]):
        return
    con = console(out)
    bk, sm, rel = doc["block"], doc["summary"], doc["reliability"]
    con.print(f"[bold]block of {bk['strips']} x {bk['photos_per_strip']} photos[/] "
              f"(c = {bk['focal']:g} mm, 1:{bk['scale']:g}, H = {bk['height']:.0f} m, "
              f"{bk['points_per_model']} points per model)", highlight=False)
    ctrl = "perimeter:I (swept)" if doc.get("sweep") else bk["control"]
    extra = [f"control {ctrl}" + (f" (sigma {bk['sigma_control']:g} m)"
                                   if bk["sigma_control"] is not None else " (fixed)")]
    if bk["sigma_centres"] is not None:
        extra.append(f"GNSS centres (sigma {bk['sigma_centres']:g} m)")
    if bk["cross_strips"]:
        extra.append("2 cross strips")
    _say(con, "  " + ", ".join(extra))
    con.print(f"  sigma image {bk['sigma_image'] * 1000:g} um; 1 image-scale unit (isu) = "
              f"{sm['image_scale_unit']:.3g} m", highlight=False)
    sw = doc.get("sweep")
    if sw:
        con.print("  spacing  ctrl  rms sX  rms sY  rms sZ  max sX  max sY  max sZ  (m)",
                  highlight=False)
        for r in sw:
            con.print(f"  {r['spacing']:7g} {r['control_points']:5d}"
                      + "".join(f" {_g(r[k]):>7}" for k in (
                          "sX_rms", "sY_rms", "sZ_rms", "sX_max", "sY_max", "sZ_max")),
                      highlight=False)
        tg = doc.get("target")
        if tg is not None:
            what = " and ".join(f"{n} <= {_g(v)} m" for n, v in (("max sZ", tg["z"]),
                                                                  ("max sX, sY", tg["xy"]))
                                if v is not None)
            con.print(f"  widest spacing with {what}: "
                      + ("none" if tg["spacing"] is None else f"perimeter:{tg['spacing']:g}"),
                      highlight=False)
        return
    con.print("  points   rms (m)  max (m)  rms (isu)  max (isu)  max at", highlight=False)
    for a in ("sX", "sY", "sZ"):
        q = sm[a]
        at = q["at"]
        con.print(f"  {a:<6} {_g(q['rms']):>9} {_g(q['max']):>8} {_g(q['rms_image_scale']):>10}"
                  f" {_g(q['max_image_scale']):>10}  {at['point']} (strip {at['strip']}, "
                  f"model {at['model']})", highlight=False)
    ph = sm["photos"]

    def rm(k: str, f: float = 1.0) -> str:
        def one(v: float | None) -> str:  # None: undetermined (a block not held)
            return _g(None if v is None else v * f)
        return f"{one(ph[k]['rms'])}/{one(ph[k]['max'])}"

    con.print(f"  photos rms/max: sX {rm('sX')}, sY {rm('sY')}, sZ {rm('sZ')} m",
              highlight=False)
    con.print(f"    somega {rm('somega', 1e3)}, sphi {rm('sphi', 1e3)}, skappa "
              f"{rm('skappa', 1e3)} mrad", highlight=False)
    if not sm["held"]:
        con.print("  [bold red]not held[/]: some std exceed 1000 image-scale units")
    t = rel["tie_min_r"]
    if t is not None:
        con.print(f"  reliability: smallest r of a tie point {_r(t['r'], rel)} ({t['point']} on "
                  f"{t['photo']}, {t['coordinate']})", highlight=False)
    m = rel["image_max_mdb"]
    con.print(f"    largest MDB of an image coordinate {_g(m['mdb'] * 1000)} um "
              f"= {_g(m['object'])} m on the ground", highlight=False)
    cm = rel["control_min_r"]
    if cm is not None:
        cx = rel["control_max_mdb"]
        con.print(f"    control: smallest r {_r(cm['r'], rel)} ({cm['point']} {cm['coordinate']}),"
                  f" largest MDB {_g(cx['mdb'])} m", highlight=False)
        _say(con, "    a blunder that size in a control point "
             + ("would be located" if rel["control_blunder_located"] else
                f"could not be located ({rel['control_not_located']})"))


def simulate_files(s: Any) -> int:
    """simulate --block ... --out-dir DIR --seed N."""
    from roorient.design.block_files import write_block

    p = plan(s)
    if s["out_dir"] is None:
        raise click.UsageError("--block needs --out-dir DIR (the files it writes)")
    seed = s["seed"] if s["seed"] is not None else 1
    try:
        sim = p.simulate(noise=p.sigma_image, seed=seed)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--control") from None
    try:
        write_block(sim, p, Path(s["out_dir"]))
    except OSError as exc:
        from roorient.errors import RoorientError

        raise RoorientError(f"cannot write the block's files: {exc.strerror}",
                            source=s["out_dir"]) from None
    return 0
