"""The CSV reader: columns, delimiters, metadata, contiguity."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import write_csv

from roorient.errors import InputError
from roorient.io.parallax import read_models

ROWS = [(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)]


def test_semicolon_and_decimal_comma(tmp_path):
    text = "# base: 90,5\n# height: 150\nPoint;X;Y;PY\n" + "".join(
        f"{i};{x},0;{y},25;0,0{i}\n" for i, (x, y) in enumerate(ROWS, 1))
    (m,) = read_models(write_csv(tmp_path / "a.csv", text))
    assert m.base == 90.5 and m.height == 150.0
    np.testing.assert_allclose(m.y[:2], [0.25, 0.25])
    np.testing.assert_allclose(m.py[0], 0.01)


def test_tab_bom_crlf_and_comments(tmp_path):
    text = "\ufeff# unit: mm\r\nx\ty\tz\tpy\r\n# a comment\r\n" + "".join(
        f"{x}\t{y}\t150\t0.01\r\n" for x, y in ROWS)
    (m,) = read_models(write_csv(tmp_path / "a.csv", text))
    assert m.n == 6 and m.unit == "mm" and m.points[0] == "1"
    assert m.lines[0] == 4


def test_model_column_groups_and_refuses_to_merge(tmp_path):
    text = "model,x,y,z,py\n" + "".join(f"A,{x},{y},150,0\n" for x, y in ROWS[:3]) + "".join(
        f"B,{x},{y},150,0\n" for x, y in ROWS) + "".join(f"A,{x},{y},150,0\n" for x, y in ROWS[3:])
    models = list(read_models(write_csv(tmp_path / "s.csv", text)))
    assert [m.name for m in models] == ["A", "B", "A"]
    assert models[0].error is None and models[2].error is not None
    assert "appears again" in models[2].error and models[2].error_line == 11


def test_missing_column_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match=r"no column 'py'") as exc:
        list(read_models(write_csv(tmp_path / "a.csv", "x,y,z\n1,2,3\n")))
    assert exc.value.line == 1


def test_bad_number_fails_the_model_with_line_and_column(tmp_path):
    text = "x,y,z,py\n" + "".join(f"{x},{y},150,0\n" for x, y in ROWS) + "1,2,abc,0\n"
    (m,) = read_models(write_csv(tmp_path / "a.csv", text))
    assert m.error_line == 8 and "column 3 ('z')" in m.error and "'abc'" in m.error


def test_duplicate_point_ids(tmp_path):
    text = "point,x,y,z,py\n" + "".join(f"P,{x},{y},150,0\n" for x, y in ROWS)
    (m,) = read_models(write_csv(tmp_path / "a.csv", text))
    assert "appears twice" in m.error and m.error_line == 3
