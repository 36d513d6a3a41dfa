"""Degenerate geometry named in words (roorient.relative.degenerate), as adjust does."""

from __future__ import annotations

import numpy as np
import pytest
from _orient_data import BX, FOCAL, images, totals
from conftest import run

from roorient.errors import GeometryError
from roorient.relative.iterate import orient, project_pair

TRUTH = totals(1.0, -1.0, 1.0, -1.0, 1.0)


def _images_of(X, Y, Z, truth=TRUTH, bx=BX):
    return project_pair(X, Y, Z, focal=FOCAL, bx=bx, totals=truth)


def test_points_on_one_line_are_named():
    t = np.linspace(0.0, 90.0, 9)
    x1, y1, x2, y2 = _images_of(t, 1.5 * t - 60.0, -150.0 + 0.1 * t)
    with pytest.raises(GeometryError, match="all points lie on one line") as info:
        orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert "not determined" in str(info.value)


@pytest.mark.parametrize("slope", [0.0, 0.4, -0.6])
def test_points_on_a_plane_containing_the_base_are_the_danger_cylinder(slope):
    # the plane through the base B = (bx, by, bz) and the direction (0, 1, slope) x ...:
    # points P = s B + u w with w = (0, cos, sin) turned so that the plane holds B
    rng = np.random.default_rng(3)
    b = np.array([BX, TRUTH[0], TRUTH[1]])
    w = np.array([0.0, slope, -1.0])
    w -= (w @ b) / (b @ b) * b
    s = rng.uniform(-0.1, 1.1, 12)
    u = rng.uniform(130.0, 170.0, 12) / np.abs(w[2])
    P = s[:, None] * b + u[:, None] * w
    x1, y1, x2, y2 = _images_of(P[:, 0], P[:, 1], P[:, 2])
    with pytest.raises(GeometryError, match="plane that contains the base") as info:
        orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert "danger cylinder" in str(info.value)


def test_a_good_layout_is_not_called_degenerate():
    x1, y1, x2, y2 = images(TRUTH, seed=2)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert res.converged and res.warnings == ()


def test_a_base_too_short_for_the_depth_is_a_warning():
    bx = 3.0
    rng = np.random.default_rng(4)
    X = rng.uniform(-60, 60, 15)
    Y = rng.uniform(-90, 90, 15)
    Z = -FOCAL * (1 + rng.uniform(-0.1, 0.1, 15))
    x1, y1, x2, y2 = _images_of(X, Y, Z, truth=totals(0.1, -0.1, 1.0, -1.0, 1.0), bx=bx)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=bx)
    assert res.converged
    assert any("base is too short for the depth" in w for w in res.warnings)
    ratio = float(np.hypot(bx, np.hypot(*res.totals[:2])) / np.median(-res.Z))
    assert f"base-to-height ratio {ratio:.3g}" in " ".join(res.warnings)


def test_coordinates_not_reduced_to_the_principal_point_are_a_warning(tmp_path, capsys):
    x1, y1, x2, y2 = images(TRUTH, seed=2)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert res.warnings == ()
    # comparator coordinates: the principal point at (120, 115) mm
    shifted = orient(x1 + 120, y1 + 115, x2 + 120, y2 + 115, focal=FOCAL, bx=BX)
    assert any("do not look reduced to the principal point" in w for w in shifted.warnings)
    f = tmp_path / "pair.csv"
    rows = ["# focal: 153", "point,x1,y1,x2,y2"]
    rows += [f"P{i},{a + 120:.4f},{b + 115:.4f},{c + 120:.4f},{d + 115:.4f}"
             for i, (a, b, c, d) in enumerate(zip(x1, y1, x2, y2))]
    f.write_text("\n".join(rows) + "\n")
    _, _, err = run(["orient", str(f), "--bx", "90", "--format", "json"], capsys)
    assert "roorient: warning: pair 'pair': the image coordinates do not look reduced" in err


def test_cli_names_the_degenerate_layout(tmp_path, capsys):
    t = np.linspace(0.0, 90.0, 9)
    x1, y1, x2, y2 = _images_of(t, 1.5 * t - 60.0, -150.0 + 0.1 * t)
    f = tmp_path / "line.csv"
    rows = ["# focal: 153", "point,x1,y1,x2,y2"]
    rows += [f"P{i},{a:.4f},{b:.4f},{c:.4f},{d:.4f}"
             for i, (a, b, c, d) in enumerate(zip(x1, y1, x2, y2))]
    f.write_text("\n".join(rows) + "\n")
    code, _, err = run(["orient", str(f), "--format", "json"], capsys)
    assert code == 1 and "all points lie on one line" in err and "Traceback" not in err
