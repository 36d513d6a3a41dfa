"""The paper's closed forms (11)-(19) against the numeric weight numbers of eq. (1)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roorient.design import closed_forms as cf
from roorient.design.layouts import CASE_M, PAPER_COUNTS, paper_layout, section2
from roorient.design.weights import weight_numbers

REL = 1e-10


def _numeric(b, k, d, e, rows, cols, z):
    lay = section2(b, k, d, e, rows, cols, z)
    return lay, weight_numbers(lay, reference=(b, k, z))


def _check(sums: cf.Sums, res, rel=REL):
    q = sums.q()
    for name, value in res.q.items():
        assert value == pytest.approx(q[name], rel=rel), name
    assert res.centre[0] == pytest.approx(res.layout.base / 2, rel=1e-12)  # eq. (9)
    assert res.centre[2] == pytest.approx(sums.z_d, rel=rel)  # eq. (11)


GRID = list(itertools.product(
    (60.0, 90.0),            # b
    (55.0, 80.0, 110.0),     # k
    (0.0, 0.3, 1.0),         # d / k
    (0.0, 0.25, 0.5),        # e / b
    (1, 2, 4),               # rows
    (1, 3),                  # cols
    (88.0, 152.0),           # z
))


@pytest.mark.parametrize("b,k,fd,fe,rows,cols,z", GRID[::3])
def test_general_eq12_matches_numeric(b, k, fd, fe, rows, cols, z):
    d, e = fd * k, fe * b
    if rows == 1:  # one row: the area has no extent in y
        d = 0.0
    if cols == 1:
        e = 0.0
    lay, res = _numeric(b, k, d, e, rows, cols, z)
    p = lay.params
    sums = cf.general(b, k, d, e, p["d_prime"], p["e_prime"], z, rows, cols)
    assert sums.a1a1 == lay.n
    _check(sums, res)
    # the symmetric layouts give an exactly diagonal normal matrix
    assert res.normal_max_correlation < 1e-12


@settings(max_examples=60, deadline=None)
@given(
    b=st.floats(20, 300), k=st.floats(20, 300), fd=st.floats(0, 1), fe=st.floats(0, 0.5),
    rows=st.integers(1, 6), cols=st.integers(1, 6), z=st.floats(30, 1000),
)
def test_general_eq12_random(b, k, fd, fe, rows, cols, z):
    d = fd * k if rows > 1 else 0.0
    e = fe * b if cols > 1 else 0.0
    lay, res = _numeric(b, k, d, e, rows, cols, z)
    p = lay.params
    _check(cf.general(b, k, d, e, p["d_prime"], p["e_prime"], z, rows, cols), res, rel=1e-8)


@pytest.mark.parametrize("n_points", sorted(PAPER_COUNTS))
@pytest.mark.parametrize("fd,fe", [(0.0, 0.0), (0.2, 0.1), (0.5, 1 / 3), (0.9, 0.45)])
@pytest.mark.parametrize("b,k,z", [(90.0, 80.0, 152.0), (60.0, 95.0, 88.0)])
def test_special_cases_14_to_18(n_points, fd, fe, b, k, z):
    rows, cols = PAPER_COUNTS[n_points]
    d = fd * k if rows > 1 else 0.0
    e = fe * b if cols > 1 else 0.0
    if n_points == 6:
        d = e = 0.0
    _, res = _numeric(b, k, d, e, rows, cols, z)
    _check(cf.special(n_points, b, k, d, e, z), res)


def test_six_points_eq14():
    """Section 2.1 written out: sums of eq. (14) from the six von Gruber positions."""
    b, k, z = 90.0, 80.0, 152.0
    res = weight_numbers(paper_layout(6, "A", b, k, z))
    x = np.array([0, b, 0, b, 0, b], float)
    y = np.array([0, 0, k, k, -k, -k], float)
    assert sorted(zip(res.layout.x, res.layout.y)) == sorted(zip(x, y))
    assert res.q["db_y"] == pytest.approx(1 / 6)
    assert res.q["db_z"] == pytest.approx(z * z / (4 * k * k))
    assert res.q["dkappa"] == pytest.approx(1 / (1.5 * b * b))
    assert res.q["dphi"] == pytest.approx(z * z / (k * k * b * b))
    assert res.q["domega"] == pytest.approx(3 * z * z / (4 * k**4))
    assert res.centre[2] == pytest.approx(z + 2 / 3 * k * k / z)
    c = res.coefficients
    assert c["a_bz"] == pytest.approx(0.5)
    assert c["a_kappa"] == pytest.approx(math.sqrt(2 / 3))
    assert c["a_phi"] == pytest.approx(1.0)
    assert c["a_omega"] == pytest.approx(math.sqrt(3) / 2)


def test_printed_17_z_d_misprint_is_wrong():
    """(17) prints 6k(k+d); the numeric centre needs 6k(k-d)."""
    b, k, z = 90.0, 80.0, 152.0
    d = 2 / 3 * k
    res = weight_numbers(paper_layout(42, "M", b, k, z))
    printed = z + (6 * k * (k + d) + 2.5 * d * d) / (7 * z)
    corrected = z + (6 * k * (k - d) + 2.5 * d * d) / (7 * z)
    assert res.centre[2] == pytest.approx(corrected, rel=1e-12)
    assert abs(res.centre[2] - printed) > 1.0


@pytest.mark.parametrize("n_points", [42, 110])
def test_printed_a5a5_coefficients_differ(n_points):
    """The printed (17)/(18) sum a5a5 is not the layout's; the corrected one is."""
    b, k, z = 90.0, 80.0, 152.0
    fd = float(CASE_M[n_points][0])
    res = weight_numbers(paper_layout(n_points, "M", b, k, z))
    numeric = 1 / res.q["domega"]
    printed = cf.special_as_printed_a5a5(n_points, k, fd * k, z)
    assert abs(printed - numeric) / numeric > 0.05
    corrected = cf.special(n_points, b, k, fd * k, float(CASE_M[n_points][1]) * b, z).a5a5
    assert corrected == pytest.approx(numeric, rel=1e-12)


@pytest.mark.parametrize("n_points,case", [(n, c) for n in PAPER_COUNTS for c in "AM"])
def test_coefficients_are_pure_numbers(n_points, case):
    """On flat terrain the a_i of eq. (20) do not depend on b, k, z."""
    ref = weight_numbers(paper_layout(n_points, case, 90.0, 80.0, 152.0)).coefficients
    for b, k, z in [(23.0, 11.0, 7.0), (230.0, 200.0, 1520.0), (50.0, 120.0, 60.0)]:
        got = weight_numbers(paper_layout(n_points, case, b, k, z)).coefficients
        for name in ref:
            assert got[name] == pytest.approx(ref[name], rel=1e-10)


def test_relief_breaks_pure_numbers():
    """With terrain relief the a_i depend on z: the scaling argument needs flat terrain."""
    from roorient.design.layouts import Layout

    lay = paper_layout(20, "M", 90.0, 80.0, 152.0)
    dz = np.linspace(-20, 20, lay.n)

    def with_z(scale):
        return Layout("r", lay.x * scale, lay.y * scale, (lay.z + dz) * scale, lay.base * scale,
                      lay.points, {"k": 80.0 * scale})

    a1 = weight_numbers(with_z(1.0)).coefficients["a_omega"]
    lay2 = Layout("r", lay.x, lay.y, lay.z * 2 + dz, lay.base, lay.points, {"k": 80.0})
    a2 = weight_numbers(lay2).coefficients["a_omega"]
    # scaling everything together keeps a_i; changing z alone (relief fixed) does not
    assert weight_numbers(with_z(3.0)).coefficients["a_omega"] == pytest.approx(a1, rel=1e-10)
    assert abs(a2 - a1) > 1e-4


@pytest.mark.parametrize("fd,fe", [(0.0, 0.0), (1.0, 0.5), (0.5, 0.25)])
def test_asymptotic_eq19_against_refined_layouts(fd, fe):
    from roorient.design.table1 import limit_coefficients

    lim = limit_coefficients(fd, fe, 90.0, 80.0, 152.0)
    closed = cf.asymptotic_forms(fd, fe)
    for name in ("a_bz", "a_kappa", "a_phi", "a_omega"):
        assert lim[name]["coefficient"] == pytest.approx(closed[name][0], rel=1e-6), name
    t = fd
    m4 = 1 - 2 * t + 2 * t * t - t**3 + t**4 / 5
    g = (2 - 2 * t + 2 * t * t / 3) ** 2 / m4
    assert lim["a_omega"]["g"] == pytest.approx(g, rel=1e-6)


def test_asymptotic_sums_eq19_large_layout():
    """(19) with d' = e' = 0 approaches a fine layout (relative error O(1/m))."""
    b, k, z = 90.0, 80.0, 152.0
    m = 200
    lay = section2(b, k, k, b / 2, m + 1, m + 1, z)
    # only Q is compared: the reliability test of 40 401 points (N stacked adjustments,
    # design's `locatable`) would take hours and is not what this checks
    res = weight_numbers(lay, reliability=False)
    n = (m + 1) ** 2
    s = cf.asymptotic(n, lay.n, b, k, k, b / 2, z)
    for name, value in s.q().items():
        assert res.q[name] == pytest.approx(value, rel=3 / m), name
