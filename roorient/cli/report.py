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
    s0 = rec.get("sigma0") or {}
    row["sigma0"] = s0.get("value")
    row["sigma0_source"] = s0.get("source")
    gt = rec.get("global_test") or {}
    row["global_T"] = gt.get("statistic")
    row["global_p"] = gt.get("p_value")
    row["global_passed"] = gt.get("passed")
    st = rec.get("statistics") or {}
    row["test"] = st.get("test")
    row["critical_value"] = st.get("critical_value")
    row["largest_point"] = st.get("largest")
    row["outliers"] = st.get("outliers")
    row["locatable"] = st.get("locatable")
    # always the same columns (the CSV header comes from the first record)
    row["snooped"] = " ".join(str(s["point"]) for s in rec.get("snooping") or [])
    row["robust_iterations"] = (rec.get("robust") or {}).get("iterations")
    row["rejected"] = " ".join(str(r["point"]) for r in rec.get("rejected") or [])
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
    _render_global(con, rec)
    t = Table(title=None, show_edge=False, pad_edge=False)
    t.add_column("element")
    t.add_column("unit")
    t.add_column("about the centre", justify="right")
    t.add_column("std", justify="right")
    t.add_column("t", justify="right")
    t.add_column("base-centred", justify="right")
    t.add_column("std", justify="right")
    t.add_column("t", justify="right")
    for name in ELEMENTS:
        e = rec["elements"][name]
        b = rec["base_elements"][name]
        unit = units["angle"] if name in ANGLES else units["length"]
        t.add_row(PRETTY[name], unit, _num(e["value"]), _num(e["std"], 3), _ratio(e),
                  _num(b["value"]), _num(b["std"], 3), _ratio(b))
    con.print(t)
    corr = rec.get("correlation")
    if corr:
        c_t = Table(title=None, show_edge=False, pad_edge=False)
        c_t.add_column("correlation")
        for name in ELEMENTS:
            c_t.add_column(PRETTY[name], justify="right")
        for i, name in enumerate(ELEMENTS):
            c_t.add_row(PRETTY[name], *[
                "" if j > i else _num(corr[i][j], 3) if corr[i][j] is not None else "—"
                for j in range(len(ELEMENTS))])
        con.print(c_t)
    if rec.get("residuals"):
        _render_residuals(con, rec)
    _render_blunders(con, rec)
    for w in rec.get("warnings") or []:
        con.print(f"  [yellow]warning:[/] {w}")
    con.print()


def _ratio(e: dict[str, Any]) -> str:
    if e.get("std") in (None, 0) or e.get("value") is None:
        return "—"
    return f"{e['value'] / e['std']:.2f}"


def _render_global(con: Any, rec: dict[str, Any]) -> None:
    """The global block: sigma0 a priori / a posteriori, f, T, chi-square interval, p."""
    s0 = rec.get("sigma0") or {}
    st = rec.get("statistics") or {}
    gt = rec.get("global_test")
    prior = s0.get("value") if s0.get("source") == "a priori" else None
    con.print(
        f"  sigma0 a priori = {_num(prior)}   m0 a posteriori = {_num(rec.get('m0'))}   "
        f"used for std and tests: {s0.get('source') or 'none'}"
    )
    if gt:
        lo, hi = gt["chi2_interval"]
        rlo, rhi = gt["m0_ratio_interval"]
        verdict = "[green]passed[/]" if gt["passed"] else "[bold red]FAILED[/]"
        con.print(
            f"  global test (two-sided, alpha = {_num(gt['alpha'], 3)}): T = vᵀPv/σ0² = "
            f"{_num(gt['statistic'], 5)}, χ²({gt['dof']}) interval [{_num(lo, 5)}, {_num(hi, 5)}], "
            f"p = {_num(gt['p_value'], 3)}: {verdict}"
        )
        con.print(f"  m0/σ0 = {_num(gt['m0_ratio'], 4)}, accepted in [{_num(rlo, 4)}, "
                  f"{_num(rhi, 4)}]")
    elif rec.get("redundancy") == 0:
        con.print("  global test: not applicable (f = 0)")
    else:
        con.print("  global test: not applicable (no a priori sigma0; give --sigma0, "
                  "e.g. 1 when the sigma column is right)")
    if st:
        name = "Baarda w" if st.get("test") == "baarda_w" else "Pope τ"
        con.print(
            f"  single tests: {name}, two-sided, alpha0 = {_num(st['alpha0'], 3)}, critical "
            f"value {_num(st.get('critical_value'), 4)};  MDB: beta = {_num(st['beta'], 3)}, "
            f"delta0 = {_num(st['delta0'], 4)};  weak: r < {_num(st['weak_r'])}, "
            f"uncontrolled: r < {_num(st['uncontrolled_r'])}"
        )
        if st.get("largest") is not None:
            lv = st.get("largest_value")
            sym = "w" if st.get("test") == "baarda_w" else "τ"
            val = f"|{sym}| = {_num(abs(lv), 4)} ({sym} = {_num(lv, 4)})" if lv is not None else ""
            over = ("over critical" if st.get("outliers") else "not over critical")
            con.print(f"  largest {val} at point {st['largest']} ({over}); "
                      f"{st.get('outliers', 0)} over critical")
        if st.get("note"):
            con.print(f"  [yellow]note:[/] {st['note']}")


def _render_residuals(con: Any, rec: dict[str, Any]) -> None:
    from rich.table import Table

    units = rec["units"]
    lu = units["length"]
    first = rec["residuals"][0]
    test = "w" if first.get("test") == "baarda_w" else "τ"
    r = Table(show_edge=False, pad_edge=False)
    r.add_column("point")
    r.add_column(f"v [{lu}]", justify="right")
    r.add_column("weight", justify="right")
    has_stats = "r" in first
    if has_stats:
        r.add_column("r [%]", justify="right")
        r.add_column(test, justify="right")
        r.add_column("t", justify="right")
        r.add_column(f"blunder [{lu}]", justify="right")
        r.add_column(f"MDB [{lu}]", justify="right")
        r.add_column("markers")
    for res in rec["residuals"]:
        row = [str(res["point"]), _num(res["v"], 4), _num(res.get("weight"), 4)]
        if has_stats:
            marks = res.get("markers") or []
            style = "bold red" if res.get("outlier") else ""
            mtext = " ".join(marks)
            row += [_num(None if res.get("r") is None else 100 * res["r"], 3),
                    _num(res.get("w"), 3), _num(res.get("t"), 3), _num(res.get("blunder"), 3),
                    _num(res.get("mdb"), 3), f"[{style}]{mtext}[/]" if style else mtext]
        r.add_row(*row)
    con.print(r)
    if has_stats:
        e = Table(title=None, show_edge=False, pad_edge=False)
        e.add_column("effect of an MDB-sized blunder")
        for name in ELEMENTS:
            unit = units["angle"] if name in ANGLES else lu
            e.add_column(f"{PRETTY[name]} [{unit}]", justify="right")
        e.add_column("(base-centred db_y, db_z)", justify="right")
        for res in rec["residuals"]:
            eff = res.get("mdb_effect") or {}
            beff = res.get("mdb_effect_base") or {}
            e.add_row(str(res["point"]), *[_num(eff.get(n), 3) for n in ELEMENTS],
                      f"{_num(beff.get('db_y'), 3)}, {_num(beff.get('db_z'), 3)}")
        con.print(e)


def _render_blunders(con: Any, rec: dict[str, Any]) -> None:
    from rich.table import Table

    snoop = rec.get("snooping")
    if snoop is not None:
        if snoop:
            s = Table(title=None, show_edge=False, pad_edge=False)
            s.add_column("snooping step", justify="right")
            s.add_column("removed point")
            s.add_column("test value", justify="right")
            s.add_column("critical", justify="right")
            s.add_column("m0 before", justify="right")
            s.add_column("m0 after", justify="right")
            for k, step in enumerate(snoop, 1):
                s.add_row(str(k), str(step["point"]), _num(step["w"], 4),
                          _num(step.get("critical"), 4), _num(step["m0_before"], 4),
                          _num(step["m0_after"], 4))
            con.print(s)
        else:
            con.print("  snooping: nothing removed")
        if rec.get("snooping_stop"):
            con.print(f"  snooping stopped: {rec['snooping_stop']}")
    rob = rec.get("robust")
    if rob:
        tune = ", ".join(f"{k} = {v:g}" for k, v in rob["tuning"].items())
        con.print(
            f"  robust IRLS ({rob['method']}, {tune}): {rob['iterations']} iterations, "
            f"{'converged' if rob['converged'] else 'NOT converged'}; scale "
            f"{_num(rob['scale'], 4)} ({rob['scale_source']}); rejected when |u| > "
            f"{_num(rob['reject_above'], 4)} or weight 0"
        )
        low = [f"{w['point']}:{w['factor']:.2f}" for w in rob["weights"] if w["factor"] < 1]
        con.print(f"  final weight factors below 1: {', '.join(low) if low else 'none'}")
    rej = rec.get("rejected")
    if rej:
        con.print("  rejected (residual against the final solution): " + ", ".join(
            f"{x['point']} v = {_num(x['v'], 4)}" for x in rej))
