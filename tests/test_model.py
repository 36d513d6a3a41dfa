"""Eq. (1)-(2), (9), (11), (14), (15): the model against the paper's closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import gruber, twelve
from hypothesis import given, settings
from hypothesis import strategies as st

from roorient.model import (
    base_centre,
    design_matrix,
    diagonal_centre,
    predicted_parallax,
    to_base_matrix,
)


def normal_matrix(x, y, z):
    a = design_matrix(x, y, z, diagonal_centre(x, y, z))
    return a.T @ a


@pytest.mark.parametrize("b,k,z", [(90.0, 80.0, 152.0), (60.0, 110.0, 85.0), (1.0, 1.0, 2.0)])
def test_six_points_eq14(b, k, z):
    x, y = gruber(b, k)
    zz = np.full(6, z)
    c = diagonal_centre(x, y, zz)
    assert c[0] == pytest.approx(b / 2)  # eq. (9)
    assert c[2] == pytest.approx(z + 2 / 3 * k * k / z)  # eq. (14), z_d
    n = normal_matrix(x, y, zz)
    expected = np.diag([6, 4 * k**2 / z**2, 1.5 * b**2, k**2 * b**2 / z**2, 4 / 3 * k**4 / z**2])
    scale = np.sqrt(np.outer(np.diag(n), np.diag(n)))
    np.testing.assert_allclose(n / scale, expected / scale, atol=1e-12)


@pytest.mark.parametrize("b,k,z,e", [(90.0, 80.0, 152.0, 30.0), (60.0, 110.0, 85.0, 10.0)])
def test_twelve_points_eq15(b, k, z, e):
    x, y = twelve(b, k, e)
    zz = np.full(12, z)
    c = diagonal_centre(x, y, zz)
    assert c[2] == pytest.approx(z + 2 / 3 * k * k / z)
    n = normal_matrix(x, y, zz)
    f = b * b / 2 - e * (b - e)
    expected = np.diag([12, 8 * k**2 / z**2, 6 * f, 4 * k**2 / z**2 * f, 8 / 3 * k**4 / z**2])
    scale = np.sqrt(np.outer(np.diag(n), np.diag(n)))
    np.testing.assert_allclose(n / scale, expected / scale, atol=1e-12)


def test_printed_eq2_is_the_case_x_d_half_base():
    """Printed (2): db_y' = db_y + x_d dk - z_d dw, db_z' = db_z - x_d dphi, for x_d = b/2."""
    b, z_d = 90.0, 180.0
    t = to_base_matrix(np.array([b / 2, 0.0, z_d]), b)
    el = np.array([0.01, 0.02, 1e-4, 2e-4, 3e-4])
    out = t @ el
    assert out[0] == pytest.approx(el[0] + b / 2 * el[2] - z_d * el[4])
    assert out[1] == pytest.approx(el[1] - b / 2 * el[3])
    np.testing.assert_array_equal(out[2:], el[2:])


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-50, 150), st.floats(-60, 60), st.floats(50, 300),
    st.lists(st.floats(-1e-3, 1e-3), min_size=5, max_size=5),
)
def test_eq2_is_exact_change_of_centre(x_d, y_d, z_d, el):
    """Eq. (1) about any centre and about the base, with elements mapped by (2), agree."""
    rng = np.random.default_rng(1)
    b = 90.0
    x = rng.uniform(0, b, 15)
    y = rng.uniform(-80, 80, 15)
    z = rng.uniform(130, 170, 15)
    centre = np.array([x_d, y_d, z_d])
    el = np.array(el)
    p1 = predicted_parallax(el, x, y, z, centre)
    p2 = predicted_parallax(to_base_matrix(centre, b) @ el, x, y, z, base_centre(b))
    np.testing.assert_allclose(p1, p2, rtol=1e-9, atol=1e-12)


def test_broadcasts_over_a_stack():
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 90, (4, 9))
    y = rng.uniform(-80, 80, (4, 9))
    z = rng.uniform(140, 160, (4, 9))
    c = diagonal_centre(x, y, z)
    a = design_matrix(x, y, z, c)
    for i in range(4):
        np.testing.assert_allclose(a[i], design_matrix(x[i], y[i], z[i], c[i]))
        # the defining property of the diagonal centre: sum a3 = sum a5 = 0
        assert abs(a[i][:, 2].sum()) < 1e-9 and abs(a[i][:, 4].sum()) < 1e-9
