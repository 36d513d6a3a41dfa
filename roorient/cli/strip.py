"""Rendering the strip summary (``roorient adjust --summary``) as table, JSON, JSONL or CSV."""

from __future__ import annotations

from typing import IO, Any

from roorient.model import ANGLES, ELEMENTS

PRETTY = {"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω"}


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
        names = ["model", "source", "status", "n", "m0", *ELEMENTS, "worst_test",
                 "worst_point", "test", "robust_z_m0", "flags", "error"]
        w = csv.DictWriter(out, fieldnames=names, lineterminator="\n", extrasaction="ignore")
        # the header says the frame: base_db_y ... (the rows' keys are db_y ...)
        w.writerow({k: "base_" + k if k in ELEMENTS else k for k in names})
        for r in rows:
            w.writerow({k: csv_cell(";".join(r[k]) if k == "flags" else r.get(k))
                        for k in names})
    else:
        from roorient.cli.output import console

        _table(console(out), doc)
    out.flush()


def _table(con: Any, doc: dict[str, Any]) -> None:
    from rich.table import Table

    from roorient.cli.output import printable

    strip = doc["strip"]
    unit = strip["angle_unit"]
    t = Table(title="models: base-centred elements", show_edge=False, pad_edge=False)
    for col in ("model", "N", "m0", *("base " + PRETTY[e] for e in ELEMENTS), "worst test",
                "flags"):
        t.add_column(col, justify="left" if col in ("model", "flags") else "right")
    for r in doc["models"]:
        worst = _num(r["worst_test"], 3)
        if r.get("worst_point") is not None:
            worst += f" ({printable(r['worst_point'], markup=True)})"
        t.add_row(printable(r["model"], markup=True), str(r["n"]), _num(r["m0"]),
                  *(_num(r[e]) for e in ELEMENTS), worst, ", ".join(r["flags"]))
    con.print(t)
    s = Table(title=f"strip: {strip['adjusted']} adjusted, {strip['failed']} failed "
              f"(angles in {unit})", show_edge=False, pad_edge=False)
    for col in ("quantity", "count", "median", "MAD", "1.4826 MAD", "p5", "p25", "p75",
                "p95", "min", "max"):
        s.add_column(col, justify="left" if col == "quantity" else "right")
    rows = [("m0", strip["m0"])] + [
        ("base " + PRETTY[e] + (f" [{unit}]" if e in ANGLES else ""), strip["elements"][e])
        for e in ELEMENTS]
    for name, d in rows:
        s.add_row(printable(name, markup=True), str(d["count"]), _num(d["median"]), _num(d["mad"]),
                  _num(d["robust_sigma"]), _num(d["p5"]), _num(d["p25"]), _num(d["p75"]),
                  _num(d["p95"]), _num(d["min"]), _num(d["max"]))
    con.print(s)
    out = strip["m0_outliers"]
    con.print(f"models whose m0 stands out ({strip['outlier_rule']}): "
              + (", ".join(f"{o['model']} (m0 = {_num(o['m0'])}, z = {o['robust_z']:.1f})"
                           for o in out) if out else "none"))
