"""``roorient plot``: residuals over the model, a layout's reliability, Figure 2.

The input decides the picture (``--kind auto``):

* a parallax CSV (with a py column) is adjusted exactly as ``roorient adjust``
  does (``roorient.api.adjust_many``) and drawn as a residual plot;
* a JSON / JSON Lines result of ``roorient adjust`` (schema roorient/adjust/1)
  is drawn as a residual plot; the coordinates come from the residual
  entries when they carry them, else from the CSV named in the record's
  ``source`` (or ``--coords``);
* a layout CSV without py (point, x, y, z and a base) is drawn as a layout
  with the redundancy number or the MDB of each point;
* a ``roorient design --sweep`` JSON (schema roorient/sweep/1) is Figure 2.

``--kind layout`` draws a measured model as a layout too.  matplotlib is
imported only here, through ``roorient.plotting``, and only when drawing.
"""

from __future__ import annotations

import io
import json
import os
import re
import tempfile
from collections.abc import Iterator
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


def save_figure(fig: Any, path: Path, fmt: str) -> None:
    """Write atomically (temp file in the same folder, ``os.replace`` on success).

    On any failure the temp file is removed and an existing target is left
    untouched, as ``roorient.cli.output.Output`` does for text.
    """
    from roorient.errors import RoorientError

    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise RoorientError("is a directory; expected a picture file name (.png or .svg)",
                            source=str(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
    except FileNotFoundError:
        raise RoorientError(f"cannot write: the folder {str(folder)!r} does not exist; "
                            "expected an existing folder", source=str(path)) from None
    except OSError as exc:
        raise RoorientError(f"cannot write: {exc.strerror}; expected a writable folder",
                            source=str(path)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            meta = {"Date": None} if fmt == "svg" else {}
            fig.savefig(fh, format=fmt, dpi=fig.dpi, metadata=meta)
        if path.exists():
            try:
                os.chmod(tmp, path.stat().st_mode & 0o7777)
            except OSError:
                pass
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise RoorientError(f"cannot write the picture: {exc.strerror or exc}; "
                                "an existing file is left as it was", source=str(path)) from None
        raise


def _format_of(path: str) -> str:
    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise click.UsageError(f"-o {path}: unknown picture format "
                               f"'{Path(path).suffix or '(none)'}'; expected .png or .svg")
    return fmt


# ------------------------------------------------------------------ reading


def _looks_json(path: str, head: bytes) -> bool:
    if Path(path).suffix.lower() in (".json", ".jsonl", ".ndjson"):
        return True
    return head.lstrip().startswith(b"{")


def _read_bytes(path: str) -> bytes:
    from roorient.errors import InputError

    try:
        return Path(path).read_bytes()
    except IsADirectoryError:
        raise InputError("is a directory; expected a CSV or JSON file", source=path) from None
    except FileNotFoundError:
        raise InputError("no such file", source=path) from None
    except OSError as exc:
        raise InputError(f"cannot open the file: {exc.strerror}", source=path) from None


def _json_documents(path: str, data: bytes) -> list[dict[str, Any]]:
    """The records of a JSON document or of JSON Lines (one record per line)."""
    from roorient.errors import InputError

    text = data.decode("utf-8-sig", errors="replace")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError:
        doc = None
    if isinstance(doc, dict):
        if isinstance(doc.get("models"), list):
            return [r for r in doc["models"] if isinstance(r, dict)]
        return [doc]
    records = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputError(f"not JSON ({exc.msg}); expected a roorient adjust record "
                             "or a design --sweep document", source=path, line=number) from None
        if not isinstance(rec, dict):
            raise InputError("expected a JSON object (a roorient adjust record)",
                             source=path, line=number)
        records.append(rec)
    if not records:
        raise InputError("no JSON records; expected the output of roorient adjust or "
                         "roorient design --sweep", source=path)
    return records


def _has_py(path: str, data: bytes) -> bool:
    from roorient.io import ALIASES, _detect_delimiter, _split

    for raw in data.decode("utf-8-sig", errors="replace").splitlines():
        s = raw.strip()
        if not s or s.startswith("#"):
            continue
        header = _split(s, _detect_delimiter(s))
        return any(ALIASES.get(h.lower().replace(" ", "_")) == "py" for h in header)
    return False


def _with_zero_py(data: bytes) -> bytes:
    """A layout CSV (no py) as a parallax CSV with py = 0, line numbers kept.

    The parallaxes do not enter Q or the redundancy numbers; this lets the
    one reader of roorient (``roorient.io``) check the layout file.
    """
    from roorient.io import _detect_delimiter

    out = []
    delim: str | None = None
    for raw in data.decode("utf-8-sig", errors="replace").splitlines():
        s = raw.strip()
        if not s or s.startswith("#"):
            out.append(raw)
            continue
        if delim is None:
            delim = _detect_delimiter(s)
            out.append(raw.rstrip().rstrip(delim) + delim + "py")
        else:
            out.append(raw.rstrip().rstrip(delim) + delim + "0")
    return ("\n".join(out) + "\n").encode("utf-8")


class Job:
    """One picture to draw: a model view or a sweep document."""

    def __init__(self, name: str, view: Any = None, sweep: dict[str, Any] | None = None):
        self.name = name
        self.view = view
        self.sweep = sweep


def _csv_views(path: str, data: bytes, planned: bool, opts: Any, warnings: list[str],
               failures: list[str]) -> Iterator[Any]:
    """Adjust (or, for a planned layout, only prepare) every model of a CSV."""
    from roorient.api import adjust_many, prepare
    from roorient.errors import ModelError
    from roorient.io import read_models
    from roorient.plotdata import layout_view, view_from_record

    models = list(read_models(io.BytesIO(_with_zero_py(data) if planned else data),
                              name=path, warnings=warnings))
    if planned:
        for m in models:
            try:
                prep = prepare(m, opts)
                yield layout_view(m.name, prep.x, prep.y, prep.z, prep.base, prep.points,
                                  prep.p, unit=prep.unit, source=path, sigma0=opts.sigma0)
            except ModelError as exc:
                failures.append(f"model '{m.name}': {exc}")
        return
    for m, res in zip(models, adjust_many(models, opts)):
        rec = res.to_dict()
        if rec["status"] != "ok":
            failures.append(f"model '{rec['model']}' failed: {rec['error']}")
            continue
        prep = prepare(m, opts)
        coords = {p: (float(x), float(y), float(z))
                  for p, x, y, z in zip(prep.points, prep.x, prep.y, prep.z)}
        yield view_from_record(rec, coords, where=path)


def _coords_for(rec: dict[str, Any], json_path: str, coords_path: str | None, opts: Any,
                cache: dict[str, list[Any]]) -> dict[str, tuple[float, float, float]] | None:
    """Point coordinates of a record, from --coords or the record's source CSV."""
    from roorient.api import AdjustOptions, prepare
    from roorient.errors import InputError, ModelError
    from roorient.io import read_models

    entries = rec.get("residuals") or []
    if entries and all(all(k in e for k in ("x", "y", "z")) for e in entries):
        return None
    src = coords_path or rec.get("source")
    if not src:
        return None
    candidates = [Path(src)] if coords_path else [Path(src), Path(json_path).parent / src]
    found = next((c for c in candidates if c.is_file()), None)
    if found is None:
        raise InputError(f"model '{rec.get('model')}': the record's source '{src}' is not "
                         "found; give --coords FILE.csv (the file that was adjusted)",
                         source=json_path)
    key = str(found)
    if key not in cache:
        cache[key] = list(read_models(key))
    for m in cache[key]:
        if m.name == rec.get("model") or len(cache[key]) == 1:
            try:
                prep = prepare(m, AdjustOptions(base=rec.get("base"), height=opts.height))
            except ModelError as exc:
                raise InputError(f"coordinates of model '{m.name}': {exc}", source=key) from None
            return {p: (float(x), float(y), float(z))
                    for p, x, y, z in zip(prep.points, prep.x, prep.y, prep.z)}
    raise InputError(f"model '{rec.get('model')}' is not in {key}; give --coords FILE.csv",
                     source=json_path)


def _jobs(path: str, kind: str, coords_path: str | None, opts: Any, warnings: list[str],
          failures: list[str]) -> tuple[str, list[Job]]:
    """Read FILE and decide what to draw; returns (kind, jobs)."""
    from roorient.errors import InputError
    from roorient.plotdata import view_from_record

    data = _read_bytes(path)
    if _looks_json(path, data[:64]):
        records = _json_documents(path, data)
        first_schema = records[0].get("schema")
        if first_schema == "roorient/sweep/1":
            if kind not in ("auto", "sweep"):
                raise click.UsageError(f"{path} is a design --sweep document; it draws only "
                                       "--kind sweep (Figure 2)")
            if not isinstance(records[0].get("steps"), list) or not records[0]["steps"]:
                raise InputError("sweep document has no steps; expected the output of "
                                 "roorient design --sweep --format json", source=path)
            return "sweep", [Job("figure2", sweep=records[0])]
        if kind == "sweep":
            raise InputError(f"schema is {first_schema!r}; expected 'roorient/sweep/1' "
                             "(roorient design --sweep --format json)", source=path)
        cache: dict[str, list[Any]] = {}
        jobs = []
        for rec in records:
            if rec.get("schema") != "roorient/adjust/1":
                raise InputError(f"schema is {rec.get('schema')!r}; expected "
                                 "'roorient/adjust/1' (roorient adjust) or 'roorient/sweep/1'",
                                 source=path)
            if rec.get("status") != "ok":
                failures.append(f"model '{rec.get('model')}' failed in adjust: "
                                f"{rec.get('error')}")
                continue
            coords = _coords_for(rec, path, coords_path, opts, cache)
            view = view_from_record(rec, coords, where=path)
            jobs.append(Job(view.model, view=view))
        return ("residuals" if kind == "auto" else kind), jobs
    if kind == "sweep":
        raise InputError("expected a design --sweep JSON document", source=path)
    measured = _has_py(path, data)
    chosen = kind if kind != "auto" else ("residuals" if measured else "layout")
    if chosen == "residuals" and not measured:
        raise InputError("has no py column, so nothing was measured; expected a parallax "
                         "CSV for residuals (a layout draws with --kind layout)", source=path)
    views = _csv_views(path, data, not measured, opts, warnings, failures)
    return chosen, [Job(v.model, view=v) for v in views]


def _paper_job(n_points: int, case: str, opts: Any) -> Job:
    """The paper's layout of section 2 (roorient.layouts, as roorient design builds it)."""
    from roorient.layouts import TYPICAL_B, TYPICAL_Z, paper_layout
    from roorient.plotdata import layout_view

    b = opts.base if opts.base is not None else TYPICAL_B
    z = opts.height if opts.height is not None else TYPICAL_Z
    lay = paper_layout(n_points, case.upper(), b=b, z=z, unit="mm")
    name = f"N{n_points}{case.upper()}"
    view = layout_view(name, lay.x, lay.y, lay.z, lay.base, lay.points, unit=lay.unit,
                       source=f"paper layout N = {n_points}, case {case.upper()}",
                       sigma0=opts.sigma0)
    return Job(name, view=view)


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
@click.option("--alpha0", type=float, default=None,
              help="Significance level of the MDB (default 0.001).")
@click.option("--beta", type=float, default=None, help="Power of the MDB (default 0.80).")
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
    alpha0: float | None,
    beta: float | None,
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
    from roorient.api import AdjustOptions
    from roorient.cli.main import error
    from roorient.config import load_config
    from roorient.plotting import ALPHA0, BETA, DPI, _mpl

    if (file is None) == (paper is None):
        raise click.UsageError("give a FILE to draw, or --layout N for the paper's layout")
    if output is None and per_model is None:
        raise click.UsageError("give -o FILE.png|FILE.svg, or --per-model DIR")
    if output is not None and per_model is not None:
        raise click.UsageError("give -o FILE or --per-model DIR, not both")
    out_fmt = _format_of(output) if output is not None else fmt
    for name, value, lo, hi in (("--alpha0", alpha0, 0.0, 1.0), ("--beta", beta, 0.0, 1.0)):
        if value is not None and not lo < value < hi:
            raise click.BadParameter(f"{value}; expected a probability between 0 and 1",
                                     param_hint=name)
    for name, value in (("--sigma0", sigma0), ("--scale", scale), ("--dpi", dpi)):
        if value is not None and not value > 0:
            raise click.BadParameter(f"{value}; expected a positive number", param_hint=name)
    _mpl()  # a missing matplotlib is one line before any work is done

    cfg = load_config(config_path)
    for w in cfg.warnings:
        click.echo(f"roorient: warning: {w}", err=True)
    opts = AdjustOptions(
        base=resolve(base, cfg, "base", None),
        height=resolve(height, cfg, "height", None),
        centre=parse_centre(resolve(centre_text, cfg, "centre", "diagonal")),
        sigma0=resolve(sigma0, cfg, "sigma0", None),
        method=resolve(None, cfg, "method", "qr"),
    )
    a0 = alpha0 if alpha0 is not None else ALPHA0
    b0 = beta if beta is not None else BETA
    resolution = dpi if dpi is not None else DPI

    warnings: list[str] = []
    failures: list[str] = []
    if paper is not None:
        if kind not in ("auto", "layout"):
            raise click.UsageError("--layout draws a layout; it has no residuals or sweep")
        chosen, jobs = "layout", [_paper_job(int(paper), case, opts)]
        file = f"--layout {paper}"
    else:
        assert file is not None
        chosen, jobs = _jobs(file, kind, coords_path, opts, warnings, failures)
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
        from roorient import plotting

        if chosen == "sweep":
            return plotting.sweep_figure(job.sweep or {}, dpi=resolution)
        if chosen == "layout":
            return plotting.layout_figure(job.view, show, alpha0=a0, beta=b0, dpi=resolution)
        from roorient.plotting import residual_unit

        s = None
        if scale is not None:
            s = scale * residual_unit(job.view.unit)[1]
        return plotting.residual_figure(job.view, scale=s, dpi=resolution)

    if output is not None:
        save_figure(draw(jobs[0]), Path(output), out_fmt)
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
        save_figure(draw(job), target, out_fmt)
        click.echo(str(target))
    return 1 if failures else 0
