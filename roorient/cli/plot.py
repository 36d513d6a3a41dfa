"""``roorient plot``: residuals over the model, a layout's reliability, Figure 2.

The input decides the picture (``--kind auto``):

* a parallax CSV (with a py column) is adjusted exactly as ``roorient adjust``
  does (``roorient.adjustment.stream.adjust_many``) and drawn as a residual plot;
* a JSON / JSON Lines result of ``roorient adjust`` (schema roorient/adjust/1)
  is drawn as a residual plot; the coordinates come from the residual
  entries when they carry them, else from the CSV named in the record's
  ``source`` (or ``--coords``);
* a layout CSV without py (point, x, y, z and a base) is drawn as a layout
  with the redundancy number or the MDB of each point;
* a ``roorient design --sweep`` JSON (schema roorient/sweep/1) is Figure 2;
* a ``roorient design --block`` record (schema roorient/design-block/1) is the map of
  the planned block (``roorient.plot.block_map``);
* ``roorient design --strip K`` records (schema roorient/design-strip/1; JSON, or
  JSON Lines for several layouts in one picture) draw the growth of the std along
  the strip;
* orient, interior, absolute and bundle records draw their residual vectors
  (``roorient.plot.records``, ``roorient.plot.vectors``).

``--kind layout`` draws a measured model as a layout too.  matplotlib is
imported only here, through ``roorient.plot.draw``, and only when drawing.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import click

from roorient.cli import options

FORMATS = {".png": "png", ".svg": "svg"}
KINDS = ("auto", "residuals", "layout", "sweep", "growth")


# ----------------------------------------------------------------- writing


def safe_name(model: str) -> str:
    """A file name from a model id: letters, digits, '.', '_', '-' kept, the rest '_'."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", model).strip("._")
    return name[:120] or "model"


def save_figure(fig: Any, path: Path, fmt: str, inputs: tuple[str | None, ...] = (),
                partial: str | None = None) -> None:
    """Write a picture through the one writer (``roorient.cli.writer.Output``).

    Atomic for a regular file or a symlink's target (an existing file is left
    untouched on any failure), a stream for a FIFO or device; never onto one of
    ``inputs``.  The picture is drawn into memory first, so that a drawing
    error never opens the target.  ``partial``: the run exits 1 (some model
    failed), so the picture goes to PATH.partial (docs/output.md).
    """
    import io

    from roorient.cli.writer import Output
    from roorient.errors import RoorientError

    buffer = io.BytesIO()
    try:
        meta = {"Date": None} if fmt == "svg" else {}
        fig.savefig(buffer, format=fmt, dpi=fig.dpi, metadata=meta)
    except OSError as exc:
        raise RoorientError(f"cannot write the picture: {exc.strerror or exc}; "
                            "an existing file is left as it was", source=str(path)) from None
    out = Output(path, inputs=inputs, binary=True,
                what="a picture file name (.png or .svg)")
    if partial is not None:
        out.partial(partial)
    with out as fh:
        fh.write(buffer.getbuffer())


def _format_of(path: str) -> str:
    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise click.UsageError(f"-o {path}: unknown picture format "
                               f"'{Path(path).suffix or '(none)'}'; expected .png or .svg")
    return fmt


# ---------------------------------------------------------------- command


#: what each kind of input draws with (besides COMMON); the input decides the mode
PAPER = "--layout"
CSV = "a parallax CSV"
CSV_LAYOUT = "a parallax CSV drawn as a layout"
PLANNED = "a layout CSV"
RECORDS = "adjust records"
RECORDS_LAYOUT = "adjust records drawn as a layout"
SWEEP = "a design --sweep document"
GROWTH = "design --strip records"
RECORD = "an orient, interior, absolute or bundle record"
BLOCK = "a design --block record"
_ADJUST = ("base", "height", "centre", "sigma0", "method", "alpha", "alpha0", "beta", "snoop",
           "robust")
MODES: dict[str, tuple[str, ...]] = {
    PAPER: ("layout", "case", "base", "height", "sigma0", "alpha0", "beta", "show"),
    CSV: ("file", *_ADJUST, "scale", "model_id"),
    CSV_LAYOUT: ("file", *_ADJUST, "show", "model_id"),
    PLANNED: ("file", "base", "height", "sigma0", "alpha0", "beta", "show", "model_id"),
    RECORDS: ("file", "coords_path", "height", "scale", "model_id"),
    RECORDS_LAYOUT: ("file", "coords_path", "height", "alpha0", "beta", "show", "model_id"),
    SWEEP: ("file",),
    GROWTH: ("file",),
    RECORD: ("file", "model_id"),
    BLOCK: ("file",),
}
COMMON = ("output", "per_model", "picture_format", "kind", "dpi", "config_path")


def _is_json(path: str) -> bool:
    from roorient.cli.plot_input import looks_json
    from roorient.io.table import recode

    try:
        with open(path, "rb") as fh:
            return looks_json(path, recode(fh.read(130))[:64])
    except OSError:
        return False  # read_jobs says why


def _check_before_reading(s: Any, path: str, kind: str) -> None:
    """The flags no mode of this kind of FILE can use, before any model is adjusted."""
    from roorient.cli import settings

    is_json = _is_json(path)
    candidates = ({RECORDS, RECORDS_LAYOUT, SWEEP, GROWTH, RECORD} if is_json
                  else {CSV, CSV_LAYOUT, PLANNED})
    candidates &= {"residuals": {RECORDS, CSV}, "layout": {RECORDS_LAYOUT, CSV_LAYOUT, PLANNED},
                   "sweep": {SWEEP}, "growth": {GROWTH}}.get(kind, candidates)
    label = {(True, "auto"): "a JSON file (adjust records or a --sweep document)",
             (True, "residuals"): RECORDS, (True, "layout"): RECORDS_LAYOUT,
             (True, "sweep"): SWEEP, (True, "growth"): GROWTH,
             (False, "auto"): "a CSV file (a parallax or a layout CSV)",
             (False, "residuals"): CSV, (False, "layout"): "a CSV drawn as a layout"
             }.get((is_json, kind), "FILE")
    if candidates:
        union = {name for mode in candidates for name in MODES[mode]}
        settings.check_mode(s, label, {**MODES, label: tuple(union)}, COMMON)


def _input_mode(path: str, chosen: str, jobs: list[Any]) -> str:
    """Which of MODES a FILE is drawn in (after ``read_jobs``)."""
    if chosen == "sweep":
        return SWEEP
    if chosen == "growth":
        return GROWTH
    if chosen == "record":
        return RECORD
    if _is_json(path):
        return RECORDS if chosen == "residuals" else RECORDS_LAYOUT
    if chosen == "residuals":
        return CSV
    return CSV_LAYOUT if any(j.view.measured for j in jobs) else PLANNED


@click.command()
@click.argument("file", type=click.Path(dir_okay=True), required=False)
@options.layout_opt
@options.case_opt
@options.output_opt
@click.option("--per-model", "per_model", type=click.Path(file_okay=False), default=None,
              help="Write one picture per model into DIR (names from the model ids).")
@options.picture_format_opt
@click.option("--kind", type=click.Choice(KINDS), default="auto", show_default=True,
              help="auto: residuals for a measured model, layout for a CSV without py, "
              "sweep for a design --sweep document, growth for design --strip records.")
@click.option("--show", type=click.Choice(["r", "mdb"]), default="r", show_default=True,
              help="Layout: colour the points by the redundancy number r or by the MDB.")
@click.option("--model", "model_id", default=None, help="Draw only the model with this id.")
@click.option("--coords", "coords_path", type=click.Path(dir_okay=False), default=None,
              help="CSV with the points' coordinates for a JSON result (default: its source).")
@options.base_opt
@options.height_opt
@options.centre_opt
@options.sigma0_opt
@options.method_opt
@options.alpha_opt
@options.alpha0_opt
@options.beta_opt
@options.snoop_opt
@options.robust_opt
@click.option("--scale", type=float, default=None,
              help="Arrow scale: model length per residual unit (µm for mm models); "
              "default: chosen from the largest residual.")
@click.option("--dpi", type=float, default=None, help="PNG resolution (default 100).")
@options.config_opt
@click.pass_context
def plot(ctx: click.Context, **_: Any) -> int:
    """Draw FILE: residuals over the model, a layout's reliability, or Figure 2.

    FILE is a parallax CSV (adjusted as by `roorient adjust`), a JSON/JSONL
    result of `roorient adjust`, a layout CSV (point, x, y, z and a base), or a
    `roorient design --sweep` JSON, or `roorient design --strip K` or `roorient
    strip` records (the growth of the std along the strip), or an orient, interior,
    absolute or bundle record (its residual vectors); or --layout N draws the paper's layout
    (--base and --height set its b and z).
    The model is drawn in plan view from above: x along the base to the
    right, +y (right of the flight) downwards.
    Needs matplotlib: pip install 'roorient[plot]' (in a checkout: pip install '.[plot]').
    """
    from roorient.cli import settings
    from roorient.cli.plot_input import Job, paper_job, read_jobs
    from roorient.cli.same_file import check_output
    from roorient.plot.canvas import DPI, require_matplotlib

    p = ctx.params
    inputs = (p.get("file"), p.get("coords_path"), p.get("config_path"))
    check_output(p.get("output"), inputs)  # before anything is read
    s = settings.resolve(ctx)
    file, paper, output, per_model = s["file"], s["layout"], s["output"], s["per_model"]
    if (file is None) == (paper is None):
        raise click.UsageError("give a FILE to draw, or --layout N for the paper's layout")
    if output is None and per_model is None:
        raise click.UsageError("give -o FILE.png|FILE.svg, or --per-model DIR")
    if output is not None and per_model is not None:
        raise click.UsageError("give -o FILE or --per-model DIR, not both")
    if output is not None and "picture_format" in s.given:
        raise click.UsageError("--format cannot be used with -o; the extension of -o "
                               "decides the picture format (--format is for --per-model)")
    out_fmt = _format_of(output) if output is not None else s["picture_format"]
    scale, dpi, show, kind = s["scale"], s["dpi"], s["show"], s["kind"]
    for name, value in (("--scale", scale), ("--dpi", dpi)):
        if value is not None and not value > 0:
            raise click.BadParameter(f"{value}; expected a positive number", param_hint=name)
    if paper is not None:
        settings.check_mode(s, PAPER, MODES, COMMON, label=f"--layout {paper}")
    require_matplotlib()  # a missing matplotlib is one line before any work is done

    if file is not None and kind == "auto":  # the map of a planned block
        from roorient.plot.block_map import block_figure, read_block_record

        rec = read_block_record(file)
        if rec is not None:
            settings.check_mode(s, BLOCK, MODES, COMMON)
            if output is None:
                raise click.UsageError("a design --block record is one picture; give -o FILE")
            save_figure(block_figure(rec, dpi=dpi or DPI), Path(output), out_fmt, inputs)
            return 0
    opts = settings.adjust_options(s)
    # the MDB levels of a layout: given ones, else those of the record (adjust's)
    a0, b0 = s["alpha0"], s["beta"]
    resolution = dpi if dpi is not None else DPI

    warnings: list[str] = []
    failures: list[str] = []
    if paper is not None:
        if kind not in ("auto", "layout"):
            raise click.UsageError("--layout draws a layout; it has no residuals or sweep")
        chosen, jobs = "layout", [paper_job(int(paper), s["case"], opts)]
        file = f"--layout {paper}"
    else:
        assert file is not None
        _check_before_reading(s, file, kind)
        chosen, jobs = read_jobs(file, kind, s["coords_path"], opts, warnings, failures,
                                 s["model_id"])
        if jobs:
            settings.check_mode(s, _input_mode(file, chosen, jobs), MODES, COMMON)
    for w in warnings:
        settings.warn(w)
    for f in failures:
        settings.error(f)
    model_id = s["model_id"]
    if model_id is not None:
        jobs = [j for j in jobs if j.name == model_id]
        if not jobs:
            raise click.UsageError(f"{file} has no model '{model_id}' that could be drawn")
    if not jobs:
        settings.error(f"{file}: no model could be drawn")
        return 1
    if output is not None and len(jobs) > 1:
        raise click.UsageError(f"{file} holds {len(jobs)} models; give --model ID for one, "
                               "or --per-model DIR for one picture each")

    def draw(job: Job) -> Any:
        from roorient.plot import draw as plotting

        if chosen == "sweep":
            return plotting.sweep_figure(job.sweep or {}, dpi=resolution)
        if chosen == "growth":
            return plotting.growth_figure(job.growth, dpi=resolution)
        if chosen == "record":
            from roorient.plot.vectors import record_figure

            return record_figure(job.record, dpi=resolution)
        if chosen == "layout":
            return plotting.layout_figure(job.view, show, alpha0=a0, beta=b0, dpi=resolution)
        from roorient.plot.canvas import residual_unit

        s = None
        if scale is not None:
            s = scale * residual_unit(job.view.unit)[1]
        return plotting.residual_figure(job.view, scale=s, dpi=resolution)

    if output is not None:
        save_figure(draw(jobs[0]), Path(output), out_fmt, inputs,
                    partial="some models could not be drawn" if failures else None)
        return 1 if failures else 0
    assert per_model is not None
    folder = Path(per_model)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from roorient.errors import RoorientError

        raise RoorientError(f"cannot create the folder: {exc.strerror}",
                            source=per_model) from None
    used: set[str] = set()
    for job in jobs:
        stem = safe_name(job.name)
        candidate, k = stem, 1
        while candidate.lower() in used:
            k += 1
            candidate = f"{stem}-{k}"
        used.add(candidate.lower())
        target = folder / f"{candidate}.{out_fmt}"
        save_figure(draw(job), target, out_fmt, inputs)
        click.echo(str(target))
    return 1 if failures else 0
