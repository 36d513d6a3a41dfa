"""Rendering of ``roorient design`` records: rich tables, JSON, JSON Lines, CSV."""

from __future__ import annotations

from typing import IO, Any

from roorient.cli.output import console, printable, write_data
from roorient.cli.report_format import NOISE, clean_num, show_id

PRETTY = {"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω",
          "dkappa1": "κ′", "dphi1": "φ′", "dkappa2": "κ″", "dphi2": "φ″", "domega2": "ω″"}
COEFS = ("a_bz", "a_kappa", "a_phi", "a_omega")
#: what each --objective minimises (eq. 20's weight numbers, dimensionless)
OBJECTIVE_NAMES = {"dphi": "a_φ² (weight number of dφ, eq. 20)",
                   "dkappa": "a_κ² (weight number of dκ, eq. 20)",
                   "domega": "a_ω² (weight number of dω, eq. 20)",
                   "trace": "a_κ² + a_φ² + a_ω² (eq. 20)",
                   "det": "log det of the scaled cofactor matrix"}


def _num(v: Any, digits: int = 6) -> str:
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    return f"{v:.{digits}g}"


# ------------------------------------------------------------------ one layout

def flatten_design(rec: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"layout": rec["layout"], "n": rec["n"], "base": rec["base"]}
    row.update({k: rec["centre"][k] for k in ("x_d", "y_d", "z_d", "z_d_eq11")})
    row["normal_max_correlation"] = rec["normal_max_correlation"]
    for name, v in rec["Q"].items():
        row[f"Q_{name}"] = v
    for name, v in rec["base_Q"].items():
        row[f"base_Q_{name}"] = v
    row.update(rec["coefficients"])
    for group in ("std", "base_std"):
        for name, v in (rec.get(group) or {}).items():
            row[f"{group}_{name}"] = v
    row["angle_unit"] = rec["units"]["angle"]
    row["redundancy"] = rec.get("redundancy")
    row["locatable"] = rec.get("locatable")
    return row


def emit_design(out: IO[str], rec: dict[str, Any], fmt: str) -> None:
    if write_data(out, rec, fmt, lambda: [flatten_design(rec)]):
        return
    from rich.table import Table

    con = console(out)
    c = rec["centre"]
    ref = rec["reference"]
    con.print(f"[bold]{show_id(rec['layout'])}[/]   N = {rec['n']}   base b = "
              f"{_num(rec['base'])}   length unit: {rec['units']['length']}")
    if rec.get("element_set", "dependent") == "dependent":
        con.print(f"  rotation centre: x_d = {_num(c['x_d'])}, y_d = {_num(c['y_d'])}, "
                  f"z_d = {_num(c['z_d'], 10)}")
    else:
        con.print("  rotation centres: the projection centres O′ = (0, 0, 0), O″ = (b, 0, 0)")
    if c["z_d_eq11"] is not None:
        con.print(f"  (eq. 11: z_d = {_num(c['z_d_eq11'], 10)})")
    # below the rounding noise of its computation a correlation is 0
    con.print(f"  A^T A: largest off-diagonal correlation = "
              f"{clean_num(rec['normal_max_correlation'], NOISE, 3)} (0 = diagonal)")
    con.print(f"  condition = {_num(rec['condition'], 4)}")
    t = Table(show_edge=False, pad_edge=False)
    t.add_column("element")
    t.add_column("Q (centred)", justify="right")
    t.add_column("Q (base-centred)", justify="right")
    have_std = rec.get("std") is not None
    if have_std:
        from rich.markup import escape

        t.add_column(escape(f"std [{rec['units']['length']} / {rec['units']['angle']}]"),
                     justify="right")
        t.add_column("std base", justify="right")
    for name in rec["Q"]:
        cells = [PRETTY[name], _num(rec["Q"][name], 4), _num(rec["base_Q"][name], 4)]
        if have_std:
            cells += [_num(rec["std"][name], 4), _num(rec["base_std"][name], 4)]
        t.add_row(*cells)
    con.print(t)
    co = rec["coefficients"]
    names = list(co)
    con.print(f"  eq. (20) at b = {_num(ref['b'])}, k = {_num(ref['k'])}, z = {_num(ref['z'])}: "
              + "   ".join(f"{n} = {co[n]:.4f}" for n in names[:2]))
    con.print("    " + "   ".join(f"{n} = {co[n]:.4f}" for n in names[2:]))
    _reliability(con, rec)


def _reliability(con: Any, rec: dict[str, Any]) -> None:
    """f, whether a blunder could be located, and r (and the MDB with --sigma0) of
    every point (``roorient.stats`` through the adjust pipeline)."""
    from rich.table import Table

    f = rec.get("redundancy")
    if f is None:
        return
    if f == 0:
        where = "no redundancy: a blunder cannot even be detected"
    elif rec.get("locatable"):
        where = "a blunder at any one point could be located"
    else:
        where = ("a blunder could be detected but not located "
                 + ("(f = 1: every test value is the same)" if f == 1
                    else "(tied test values)"))
    con.print(f"  reliability: f = {f}; {where}")
    pts = rec.get("points") or []
    if not pts or not isinstance(pts[0], dict):
        return
    lu = rec["units"]["length"]
    t = Table(show_edge=False, pad_edge=False)
    t.add_column("point", overflow="fold")
    for col in ("x", "y", "z", "r"):
        t.add_column(col, justify="right", no_wrap=True)
    have_mdb = any(p.get("mdb") is not None for p in pts)
    if have_mdb:
        from rich.markup import escape

        t.add_column(escape(f"MDB [{lu}]"), justify="right", no_wrap=True)
    for p in pts:
        cells = [show_id(p["point"]), _num(p["x"]), _num(p["y"]), _num(p["z"]),
                 "—" if p["r"] is None else f"{p['r']:.3f}"]
        if have_mdb:
            cells.append(_num(p["mdb"], 3))
        t.add_row(*cells)
    con.print(t)
    if not have_mdb:
        con.print("  (give --sigma0 for the minimal detectable bias of each point)")


# ------------------------------------------------------------------ Table 1

def flatten_table1(doc: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for r in doc["rows"]:
        row: dict[str, Any] = {"n": r["n"], "case": r["case"]}
        for src in ("computed", "printed", "closed_form"):
            for name in COEFS:
                row[f"{src}_{name}"] = r[src][name]
        row["flags"] = "; ".join(r["flags"])
        rows.append(row)
    for case, blk in doc["asymptotic"].items():
        row = {"n": "inf", "case": case}
        for src in ("computed", "printed", "closed_form"):
            for name in COEFS:
                e = blk[src][name]
                row[f"{src}_{name}"] = f"{e['coefficient']:.4g}/{e['denominator']}"
        row["flags"] = "; ".join(blk["flags"])
        rows.append(row)
    return rows


def _wrapped(con: Any, text: str) -> None:
    """A footnote line wrapped at 78 columns, continued with a deeper indent."""
    import textwrap

    from rich.markup import escape

    for line in textwrap.wrap(text, 76, initial_indent="  ", subsequent_indent="    ",
                              break_on_hyphens=False):
        con.print(escape(line), soft_wrap=True)


#: how close the closed forms must come to the computed entries to be printed as agreeing
#: (the finite rows: roundoff; the limit: the extrapolation of rows = cols = 8..128)
FINITE_TOL = 1e-10
LIMIT_TOL = 1e-6


def _closed_form_gap(doc: dict[str, Any]) -> tuple[float, float]:
    """The largest |computed - closed form| of the finite rows and of the limit's
    coefficients (the table prints computed and printed; the JSON has all three)."""
    finite = max((abs(r["computed"][n] - r["closed_form"][n]) for r in doc["rows"]
                  for n in COEFS), default=0.0)
    limit = max((abs(b["computed"][n]["coefficient"] - b["closed_form"][n]["coefficient"])
                 for b in doc["asymptotic"].values() for n in COEFS), default=0.0)
    return finite, limit


def emit_table1(out: IO[str], doc: dict[str, Any], fmt: str) -> None:
    """Table 1 in 80 columns: the finite rows (computed and printed), the limit N -> inf
    one coefficient a row, the closed forms' agreement in one line, the flags wrapped."""
    if write_data(out, doc, fmt, lambda: flatten_table1(doc)):
        return
    from rich.markup import escape
    from rich.table import Table

    con = console(out)
    t = Table(title=escape("Table 1: computed (printed)"), show_edge=False)
    t.add_column("N")
    t.add_column("case")
    for name in COEFS:
        t.add_column(name, justify="right")
    for r in doc["rows"]:
        cells = [str(r["n"]), r["case"]]
        for name in COEFS:
            flagged = any(f.startswith(name + ":") for f in r["flags"])
            mark = " *" if flagged else "  "
            cells.append(f"{r['computed'][name]:.3f} ({r['printed'][name]:.2f}){mark}")
        t.add_row(*cells)
    con.print(t)
    lim = Table(title=escape("N → ∞: coefficient / denominator"), show_edge=False)
    for head in ("", "case", "computed", "printed"):
        lim.add_column(head)
    for name in COEFS:
        for case, blk in doc["asymptotic"].items():
            c, p = blk["computed"][name], blk["printed"][name]
            flagged = any(f.startswith(name + " ") or f.startswith(name + ":")
                          for f in blk["flags"])
            lim.add_row(name, case, f"{c['coefficient']:.3f}/{c['denominator']}",
                        f"{p['coefficient']:.2f}/{p['denominator']}" + (" *" if flagged
                                                                        else ""))
    con.print(lim)
    finite, limit = _closed_form_gap(doc)
    say = [f"within {tol:.0e} {where}" if gap <= tol else f"DIFFER by {gap:.1e} {where}"
           for gap, tol, where in ((finite, FINITE_TOL, "in every finite row"),
                                   (limit, LIMIT_TOL, "in the limit"))]
    _wrapped(con, f"closed forms (14)-(18) and computed: {say[0]}, {say[1]} (all three in "
             "--format json)")
    con.print("* printed value differs from the computed one by more than rounding")
    for r in doc["rows"]:
        for f in r["flags"]:
            _wrapped(con, f"N={r['n']} {r['case']}: {f}")
    for case, blk in doc["asymptotic"].items():
        for f in blk["flags"]:
            _wrapped(con, f"N→∞ {case}: {f}")


def flatten_table1i(doc: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for r in doc["rows"]:
        row: dict[str, Any] = {"n": r["n"], "case": r["case"]}
        for src in ("computed", "from_dependent"):
            row.update({f"{src}_{name}": v for name, v in r[src].items()})
        rows.append(row)
    return rows


def emit_table1i(out: IO[str], doc: dict[str, Any], fmt: str) -> None:
    """Table 1i (``roorient.design.table_independent``): the independent elements'
    coefficients of eq. (20), computed from eq. (1i)."""
    if write_data(out, doc, fmt, lambda: flatten_table1i(doc)):
        return
    from rich.table import Table

    con = console(out)
    ref = doc["reference"]
    names = list(doc["forms"])
    t = Table(title="Table 1i: independent elements, eq. (20)", show_edge=False)
    t.add_column("N")
    t.add_column("case")
    for name in names:
        t.add_column(name, justify="right")
    for r in doc["rows"]:
        t.add_row(str(r["n"]), r["case"], *[f"{r['computed'][n]:.3f}" for n in names])
    con.print(t)
    con.print(f"  at b = {_num(ref['b'])}, k = {_num(ref['k'])}, z = {_num(ref['z'])} "
              "(a_kappa1,2 depend on k/z): sqrt(Q) = a_kappa/b,")
    con.print("  a_phi z/(k b), a_omega2 z/k² (eq. 20; a_omega2 is Table 1's a_omega)")
    ok = doc["largest_difference"] <= 1e-9
    con.print("  against the dependent weights through (2i): "
              + ("agree within 1e-9 (relative)" if ok else
                 f"DIFFER by {doc['largest_difference']:.3g} (relative)"))


# ------------------------------------------------------------------ Figure 2

def flatten_sweep(doc: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for s in doc["steps"]:
        row = {"t": s["t"], "d": s["d"], "e": s["e"]}
        row.update({n: s[n] for n in COEFS})
        row.update({f"Q_{k}": v for k, v in s["Q"].items()})
        rows.append(row)
    return rows


def emit_sweep(out: IO[str], doc: dict[str, Any], fmt: str) -> None:
    if write_data(out, doc, fmt, lambda: flatten_sweep(doc)):
        return
    from rich.table import Table

    con = console(out)
    con.print(f"[bold]Figure 2[/]: N = {doc['n']}, b = {doc['b']:g}, k = {doc['k']:g}, "
              f"z = {doc['z']:g};  {doc['parametrisation']}")
    t = Table(show_edge=False)
    for col in ("t", "d", "e", *COEFS):
        t.add_column(col, justify="right")
    for s in doc["steps"]:
        t.add_row(f"{s['t']:.3f}", f"{s['d']:.3f}", f"{s['e']:.3f}",
                  *(f"{s[n]:.4f}" for n in COEFS))
    con.print(t)
    for n, kind in doc["extremes"].items():
        con.print(f"  {n}: {kind}")


# ------------------------------------------------------------------ optimizer

def emit_optimize(out: IO[str], doc: dict[str, Any], fmt: str) -> None:
    if write_data(out, doc, fmt, lambda: [{"point": c["point"], "x": c["x"], "y": c["y"],
                                           "z": c["z"]} for c in doc["chosen"]]):
        return
    from rich.table import Table

    con = console(out)
    con.print(f"[bold]optimized layout[/]: N = {doc['n']} of {doc['candidates']} candidates, "
              f"{doc['swaps']} swaps")
    con.print(f"  ({doc['algorithm']})")
    con.print(f"  objective {doc['objective']}: {OBJECTIVE_NAMES.get(doc['objective'], '')} "
              f"= {doc['value']:.5g}")
    co = doc["design"]["coefficients"]
    con.print("  " + "   ".join(f"{n} = {co[n]:.4f}" for n in COEFS))
    std = doc["design"].get("std")
    units = doc["design"]["units"]
    if std:
        con.print(f"  std achieved with σ0 = {_num(doc['design']['sigma0'])} {units['length']}:")
        for names, unit in ((("db_y", "db_z"), units["length"]),
                            (("dkappa", "dphi", "domega"), units["angle"])):
            con.print("    " + "   ".join(f"{PRETTY[n]} = {_num(std[n], 4)} {unit}"
                                          for n in names))
    else:
        con.print("  (give --sigma0 for the std this layout achieves)")
    t = Table(show_edge=False)
    for col in ("point", "x", "y", "z"):
        t.add_column(col, justify="right")
    for c in doc["chosen"]:
        t.add_row(printable(c["point"], markup=True), f"{c['x']:.3f}", f"{c['y']:.3f}",
                  f"{c['z']:.3f}")
    con.print(t)
    for c in doc["comparisons"]:
        cc = c["coefficients"]
        con.print(f"  {c['layout']} ({c['distinct_points']} distinct points): objective "
                  f"{c['objective']:.5g}")
        con.print("    " + "   ".join(f"{n} = {cc[n]:.4f}" for n in COEFS))
