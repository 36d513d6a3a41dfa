"""The human-readable adjustment report (``--format table``), rendered with rich."""

from __future__ import annotations

from typing import Any

from roorient.model import ANGLES, ELEMENTS

PRETTY = {"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω"}


def _num(v: Any, digits: int = 6) -> str:
    if v is None:
        return "—"
    return f"{v:.{digits}g}"


def flatten(rec: dict[str, Any]) -> dict[str, Any]:
    """One CSV row per model record."""
    row: dict[str, Any] = {
        "model": rec.get("model"), "status": rec.get("status"), "n": rec.get("n"),
        "redundancy": rec.get("redundancy"), "m0": rec.get("m0"),
    }
    centre = rec.get("centre") or {}
    for k in ("x_d", "y_d", "z_d"):
        row[k] = centre.get(k)
    for group, prefix in (("elements", ""), ("base_elements", "base_")):
        els = rec.get(group) or {}
        for name in ELEMENTS:
            e = els.get(name) or {}
            row[prefix + name] = e.get("value")
            row[prefix + name + "_std"] = e.get("std")
    row["condition"] = rec.get("condition")
    row["max_correlation"] = rec.get("max_correlation")
    row["angle_unit"] = (rec.get("units") or {}).get("angle")
    row["error"] = rec.get("error")
    return row


def render_adjust(con: Any, rec: dict[str, Any]) -> None:
    """Print one model record as rich tables."""
    from rich.table import Table

    title = f"model {rec['model']}"
    if rec.get("source"):
        title += f"  ({rec['source']})"
    if rec["status"] != "ok":
        con.print(f"[bold red]{title}: FAILED[/]  {rec.get('error')}")
        return
    units = rec["units"]
    c = rec["centre"]
    s0 = rec.get("sigma0") or {}
    con.print(f"[bold]{title}[/]")
    con.print(
        f"  N = {rec['n']}   redundancy f = {rec['redundancy']}   m0 = {_num(rec['m0'])} "
        f"[{units.get('m0')}]   sigma0 used = {_num(s0.get('value'))} "
        f"({s0.get('source') or 'none'})"
    )
    con.print(
        f"  rotation centre ({c['mode']}): x_d = {_num(c['x_d'])}, y_d = {_num(c['y_d'])}, "
        f"z_d = {_num(c['z_d'])}   base b = {_num(rec['base'])}   length unit: {units['length']}"
    )
    con.print(
        f"  largest correlation of the centred elements = {_num(rec['max_correlation'], 3)}   "
        f"condition (column-scaled normal matrix) = {_num(rec['condition'], 4)}"
    )
    t = Table(title=None, show_edge=False, pad_edge=False)
    t.add_column("element")
    t.add_column("unit")
    t.add_column("about the centre", justify="right")
    t.add_column("std", justify="right")
    t.add_column("base-centred", justify="right")
    t.add_column("std", justify="right")
    for name in ELEMENTS:
        e = rec["elements"][name]
        b = rec["base_elements"][name]
        unit = units["angle"] if name in ANGLES else units["length"]
        t.add_row(PRETTY[name], unit, _num(e["value"]), _num(e["std"], 3),
                  _num(b["value"]), _num(b["std"], 3))
    con.print(t)
    if rec.get("residuals"):
        r = Table(show_edge=False, pad_edge=False)
        r.add_column("point")
        r.add_column(f"v [{units['length']}]", justify="right")
        r.add_column("weight", justify="right")
        for res in rec["residuals"]:
            r.add_row(str(res["point"]), _num(res["v"], 4), _num(res.get("weight"), 4))
        con.print(r)
    for w in rec.get("warnings") or []:
        con.print(f"  [yellow]warning:[/] {w}")
    con.print()
