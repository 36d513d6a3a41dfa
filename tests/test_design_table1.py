"""Table 1 computed from layouts built independently here, and Figure 2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roorient.design.table1 import PRINTED, table1


def independent_layout(n_points, case, b, k):
    """Section 2 built here from its description, not from roorient.design.layouts."""
    spec = {6: (1, 1, 0, 0), 12: (1, 2, 0, 1 / 3), 20: (2, 2, 1 / 2, 1 / 3),
            42: (3, 3, 2 / 3, 2 / 5), 110: (5, 5, 3 / 4, 4 / 9)}
    rows, cols, fd, fe = spec[n_points]
    d, e = (fd * k, fe * b) if case == "M" else (0.0, 0.0)
    pts = []
    xs_left = [e * i / (cols - 1) if cols > 1 else 0.0 for i in range(cols)]
    ys = [k - d * j / (rows - 1) if rows > 1 else k for j in range(rows)]
    for xl in xs_left:
        for xx in (xl, b - xl):
            pts.append((xx, 0.0))
            for yy in ys:
                pts += [(xx, yy), (xx, -yy)]
    return np.array(pts)


def independent_coefficients(pts, b, k, z):
    """Eq. (1) written out once more, with plain numpy."""
    x, y = pts[:, 0], pts[:, 1]
    x_d = x.mean()
    z_d = np.mean(z + y * y / z)
    a = np.column_stack([np.ones_like(x), -y / z, x - x_d, y * (x - x_d) / z,
                         (z - z_d) + y * y / z])
    q = np.linalg.inv(a.T @ a)
    return {"a_bz": math.sqrt(q[1, 1]) * k / z, "a_kappa": math.sqrt(q[2, 2]) * b,
            "a_phi": math.sqrt(q[3, 3]) * k * b / z, "a_omega": math.sqrt(q[4, 4]) * k * k / z}


@pytest.fixture(scope="module")
def doc():
    return table1().to_dict()


def test_rows_match_independent_computation(doc):
    b, k, z = 90.0, 80.0, 152.0
    assert len(doc["rows"]) == 10
    for row in doc["rows"]:
        pts = independent_layout(row["n"], row["case"], b, k)
        assert len(pts) == row["n"]
        ind = independent_coefficients(pts, b, k, z)
        for name, v in ind.items():
            assert row["computed"][name] == pytest.approx(v, rel=1e-10)
            assert row["closed_form"][name] == pytest.approx(v, rel=1e-10)


def test_flags_are_exactly_the_disagreements(doc):
    for row in doc["rows"]:
        printed = dict(zip(("a_bz", "a_kappa", "a_phi", "a_omega"),
                           PRINTED[(row["n"], row["case"])]))
        assert row["printed"] == printed
        expected = {n for n in printed if abs(printed[n] - row["computed"][n]) > 0.005 + 1e-12}
        flagged = {f.split(":")[0] for f in row["flags"]}
        assert flagged == expected


def test_six_point_row_has_equal_cases(doc):
    a, m = [r for r in doc["rows"] if r["n"] == 6]
    assert a["computed"] == m["computed"]


def test_asymptotic_row_is_a_limit(doc):
    """The limit agrees with the finite rows: a_phi sqrt(n) for case A is 1 for all n."""
    asym = doc["asymptotic"]
    for row in doc["rows"]:
        if row["case"] == "A" and row["n"] > 6:
            n = {12: 2, 20: 4, 42: 9, 110: 25}[row["n"]]
            assert row["computed"]["a_phi"] * math.sqrt(n) == pytest.approx(
                asym["A"]["computed"]["a_phi"]["coefficient"], rel=1e-8)
    # case M: a_kappa sqrt(N) approaches sqrt(12) from the finite layouts' side
    m = {r["n"]: r["computed"]["a_kappa"] * math.sqrt(r["n"]) for r in doc["rows"]
         if r["case"] == "M"}
    lim = asym["M"]["computed"]["a_kappa"]["coefficient"]
    assert abs(m[110] - lim) < abs(m[42] - lim) < abs(m[20] - lim)
    assert set(asym) == {"A", "M"}
    for blk in asym.values():
        assert set(blk) >= {"computed", "printed", "closed_form", "flags"}


def test_sweep_figure2():
    from roorient.design.weights import sweep

    doc = sweep(21).to_dict()
    assert doc["schema"] == "roorient/sweep/1" and doc["n"] == 20
    steps = doc["steps"]
    assert steps[0]["t"] == 0 and steps[-1]["t"] == 1
    t1 = table1().to_dict()
    rows = {(r["n"], r["case"]): r["computed"] for r in t1["rows"]}
    for name in ("a_bz", "a_kappa", "a_phi", "a_omega"):
        assert steps[0][name] == pytest.approx(rows[(20, "A")][name])
        assert steps[-1][name] == pytest.approx(rows[(20, "M")][name])
    ex = doc["extremes"]
    assert ex["a_bz"] == ex["a_kappa"] == ex["a_phi"] == "increasing"
    assert ex["a_omega"].startswith("interior maximum")
    # the interior maximum of sum a5a5's inverse: (16) is minimal at (k-d)^2 = 2/3 k^2
    t_star = 2 * (1 - math.sqrt(2 / 3))
    assert float(ex["a_omega"].split("t=")[1]) == pytest.approx(t_star, abs=2e-3)
    for s in steps:
        assert set(s["Q"]) == {"db_z", "dkappa", "dphi", "domega"}
