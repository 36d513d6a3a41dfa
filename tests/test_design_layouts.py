"""Layouts: section 2 geometry, N = 4n + 2(e/e' + 1), and the layout CSV reader."""

from __future__ import annotations

import numpy as np
import pytest

from roorient.design.layouts import (
    CASE_M,
    PAPER_COUNTS,
    counts_from_spacing,
    paper_layout,
    section2,
)
from roorient.errors import InputError
from roorient.io.layout import read_layout


@pytest.mark.parametrize("n_points", sorted(PAPER_COUNTS))
@pytest.mark.parametrize("case", ["A", "M"])
def test_paper_layouts_geometry(n_points, case):
    b, k = 90.0, 80.0
    lay = paper_layout(n_points, case, b, k)
    rows, cols = PAPER_COUNTS[n_points]
    n = rows * cols
    assert lay.n == n_points == 4 * n + 2 * cols
    fd, fe = (float(v) for v in CASE_M[n_points]) if case == "M" else (0.0, 0.0)
    d, e = fd * k, fe * b
    area = lay.y != 0
    # areas: |y| in [k - d, k], x in [0, e] or [b - e, b]
    assert np.all((np.abs(lay.y[area]) >= k - d - 1e-12) & (np.abs(lay.y[area]) <= k + 1e-12))
    left = lay.x <= b / 2
    assert np.all(lay.x[left] <= e + 1e-12) and np.all(lay.x[~left] >= b - e - 1e-12)
    assert np.count_nonzero(~area) == 2 * cols  # base line
    # symmetric in y and in x about b/2
    assert sorted(lay.y.tolist()) == sorted((-lay.y).tolist())
    assert np.allclose(sorted(lay.x), sorted(b - lay.x))
    assert np.all(lay.z == lay.z[0])  # flat terrain


def test_counts_from_spacing():
    assert counts_from_spacing(40, 30, 20, 15) == (3, 3)
    assert counts_from_spacing(0, 30, 0, 30) == (1, 2)
    with pytest.raises(ValueError):
        counts_from_spacing(40, 30, 15, 15)
    with pytest.raises(ValueError):
        counts_from_spacing(40, 0, 0, 0)
    with pytest.raises(ValueError):
        section2(90, 80, 100, 10, 2, 2, 152)  # d > k


def test_read_layout_semicolon_decimal_comma(tmp_path):
    p = tmp_path / "l.csv"
    p.write_text("# base: 90,0\n# unit: mm\npoint;x;y;z\nA;0;0;152,5\nB;90;80,25;150\n")
    lay = read_layout(p)
    assert lay.base == 90.0 and lay.unit == "mm"
    assert lay.z.tolist() == [152.5, 150.0] and lay.y.tolist() == [0.0, 80.25]


def test_read_layout_height_and_py_ignored(tmp_path):
    p = tmp_path / "l.csv"
    p.write_text("point,x,y,py\n1,0,0,0.01\n2,90,0,0.02\n")
    lay = read_layout(p, base=90.0, height=152.0)
    assert lay.z.tolist() == [152.0, 152.0]


@pytest.mark.parametrize("text,needle,line", [
    ("point,x,y,z\n1,0,0,152\n", "no base", None),
    ("# base: 90\npoint,x,z\n1,0,152\n", "no column 'y'", 2),
    ("# base: 90\npoint,x,y,z\n1,0,0,152\n1,9,0,152\n", "appears twice", 4),
    ("# base: 90\npoint,x,y,z\n1,0,0,-152\n", "z > 0", 3),
    ("# base: 90\npoint,x,y,z\n1,0,0\n", "fields", 3),
    ("# base: abc\npoint,x,y,z\n1,0,0,152\n", "expected a number", 1),
    ("# base: 90\npoint,x,y\n1,0,0\n", "no z column", 2),
    ("", "empty", 1),  # the one table reader names line 1, as for a parallax file
])
def test_read_layout_errors(tmp_path, text, needle, line):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        read_layout(p)
    assert needle in str(exc.value) and exc.value.line == line
    assert str(exc.value).startswith(str(p))
