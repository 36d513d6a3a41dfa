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
* a ``roorient design --sweep`` JSON (schema roorient/sweep/1) is Figure 2.

``--kind layout`` draws a measured model as a layout too.  matplotlib is
imported only here, through ``roorient.plot.draw``, and only when drawing.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import click

from roorient.cli.options import config_option, parse_centre, resolve

FORMATS = {".png": "png", ".svg": "svg"}
KINDS = ("auto", "residuals", "layout", "sweep")


# ----------------------------------------------------------------- writing


def safe_name(model: str) -> str:
    """A file name from a model id: letters, digits, '.', '_', '-' kept, the rest '_'."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", model).strip("._")
    return name[:120] or "model"


def save_figure(fig: Any, path: Path, fmt: str, inputs: tuple[str | None, ...] = ()) -> None:
    """Write a picture through the one writer (``roorient.cli.writer.Output``).

    Atomic for a regular file or a symlink's target (an existing file is left
    untouched on any failure), a stream for a FIFO or device; never onto one of
    ``inputs``.  The picture is drawn into memory first, so that a drawing
    error never opens the target.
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
    with Output(path, inputs=inputs, binary=True,
                what="a picture file name (.png or .svg)") as fh:
        fh.write(buffer.getbuffer())


def _format_of(path: str) -> str:
    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise click.UsageError(f"-o {path}: unknown picture format "
                               f"'{Path(path).suffix or '(none)'}'; expected .png or .svg")
    return fmt


# ---------------------------------------------------------------- command


@click.command()
@click.argument("file", type=click.Path(dir_okay=True), required=False)
@click.option("--layout", "paper", type=click.Choice(["6", "12", "20", "42", "110"]),
              default=None, help="Draw the paper's layout of N points (section 2) instead of "
              "a FILE, with --case (as roorient design does).")
@click.option("--case", type=click.Choice(["A", "M", "a", "m"]), default="M", show_default=True,
              help="Case A (areas shrunk to their corners) or M (section 2.7) for --layout.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Picture file; .png or .svg decides the format (written atomically).")
@click.option("--per-model", "per_model", type=click.Path(file_okay=False), default=None,
              help="Write one picture per model into DIR (names from the model ids).")
@click.option("--format", "fmt", type=click.Choice(["png", "svg"]), default="png",
              show_default=True, help="Picture format for --per-model.")
@click.option("--kind", type=click.Choice(KINDS), default="auto", show_default=True,
              help="auto: residuals for a measured model, layout for a CSV without py, "
              "sweep for a design --sweep document.")
@click.option("--show", type=click.Choice(["r", "mdb"]), default="r", show_default=True,
              help="Layout: colour the points by the redundancy number r or by the MDB.")
@click.option("--model", "model_id", default=None, help="Draw only the model with this id.")
@click.option("--coords", "coords_path", type=click.Path(dir_okay=False), default=None,
              help="CSV with the points' coordinates for a JSON result (default: its source).")
@click.option("--base", type=float, default=None, help="Base b (overrides the file's).")
@click.option("--height", type=float, default=None,
              help="Model height z for files without a z column (flat terrain).")
@click.option("--centre", "centre_text", default=None,
              help="Rotation centre for adjusting a CSV: diagonal (default), base, or X,Y,Z.")
@click.option("--sigma0", type=float, default=None,
              help="A priori standard deviation of unit weight (for the MDB of a layout).")
@click.option("--alpha", type=float, default=None,
              help="Significance level of the global test, as in adjust (default 0.05).")
@click.option("--alpha0", type=float, default=None,
              help="Significance level of the single-observation tests and the MDB, as in "
              "adjust (default 0.001).")
@click.option("--beta", type=float, default=None,
              help="Power of the MDB, as in adjust (default 0.80).")
@click.option("--snoop", is_flag=True, default=None,
              help="Adjust a CSV with iterative data snooping, as adjust --snoop does "
              "(rejected points are crossed out).")
@click.option("--robust", type=click.Choice(["huber", "danish", "igg3"]), default=None,
              help="Adjust a CSV with a robust IRLS, as adjust --robust does.")
@click.option("--scale", type=float, default=None,
              help="Arrow scale: model length per residual unit (µm for mm models); "
              "default: chosen from the largest residual.")
@click.option("--dpi", type=float, default=None, help="PNG resolution (default 100).")
@config_option
def plot(
    file: str | None,
    paper: str | None,
    case: str,
    output: str | None,
    per_model: str | None,
    fmt: str,
    kind: str,
    show: str,
    model_id: str | None,
    coords_path: str | None,
    base: float | None,
    height: float | None,
    centre_text: str | None,
    sigma0: float | None,
    alpha: float | None,
    alpha0: float | None,
    beta: float | None,
    snoop: bool | None,
    robust: str | None,
    scale: float | None,
    dpi: float | None,
    config_path: str | None,
) -> int:
    """Draw FILE: residuals over the model, a layout's reliability, or Figure 2.

    FILE is a parallax CSV (adjusted as by `roorient adjust`), a JSON/JSONL
    result of `roorient adjust`, a layout CSV (point, x, y, z and a base), or a
    `roorient design --sweep` JSON; or --layout N draws the paper's layout.
    The model is drawn in plan view from above: x along the base to the
    right, +y (right of the flight) downwards.
    Needs matplotlib: pip install 'roorient[plot]'.
    """
    from roorient.adjustment.stream import AdjustOptions
    from roorient.cli.adjust import _stat_options
    from roorient.cli.main import error
    from roorient.cli.plot_input import Job, paper_job, read_jobs
    from roorient.cli.config import load_config
    from roorient.plot.draw import DPI, _mpl

    if (file is None) == (paper is None):
        raise click.UsageError("give a FILE to draw, or --layout N for the paper's layout")
    if output is None and per_model is None:
        raise click.UsageError("give -o FILE.png|FILE.svg, or --per-model DIR")
    if output is not None and per_model is not None:
        raise click.UsageError("give -o FILE or --per-model DIR, not both")
    out_fmt = _format_of(output) if output is not None else fmt
    for name, value in (("--sigma0", sigma0), ("--scale", scale), ("--dpi", dpi)):
        if value is not None and not value > 0:
            raise click.BadParameter(f"{value}; expected a positive number", param_hint=name)
    from roorient.cli.output import check_output

    inputs = (file, coords_path, config_path)
    check_output(output, inputs)  # before anything is read
    _mpl()  # a missing matplotlib is one line before any work is done

    cfg = load_config(config_path)
    for w in cfg.warnings:
        click.echo(f"roorient: warning: {w}", err=True)
    opts = AdjustOptions(
        base=resolve(base, cfg, "base", None),
        height=resolve(height, cfg, "height", None),
        centre=parse_centre(resolve(centre_text, cfg, "centre", "diagonal")),
        sigma0=resolve(sigma0, cfg, "sigma0", None),
        method=resolve(None, cfg, "method", "auto"),
        **_stat_options(cfg, alpha, alpha0, beta, snoop, robust),
    )
    # the MDB levels of a layout: given ones, else those of the record (adjust's)
    a0 = resolve(alpha0, cfg, "alpha0", None)
    b0 = resolve(beta, cfg, "beta", None)
    resolution = dpi if dpi is not None else DPI

    warnings: list[str] = []
    failures: list[str] = []
    if paper is not None:
        if kind not in ("auto", "layout"):
            raise click.UsageError("--layout draws a layout; it has no residuals or sweep")
        chosen, jobs = "layout", [paper_job(int(paper), case, opts)]
        file = f"--layout {paper}"
    else:
        assert file is not None
        chosen, jobs = read_jobs(file, kind, coords_path, opts, warnings, failures)
    for w in warnings:
        click.echo(f"roorient: warning: {w}", err=True)
    for f in failures:
        error(f)
    if model_id is not None:
        jobs = [j for j in jobs if j.name == model_id]
        if not jobs:
            raise click.UsageError(f"{file} has no model '{model_id}' that could be drawn")
    if not jobs:
        error(f"{file}: no model could be drawn")
        return 1
    if output is not None and len(jobs) > 1:
        raise click.UsageError(f"{file} holds {len(jobs)} models; give --model ID for one, "
                               "or --per-model DIR for one picture each")

    def draw(job: Job) -> Any:
        from roorient.plot import draw as plotting

        if chosen == "sweep":
            return plotting.sweep_figure(job.sweep or {}, dpi=resolution)
        if chosen == "layout":
            return plotting.layout_figure(job.view, show, alpha0=a0, beta=b0, dpi=resolution)
        from roorient.plot.draw import residual_unit

        s = None
        if scale is not None:
            s = scale * residual_unit(job.view.unit)[1]
        return plotting.residual_figure(job.view, scale=s, dpi=resolution)

    if output is not None:
        save_figure(draw(jobs[0]), Path(output), out_fmt, inputs)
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
