"""The human-readable adjustment report (``--format table``), rendered with rich."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from roorient.cli.output import printable
from roorient.model import ANGLES, ELEMENTS
from roorient.units import angle_factor

PRETTY = {"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω"}


def _num(v: Any, digits: int = 6) -> str:
    if v is None:
        return "—"
    return f"{v:.{digits}g}"


def _scaled(values: Any, factor: Any) -> list[float | None]:
    return [None if not math.isfinite(v) else v
            for v in (np.asarray(values, float) * factor).tolist()]


def _factors(angle_unit: str) -> np.ndarray:
    fa = angle_factor(angle_unit)
    return np.array([fa if name in ANGLES else 1.0 for name in ELEMENTS])


def _value(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else v


def flatten(res: Any, angle_unit: str = "rad") -> dict[str, Any]:
    """One CSV row per model: a result object (or a failed model), in the record's units."""
    from roorient.result import FailedModel

    row: dict[str, Any] = {"model": res.model, "status": res.status, "n": res.n,
                           "redundancy": max(res.n - 5, 0) if isinstance(res, FailedModel)
                           else res.redundancy}
    if isinstance(res, FailedModel):
        empty = ["m0", "x_d", "y_d", "z_d"] + [p + n + s for p in ("", "base_")
                                             for n in ELEMENTS for s in ("", "_std")]
        row.update({k: None for k in empty})
        row.update({k: None for k in ("sigma0", "sigma0_source", "global_T", "global_p",
                                      "global_passed", "test", "critical_value",
                                      "largest_point", "outliers", "locatable")})
        row.update({"snooped": "", "robust_iterations": None, "rejected": "",
                    "condition": None, "max_correlation": None, "angle_unit": angle_unit,
                    "error": res.error})
        return row
    k = _factors(angle_unit)
    row["m0"] = res.m0
    row.update(zip(("x_d", "y_d", "z_d"), res.centre))
    for x, std, prefix in ((res.x, res.std, ""), (res.base_x, res.base_std, "base_")):
        values = _scaled(x, k)
        stds = [None] * 5 if std is None else _scaled(std, k)
        for name, v, s in zip(ELEMENTS, values, stds):
            row[prefix + name] = v
            row[prefix + name + "_std"] = s
    row["sigma0"] = res.sigma0
    row["sigma0_source"] = res.sigma0_source
    gt = res.global_test
    row["global_T"] = None if gt is None else gt.statistic
    row["global_p"] = None if gt is None else gt.p_value
    row["global_passed"] = None if gt is None else gt.passed
    obs = res.obs_stats
    row["test"] = obs.test
    row["critical_value"] = _value(obs.critical)
    row["largest_point"] = res.points[obs.largest] if obs.largest >= 0 else None
    row["outliers"] = int(np.count_nonzero(obs.outlier))
    row["locatable"] = obs.locatable
    # always the same columns (the CSV header comes from the first record)
    extra = res.extra
    row["snooped"] = " ".join(str(s["point"]) for s in extra.get("snooping") or [])
    row["robust_iterations"] = (extra.get("robust") or {}).get("iterations")
    row["rejected"] = " ".join(str(r["point"]) for r in extra.get("rejected") or [])
    row["condition"] = _value(res.condition)
    row["max_correlation"] = _value(res.max_correlation)
    row["angle_unit"] = angle_unit
    row["error"] = None
    return row


def render_adjust(con: Any, res: Any, angle_unit: str = "rad", residuals: bool = True) -> None:
    """Print one result object (or failed model) as rich tables, angles in ``angle_unit``."""
    from rich.table import Table

    from roorient.record import units_of
    from roorient.result import FailedModel

    title = f"model {printable(res.model, markup=True)}"
    if res.source:
        title += f"  ({printable(res.source, markup=True)})"
    if isinstance(res, FailedModel):
        con.print(f"[bold red]{title}: FAILED[/]  {printable(res.error, markup=True)}")
        return
    units = units_of(res.length_unit, res.weighting, angle_unit)
    x_d, y_d, z_d = res.centre
    con.print(f"[bold]{title}[/]")
    con.print(
        f"  N = {res.n}   redundancy f = {res.redundancy}   m0 = {_num(res.m0)} "
        f"[{units['m0']}]   sigma0 used = {_num(res.sigma0)} "
        f"({res.sigma0_source or 'none'})"
    )
    con.print(
        f"  rotation centre ({res.centre_mode}): x_d = {_num(x_d)}, y_d = {_num(y_d)}, "
        f"z_d = {_num(z_d)}   base b = {_num(res.base)}   length unit: {units['length']}"
    )
    con.print(
        f"  largest correlation of the centred elements = "
        f"{_num(_value(res.max_correlation), 3)}   "
        f"condition (column-scaled normal matrix) = {_num(_value(res.condition), 4)}"
    )
    _render_global(con, res)
    t = Table(title=None, show_edge=False, pad_edge=False)
    t.add_column("element")
    t.add_column("unit")
    t.add_column("about the centre", justify="right")
    t.add_column("std", justify="right")
    t.add_column("t", justify="right")
    t.add_column("base-centred", justify="right")
    t.add_column("std", justify="right")
    t.add_column("t", justify="right")
    k = _factors(angle_unit)
    centred = _pairs(res.x, res.std, k)
    based = _pairs(res.base_x, res.base_std, k)
    for name, e, b in zip(ELEMENTS, centred, based):
        unit = units["angle"] if name in ANGLES else units["length"]
        t.add_row(PRETTY[name], unit, _num(e[0]), _num(e[1], 3), _ratio(e),
                  _num(b[0]), _num(b[1], 3), _ratio(b))
    con.print(t)
    if residuals:
        corr = [_scaled(row, 1.0) for row in res.correlation]
        c_t = Table(title=None, show_edge=False, pad_edge=False)
        c_t.add_column("correlation")
        for name in ELEMENTS:
            c_t.add_column(PRETTY[name], justify="right")
        for i, name in enumerate(ELEMENTS):
            c_t.add_row(PRETTY[name], *[
                "" if j > i else _num(corr[i][j], 3) if corr[i][j] is not None else "—"
                for j in range(len(ELEMENTS))])
        con.print(c_t)
        if res.n:
            _render_residuals(con, res, units, k)
    _render_blunders(con, res.extra)
    for w in res.warnings:
        con.print(f"  [yellow]warning:[/] {w}")
    con.print()


def _pairs(x: np.ndarray, std: np.ndarray | None, k: np.ndarray
           ) -> list[tuple[float | None, float | None]]:
    values = _scaled(x, k)
    stds = [None] * len(values) if std is None else _scaled(std, k)
    return list(zip(values, stds))


def _ratio(e: tuple[float | None, float | None]) -> str:
    value, std = e
    if std in (None, 0) or value is None:
        return "—"
    return f"{value / std:.2f}"


def _render_global(con: Any, res: Any) -> None:
    """The global block: sigma0 a priori / a posteriori, f, T, chi-square interval, p."""
    obs = res.obs_stats
    gt = res.global_test
    prior = res.sigma0 if res.sigma0_source == "a priori" else None
    con.print(
        f"  sigma0 a priori = {_num(prior)}   m0 a posteriori = {_num(res.m0)}   "
        f"used for std and tests: {res.sigma0_source or 'none'}"
    )
    if gt:
        lo, hi = gt.chi2_lower, gt.chi2_upper
        rlo, rhi = gt.ratio_interval
        verdict = "[green]passed[/]" if gt.passed else "[bold red]FAILED[/]"
        con.print(
            f"  global test (two-sided, alpha = {_num(gt.alpha, 3)}): T = vᵀPv/σ0² = "
            f"{_num(gt.statistic, 5)}, χ²({gt.dof}) interval [{_num(lo, 5)}, {_num(hi, 5)}], "
            f"p = {_num(gt.p_value, 3)}: {verdict}"
        )
        con.print(f"  m0/σ0 = {_num(float(np.sqrt(gt.statistic / gt.dof)), 4)}, accepted in "
                  f"[{_num(rlo, 4)}, {_num(rhi, 4)}]")
    elif res.redundancy == 0:
        con.print("  global test: not applicable (f = 0)")
    else:
        con.print("  global test: not applicable (no a priori sigma0; give --sigma0, "
                  "e.g. 1 when the sigma column is right)")
    st = obs.critical_values()
    name = "Baarda w" if obs.test == "baarda_w" else "Pope τ"
    con.print(
        f"  single tests: {name}, two-sided, alpha0 = {_num(st['alpha0'], 3)}, critical "
        f"value {_num(_value(obs.critical), 4)};  MDB: beta = {_num(st['beta'], 3)}, "
        f"delta0 = {_num(st['delta0'], 4)};  weak: r < {_num(st['weak_r'])}, "
        f"uncontrolled: r < {_num(st['uncontrolled_r'])}"
    )
    outliers = int(np.count_nonzero(obs.outlier))
    if obs.largest >= 0:
        lv = float(obs.w[obs.largest])
        sym = "w" if obs.test == "baarda_w" else "τ"
        val = f"|{sym}| = {_num(abs(lv), 4)} ({sym} = {_num(lv, 4)})"
        over = "over critical" if outliers else "not over critical"
        con.print(f"  largest {val} at point {res.points[obs.largest]} ({over}); "
                  f"{outliers} over critical")
    note = obs.note(res.points)
    if note:
        con.print(f"  [yellow]note:[/] {note}")


def _render_residuals(con: Any, res: Any, units: dict[str, str], k: np.ndarray) -> None:
    from rich.table import Table

    lu = units["length"]
    obs = res.obs_stats
    test = "w" if obs.test == "baarda_w" else "τ"
    r = Table(show_edge=False, pad_edge=False)
    r.add_column("point")
    r.add_column(f"v [{lu}]", justify="right")
    r.add_column("weight", justify="right")
    r.add_column("r [%]", justify="right")
    r.add_column(test, justify="right")
    r.add_column("t", justify="right")
    r.add_column(f"blunder [{lu}]", justify="right")
    r.add_column(f"MDB [{lu}]", justify="right")
    r.add_column("markers")
    cols = {key: _scaled(getattr(obs, key), 1.0) for key in ("r", "w", "t", "blunder", "mdb")}
    v, weights = _scaled(res.v, 1.0), _scaled(res.weights, 1.0)
    for i, point in enumerate(res.points):
        marks = obs.markers(i)
        style = "bold red" if obs.outlier[i] else ""
        mtext = " ".join(marks)
        ri = cols["r"][i]
        r.add_row(printable(point, markup=True), _num(v[i], 4), _num(weights[i], 4),
                  _num(None if ri is None else 100 * ri, 3), _num(cols["w"][i], 3),
                  _num(cols["t"][i], 3), _num(cols["blunder"][i], 3), _num(cols["mdb"][i], 3),
                  f"[{style}]{mtext}[/]" if style else mtext)
    con.print(r)
    e = Table(title=None, show_edge=False, pad_edge=False)
    e.add_column("effect of an MDB-sized blunder")
    for name in ELEMENTS:
        unit = units["angle"] if name in ANGLES else lu
        e.add_column(f"{PRETTY[name]} [{unit}]", justify="right")
    e.add_column("(base-centred db_y, db_z)", justify="right")
    for i, point in enumerate(res.points):
        eff = _scaled(obs.effect[i], k)
        beff = _scaled(obs.base_effect[i], k)
        e.add_row(printable(point, markup=True), *[_num(x, 3) for x in eff],
                  f"{_num(beff[0], 3)}, {_num(beff[1], 3)}")
    con.print(e)


def _render_blunders(con: Any, rec: dict[str, Any]) -> None:
    """The snooping and IRLS logs of a result (``AdjustmentResult.extra``)."""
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
                s.add_row(str(k), printable(step["point"], markup=True), _num(step["w"], 4),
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
