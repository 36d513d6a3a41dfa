"""The expert's sections of the adjustment table (``--verbose``/``-v``): the rotation
centre, the test settings, the elements about the centre, the correlation matrix,
the residuals with t, blunder and MDB, the MDB effects and the cofactors.

Numbers below the rounding noise of their own computation print as 0
(``report.clean_num``): a correlation of 1e-18 is a 0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.cli.report_format import (
    NOISE,
    clean_num,
    num,
    p_text,
    pairs,
    scaled,
    show_id,
    value_of,
)
from roorient.readings import labels


def render(con: Any, res: Any, units: dict[str, str], angle_unit: str,
           residuals: bool) -> None:
    from rich.table import Table

    from roorient.cli.report_format import factors

    es = res.element_set
    x_d, y_d, z_d = res.centre
    if es.centred:
        con.print(f"  rotation centre ({res.centre_mode}): x_d = {num(x_d)}, "
                  f"y_d = {num(y_d)}, z_d = {num(z_d)}   base b = {num(res.base)} "
                  f"{units['length']}")
    else:
        con.print(f"  rotation centres: O′ = (0, 0, 0) and O″ = (b, 0, 0)   base b = "
                  f"{num(res.base)} {units['length']}")
    con.print(f"  largest correlation (centred) = "
              f"{clean_num(value_of(res.max_correlation), NOISE, 3)}   "
              f"condition = {num(value_of(res.condition), 4)}")
    _settings(con, res)
    k = factors(angle_unit, es)
    names, pretty = es.names, es.pretty
    t = Table(title=None, show_edge=False, pad_edge=False)
    for col in ("element", "unit", "about the centre" if es.centred else "value", "std",
                "value/std"):
        t.add_column(col, justify="left" if col in ("element", "unit") else "right")
    for name, (value, std) in zip(names, pairs(res.x, res.std, k)):
        unit = units["angle"] if name in es.angles else units["length"]
        noise = NOISE * max(abs(value or 0.0), std or 0.0)
        ratio = "—" if not std or value is None else f"{value / std:.2f}"
        t.add_row(pretty[name], unit, clean_num(value, noise), num(std, 3), ratio)
    con.print(t)
    if not residuals:
        return
    for title, mat, noise in (("correlation", res.correlation, NOISE),
                              ("cofactor Q", res.Q, NOISE * float(np.max(np.abs(res.Q))))):
        c_t = Table(title=None, show_edge=False, pad_edge=False)
        c_t.add_column(title)
        for name in names:
            c_t.add_column(pretty[name], justify="right")
        rows = [scaled(row, 1.0) for row in mat]
        for i, name in enumerate(names):
            c_t.add_row(pretty[name], *["" if j > i else clean_num(rows[i][j], noise, 3)
                                        for j in range(len(names))])
        con.print(c_t)
    if res.n:
        _residuals(con, res, units, k)


def _settings(con: Any, res: Any) -> None:
    obs = res.obs_stats
    gt = res.global_test
    if gt:
        con.print(f"  global test (two-sided, alpha = {num(gt.alpha, 3)}): T = vᵀPv/σ0² = "
                  f"{num(gt.statistic, 5)}, χ²({gt.dof}) in [{num(gt.chi2_lower, 5)}, "
                  f"{num(gt.chi2_upper, 5)}], p {p_text(gt.p_value)}")
    st = obs.critical_values()
    name = "Baarda w" if obs.test == "baarda_w" else "Pope τ"
    con.print(f"  single tests: {name}, two-sided, alpha0 = {num(st['alpha0'], 3)}, "
              f"critical value {num(value_of(obs.critical), 4)}")
    con.print(f"  MDB: beta = {num(st['beta'], 3)}, delta0 = {num(st['delta0'], 4)};  "
              f"weak: r < {num(st['weak_r'])}, uncontrolled: r < {num(st['uncontrolled_r'])}")
    if obs.largest >= 0 and obs.locatable:
        lv = float(obs.w[obs.largest])
        sym = "w" if obs.test == "baarda_w" else "τ"
        con.print(f"  largest |{sym}| = {num(abs(lv), 4)} at point "
                  f"{labels([show_id(p) for p in res.points])[obs.largest]}; "
                  f"{int(np.count_nonzero(obs.outlier))} over critical")


def _residuals(con: Any, res: Any, units: dict[str, str], k: np.ndarray) -> None:
    from rich.table import Table

    lu = units["length"]
    obs = res.obs_stats
    test = "w" if obs.test == "baarda_w" else "τ"
    r = Table(show_edge=False, pad_edge=False)
    for col in ("point", f"v [{lu}]", "weight", "r [%]", test, "t", f"blunder [{lu}]",
                f"MDB [{lu}]", "markers"):
        r.add_column(show_id(col), justify="left" if col in ("point", "markers") else "right")
    cols = {key: scaled(getattr(obs, key), 1.0) for key in ("r", "w", "t", "blunder", "mdb")}
    v, weights = scaled(res.v, 1.0), scaled(res.weights, 1.0)
    for i, point in enumerate(labels([show_id(p) for p in res.points])):
        marks = " ".join(obs.markers(i))
        ri = cols["r"][i]
        r.add_row(point, num(v[i], 4), num(weights[i], 4),
                  num(None if ri is None else 100 * ri, 3), num(cols["w"][i], 3),
                  num(cols["t"][i], 3), num(cols["blunder"][i], 3), num(cols["mdb"][i], 3),
                  f"[bold red]{marks}[/]" if obs.outlier[i] else marks)
    con.print(r)
    es = res.element_set
    e = Table(title=None, show_edge=False, pad_edge=False)
    e.add_column("MDB effect")
    for name in es.names:
        unit = units["angle"] if name in es.angles else lu
        e.add_column(show_id(f"{es.pretty[name]} [{unit}]"), justify="right")
    if es.centred:
        e.add_column("base db_y, db_z", justify="right")
    for i, point in enumerate(labels([show_id(p) for p in res.points])):
        eff = scaled(obs.effect[i], k)
        beff = scaled(obs.base_effect[i], k)
        ref = NOISE * max((abs(x) for x in eff + beff if x is not None), default=0.0)
        base = [f"{clean_num(beff[0], ref, 3)}, {clean_num(beff[1], ref, 3)}"] \
            if es.centred else []
        e.add_row(point, *[clean_num(x, ref, 3) for x in eff], *base)
    con.print(e)
