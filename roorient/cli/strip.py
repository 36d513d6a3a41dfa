"""Rendering the strip summary (``roorient adjust --summary``) as table, JSON, JSONL or CSV."""

from __future__ import annotations

from typing import IO, Any

from roorient.elements import ElementSet, element_set


def _set(doc: dict[str, Any]) -> ElementSet:
    """The summary's element set (``strip.element_set``; dependent when absent)."""
    return element_set(doc["strip"].get("element_set") or "dependent")


def _num(v: Any, digits: int = 5) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def write_summary(doc: dict[str, Any], fmt: str, out: IO[str]) -> None:
    """json: one document; jsonl: one line per model, then one line for the strip;
    csv: one row per model; table: rich tables."""
    from roorient.cli.output import dumps

    if fmt == "json":
        out.write(dumps(doc) + "\n")
    elif fmt == "jsonl":
        for row in doc["models"]:
            out.write(dumps({"schema": doc["schema"], "kind": "model", **row}) + "\n")
        out.write(dumps({"schema": doc["schema"], "kind": "strip", **doc["strip"]}) + "\n")
    elif fmt == "csv":
        import csv

        from roorient.cli.output import csv_cell

        rows = doc["models"]
        es = _set(doc)
        names = ["model", "source", "status", "n", "m0", *es.names, "worst_test",
                 "worst_point", "test", "robust_z_m0", "flags", "error"]
        w = csv.DictWriter(out, fieldnames=names, lineterminator="\n", extrasaction="ignore")
        # the header says the frame: base_db_y ... (the rows' keys are db_y ...); the
        # independent elements are already about the projection centres: dkappa1 ...
        prefix = "base_" if es.centred else ""
        w.writerow({k: prefix + k if k in es.names else k for k in names})
        for r in rows:
            w.writerow({k: csv_cell(";".join(r[k]) if k == "flags" else r.get(k))
                        for k in names})
    else:
        from roorient.cli.output import console

        _table(console(out), doc)
    out.flush()


def _table(con: Any, doc: dict[str, Any]) -> None:
    """Two tables that fit 80 columns: one row per model (lengths in a readable unit, µm
    for mm; angles in the record's unit, radians as µrad; 3 significant digits), then
    the strip's distribution with one column per quantity (the JSON has every figure in
    full, in the record's units)."""
    from rich.table import Table

    from roorient.cli.report_format import show_id
    from roorient.verdict import readable_unit

    strip = doc["strip"]
    es = _set(doc)
    elements, angles, pretty = es.names, es.angles, es.pretty
    frame = "base-centred elements" if es.centred else "elements about the projection centres"
    unit = strip["angle_unit"]
    ak = 1.0
    if unit == "rad":  # radians as µrad here: 112 µrad, not 0.000112 rad
        unit, ak = "µrad", 1e6
    ok = [r for r in doc["models"] if r["status"] == "ok"]
    units = {r.get("length_unit") for r in ok}
    length = units.pop() if len(units) == 1 else None  # one unit for the whole strip
    ru, k = readable_unit(length) if length else ("", 1.0)
    m0_units = {r.get("m0_unit") for r in ok}
    m0_length = len(m0_units) == 1 and m0_units.pop() == length and length is not None
    mk = k if m0_length else 1.0

    # the units go into the titles, so that the headers stay short
    what = (f"m0 and lengths in {ru}, angles in {unit}" if m0_length else
            f"lengths in {ru}, angles in {unit}" if ru else f"angles in {unit}")
    from roorient.cli.columns import print_table

    heads = ["model", "N", "m0", *(pretty[e] for e in elements), "worst test"]
    rows = []
    for r in doc["models"]:
        worst = _num(r["worst_test"], 3)
        if r.get("worst_point") is not None:
            worst += f" {show_id(str(r['worst_point']))}"
        rows.append([show_id(str(r["model"])) + (" *" if r["flags"] else ""), str(r["n"]),
                     _num(None if r["m0"] is None else r["m0"] * mk, 3),
                     *(_num(None if r[e] is None else r[e] * (ak if e in angles else k), 3)
                       for e in elements), worst])
    print_table(con, [(c, "left" if c == "model" else "right") for c in heads], rows,
                title=show_id(f"models: {frame} ({what})"))
    for r in doc["models"]:  # the flags under the table: the model column stays narrow
        if r["flags"]:
            con.print(f"  * {show_id(str(r['model']))}: {show_id(', '.join(r['flags']))}")
    s = Table(title=f"strip: {strip['adjusted']} adjusted, {strip['failed']} failed "
              "(the units above)", show_edge=False, pad_edge=False)
    quantities = [("m0", strip["m0"], mk)] + [
        (pretty[e], strip["elements"][e], ak if e in angles else k) for e in elements]
    s.add_column("")
    for head in heads[2:-1]:
        s.add_column(head, justify="right")
    for stat, key in (("count", "count"), ("median", "median"), ("MAD", "mad"),
                      ("1.4826 MAD", "robust_sigma"), ("p5", "p5"), ("p25", "p25"),
                      ("p75", "p75"), ("p95", "p95"), ("min", "min"), ("max", "max")):
        cells = [str(d[key]) if key == "count" else
                 _num(None if d[key] is None else d[key] * f, 3) for _, d, f in quantities]
        s.add_row(stat, *cells)
    con.print(s)
    out = strip["m0_outliers"]
    listed = ", ".join(f"{show_id(str(o['model']))} (m0 = {_num(o['m0'] * mk, 3)}, "
                       f"z = {o['robust_z']:.1f})" for o in out)
    con.print(f"models whose m0 stands out ({strip['outlier_rule']}):"
              + (f"\n  {listed}" if out else " none"))
