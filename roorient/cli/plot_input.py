"""Reading what ``roorient plot`` draws: which picture, and the models in it.

A parallax CSV is adjusted with ``roorient.adjustment.stream.adjust_many`` (the code of
``roorient adjust``); a layout CSV without py is read by the same reader
(``roorient.io.parallax``) with py = 0 (the parallaxes do not enter Q or r); a JSON /
JSON Lines file holds adjust records (roorient/adjust/1), a design --sweep
document (roorient/sweep/1) or design --strip records (roorient/design-strip/1).
Every unreadable input raises ``InputError`` (one line, exit code 2).
"""

from __future__ import annotations

import io
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import click


def looks_json(path: str, head: bytes) -> bool:
    if Path(path).suffix.lower() in (".json", ".jsonl", ".ndjson"):
        return True
    return head.lstrip().startswith(b"{")


def _read_bytes(path: str) -> bytes:
    from roorient.errors import InputError
    from roorient.io.table import recode

    try:
        return recode(Path(path).read_bytes())  # UTF-16 with a BOM as UTF-8
    except IsADirectoryError:
        raise InputError("is a directory; expected a CSV or JSON file", source=path) from None
    except FileNotFoundError:
        raise InputError("no such file", source=path) from None
    except OSError as exc:
        raise InputError(f"cannot open the file: {exc.strerror}", source=path) from None


_TOO_DEEP = ("JSON nested too deeply; expected a roorient adjust record or a design --sweep "
             "document")


def _json_documents(path: str, data: bytes) -> list[tuple[int | None, dict[str, Any]]]:
    """(line, record) of a JSON document (line None) or of JSON Lines (one record per line)."""
    from roorient.errors import InputError

    text = data.decode("utf-8-sig", errors="replace")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError:
        doc = None
    except RecursionError:
        raise InputError(_TOO_DEEP, source=path) from None
    if isinstance(doc, dict):
        outer = doc.get("schema")
        if isinstance(doc.get("models"), list) and outer not in (None, "roorient/adjust/1"):
            return [(None, doc)]  # another record with a 'models' list (a strip): its schema
        if isinstance(doc.get("models"), list):
            found: list[tuple[int | None, dict[str, Any]]] = [
                (None, r) for r in doc["models"] if isinstance(r, dict)]
            if not found:
                raise InputError("'models' holds no JSON object; expected the output of "
                                 "roorient adjust --format json", source=path)
            return found
        return [(None, doc)]
    records: list[tuple[int | None, dict[str, Any]]] = []
    # JSON Lines end at "\n" only: str.splitlines() would also cut at U+2028, \x1c...
    for number, line in enumerate(text.split("\n"), start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputError(f"not JSON ({exc.msg}); expected a roorient adjust record "
                             "or a design --sweep document", source=path, line=number) from None
        except RecursionError:
            raise InputError(_TOO_DEEP, source=path, line=number) from None
        if not isinstance(rec, dict):
            raise InputError("expected a JSON object (a roorient adjust record)",
                             source=path, line=number)
        records.append((number, rec))
    if not records:
        raise InputError("no JSON records; expected the output of roorient adjust or "
                         "roorient design --sweep", source=path)
    return records


def _has_py(path: str, data: bytes) -> bool:
    """Whether the header of a CSV names a py column (an alias of the parallax kind)."""
    from roorient.io import table
    from roorient.io.kinds import PARALLAX

    pre = table.read_preamble(iter(table.Lines(enumerate(table.split_lines(data), 1), path)))
    return any(PARALLAX.canonical(h) == "py" for h in pre.header or [])


#: CSVs that are no parallax file nor layout: (the columns that tell them, what they are,
#: what to make of them); ``plot`` says so instead of reading them as parallaxes
OTHER_CSV = (
    ({"photo", "fiducial", "x", "y"}, "a marks file (the measured fiducial marks of photos)",
     "orient it with roorient interior FILE --camera CAMERA"),
    ({"photo", "point", "x", "y"}, "an observation file (image coordinates of photos: "
     "photo, point, x, y)", "orient it with roorient strip FILE (a strip), roorient orient "
     "FILE --left L --right R (a pair) or roorient refine; plot draws adjust records, "
     "parallax files and layouts"),
    ({"x1", "y1", "x2", "y2"}, "an image pair file (x1, y1, x2, y2)", "orient it with "
     "roorient orient FILE; plot draws adjust records, parallax files and layouts"),
)


def other_csv(path: str, data: bytes) -> str | None:
    """What a CSV is when it is an observation, marks or image pair file (None: not one)."""
    from roorient.io import table

    pre = table.read_preamble(iter(table.Lines(enumerate(table.split_lines(data), 1), path)))
    cols = {h.strip().lower() for h in pre.header or []}
    for need, what, hint in OTHER_CSV:
        if need <= cols:
            return f"is {what}, not a parallax file or a layout; {hint}"
    return None


def _check_layout_header(path: str, data: bytes) -> None:
    """A layout's header checked as a layout's (``kinds.LAYOUT``), before the py column
    of ``_with_zero_py`` is added: its message quotes the header as written, not with
    an invented ',py', and does not ask a layout for py."""
    from roorient.io import table
    from roorient.io.kinds import LAYOUT

    pre = table.read_preamble(iter(table.Lines(enumerate(table.split_lines(data), 1), path)))
    if pre.header is not None:
        table.resolve_header(LAYOUT, pre, path, []).require()


def _with_zero_py(path: str, data: bytes) -> bytes:
    """A layout CSV (no py) as a parallax CSV with py = 0, line numbers and bytes kept.

    The parallaxes do not enter Q or the redundancy numbers; this lets the
    one table reader of roorient (``roorient.io.parallax``) check the layout file.
    Rows that are no data (``table.data_fields``: blank, comments, bare delimiters)
    stay as they are.
    """
    from roorient.io import table

    raw_lines = table.split_lines(data)
    out = list(raw_lines)
    lines = iter(table.Lines(enumerate(raw_lines, 1), path))
    pre = table.read_preamble(lines)
    if pre.header is None:
        return data
    delim = pre.delim
    d = delim.encode()

    def extend(number: int, cell: bytes) -> None:
        raw = raw_lines[number - 1]
        out[number - 1] = raw.rstrip(b"\r\n").rstrip().rstrip(d) + d + cell + b"\n"

    extend(pre.header_line, b"py")
    for number, text in lines:
        if table.data_fields(text, delim) is not None:
            extend(number, b"0")
    return b"".join(out)


#: the records drawn by roorient.plot.records (orient, interior, absolute, bundle)
RECORD_SCHEMAS = ("roorient/orient/1", "roorient/interior/1", "roorient/absolute/1",
                  "roorient/bundle/1")


class Job:
    """One picture to draw: a model view or a sweep document."""

    def __init__(self, name: str, view: Any = None, sweep: dict[str, Any] | None = None,
                 growth: list[Any] | None = None, record: Any = None):
        self.name = name
        self.view = view
        self.sweep = sweep
        self.growth = growth  # design --strip records (roorient.plot.growth.GrowthView)
        self.record = record  # an orient/interior/absolute/bundle view (plot.records)


def _csv_views(path: str, data: bytes, planned: bool, opts: Any, warnings: list[str],
               failures: list[str], model: str | None = None) -> Iterator[Any]:
    """Adjust (or, for a planned layout, only prepare) every model of a CSV (only
    ``model`` when it is given: another model's failure is not this picture's)."""
    from roorient.adjustment.stream import adjust_many, prepare
    from roorient.errors import ModelError
    from roorient.io.parallax import read_models
    from roorient.plot.data import layout_view, view_from_result
    from roorient.result import FailedModel

    if planned:
        _check_layout_header(path, data)
    models = list(read_models(io.BytesIO(_with_zero_py(path, data) if planned else data),
                              name=path, warnings=warnings))
    if model is not None:
        models = [m for m in models if m.name == model]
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
        if isinstance(res, FailedModel):
            failures.append(f"model '{res.model}' failed: {res.error}")
            continue
        # the result object itself; the model's own rows place the rejected readings
        yield view_from_result(res, {p: (float(x), float(y))
                                     for p, x, y in zip(m.points, m.x, m.y)})


def _coords_for(rec: dict[str, Any], json_path: str, coords_path: str | None, opts: Any,
                cache: dict[str, list[Any]]) -> dict[str, tuple[float, float, float]] | None:
    """Point coordinates of a record, from --coords or the record's source CSV."""
    from roorient.adjustment.stream import AdjustOptions, prepare
    from roorient.errors import InputError, ModelError
    from roorient.io.parallax import read_models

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


def read_jobs(path: str, kind: str, coords_path: str | None, opts: Any, warnings: list[str],
          failures: list[str], model: str | None = None) -> tuple[str, list[Job]]:
    """Read FILE and decide what to draw; returns (kind, jobs).  With ``model`` (--model)
    only that model is drawn, and only its record or rows need to be drawable."""
    from roorient.errors import InputError
    from roorient.io.yaml_guard import short
    from roorient.plot.data import view_from_record
    from roorient.plot.record_check import problem, sweep_problem

    data = _read_bytes(path)
    if looks_json(path, data[:64]):
        numbered = _json_documents(path, data)
        records = [rec for _, rec in numbered]
        first_schema = records[0].get("schema")
        if first_schema == "roorient/sweep/1":
            if kind not in ("auto", "sweep"):
                raise click.UsageError(f"{path} is a design --sweep document; it draws only "
                                       "--kind sweep (Figure 2)")
            if not isinstance(records[0].get("steps"), list) or not records[0]["steps"]:
                raise InputError("sweep document has no steps; expected the output of "
                                 "roorient design --sweep --format json", source=path)
            bad_sweep = sweep_problem(records[0])
            if bad_sweep is not None:
                raise InputError("the sweep document does not fit roorient/sweep/1 (roorient "
                                 f"design --sweep --format json): {bad_sweep}", source=path,
                                 line=numbered[0][0])
            return "sweep", [Job("figure2", sweep=records[0])]
        if first_schema in ("roorient/design-strip/1", "roorient/strip/1"):
            return "growth", [_growth_job(path, numbered, kind)]
        if first_schema in RECORD_SCHEMAS:
            return "record", _record_jobs(path, numbered, kind, failures)
        if kind in ("sweep", "growth"):
            want = ("'roorient/sweep/1' (roorient design --sweep --format json)"
                    if kind == "sweep" else
                    "'roorient/design-strip/1' (roorient design --strip K --format json)")
            raise InputError(f"schema is {short(first_schema)}; expected {want}", source=path)
        cache: dict[str, list[Any]] = {}
        jobs = []
        for k, (number, rec) in enumerate(numbered, start=1):
            if rec.get("schema") != "roorient/adjust/1":
                raise InputError(f"schema is {short(rec.get('schema'))}; expected "
                                 "'roorient/adjust/1' (roorient adjust), 'roorient/sweep/1' "
                                 "(design --sweep) or 'roorient/design-strip/1' (design "
                                 "--strip)", source=path, line=number)
            bad = problem(rec)
            if bad is not None:
                which = "the record" if number is not None else f"record {k}"
                raise InputError(f"{which} does not fit the adjust record schema "
                                 f"(roorient/schemas/adjust-record.json): {bad}", source=path,
                                 line=number)
            if model is not None and rec.get("model") != model:
                continue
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
    if kind == "growth":
        raise InputError("expected a design --strip JSON record", source=path)
    other = other_csv(path, data)
    if other is not None:
        raise InputError(other, source=path)
    measured = _has_py(path, data)
    chosen = kind if kind != "auto" else ("residuals" if measured else "layout")
    if chosen == "residuals" and not measured:
        raise InputError("has no py column, so nothing was measured; expected a parallax "
                         "CSV for residuals (a layout draws with --kind layout)", source=path)
    views = _csv_views(path, data, not measured, opts, warnings, failures, model)
    return chosen, [Job(v.model, view=v) for v in views]


def _record_jobs(path: str, numbered: list[tuple[int | None, dict[str, Any]]],
                 kind: str, failures: list[str]) -> list[Job]:
    """One picture per orient, absolute or bundle record, one per photo of an interior
    record (roorient.plot.records); a photo whose interior orientation failed is reported
    in ``failures`` and skipped (exit 1)."""
    from roorient.plot.records import INTERIOR, views_of

    if kind != "auto":
        raise click.UsageError(f"{path} holds {numbered[0][1].get('schema')} records; they "
                               "draw only with --kind auto (their residual vectors)")
    for _, rec in numbered:
        raw = rec.get("photos")
        photos: list[Any] = raw if isinstance(raw, list) else [rec]
        if rec.get("schema") == INTERIOR:
            failures += [f"photo '{p.get('photo')}' failed in interior: {p.get('error')}"
                         for p in photos if isinstance(p, dict) and p.get("status") != "ok"]
    return [Job(v.name, record=v) for number, rec in numbered
            for v in views_of(rec, source=path, line=number)]


def _growth_job(path: str, numbered: list[tuple[int | None, dict[str, Any]]],
                kind: str) -> Job:
    """One picture of every design --strip record of FILE (a JSON document or JSON Lines:
    several layouts are drawn side by side)."""
    from roorient.plot.growth import STRIP_SCHEMA, growth_view, strip_growth_view

    if kind not in ("auto", "growth"):
        raise click.UsageError(f"{path} holds strip or design --strip records; they draw "
                               "only --kind growth (the growth of the std along the strip)")
    return Job("growth", growth=[
        (strip_growth_view if rec.get("schema") == STRIP_SCHEMA else growth_view)(
            rec, source=path, line=number) for number, rec in numbered])


def paper_job(n_points: int, case: str, opts: Any) -> Job:
    """The paper's layout of section 2 (roorient.design.layouts, as roorient design builds it)."""
    from roorient.design.layouts import TYPICAL_B, TYPICAL_Z, paper_layout
    from roorient.plot.data import layout_view

    b = opts.base if opts.base is not None else TYPICAL_B
    z = opts.height if opts.height is not None else TYPICAL_Z
    lay = paper_layout(n_points, case.upper(), b=b, z=z, unit="mm")
    name = f"N{n_points}{case.upper()}"
    view = layout_view(name, lay.x, lay.y, lay.z, lay.base, lay.points, unit=lay.unit,
                       source=f"paper layout N = {n_points}, case {case.upper()}",
                       sigma0=opts.sigma0)
    return Job(name, view=view)
