"""The one set of collinearity equations (roorient.collinearity): the convention and
the analytic derivatives against central differences."""

from __future__ import annotations

import numpy as np

from roorient.collinearity import project, rotations
from roorient.rotation import rotation_matrix


def _setup(seed: int = 3):
    rng = np.random.default_rng(seed)
    n = 7
    angles = rng.normal(0.0, 0.05, (n, 3)) + np.array([0.0, 0.0, 0.4])
    centre = rng.normal(0.0, 50.0, (n, 3)) + np.array([0.0, 0.0, 1500.0])
    xyz = rng.normal(0.0, 300.0, (n, 3)) * np.array([1.0, 1.0, 0.1])
    return angles, centre, xyz


def _xy(angles, centre, xyz, c=152.0):
    m, dm = rotations(angles)
    return project(m, dm, centre, xyz, c)


def test_convention_x_is_minus_c_vx_over_vz():
    angles, centre, xyz = _setup()
    pr = _xy(angles, centre, xyz)
    for i in range(len(xyz)):
        v = rotation_matrix(*angles[i]) @ (xyz[i] - centre[i])
        assert np.allclose(pr.xy[i], -152.0 * v[:2] / v[2], rtol=1e-12, atol=0)
        assert pr.depth[i] < 0  # a point below a camera looking down


def test_derivatives_match_central_differences():
    angles, centre, xyz = _setup()
    pr = _xy(angles, centre, xyz)
    for name, base, analytic, h in (("centre", centre, pr.d_centre, 1e-3),
                                    ("angles", angles, pr.d_angles, 1e-7),
                                    ("point", xyz, pr.d_point, 1e-3)):
        for j in range(3):
            plus, minus = base.copy(), base.copy()
            plus[:, j] += h
            minus[:, j] -= h
            args_p = {"centre": (angles, plus, xyz), "angles": (plus, centre, xyz),
                      "point": (angles, centre, plus)}[name]
            args_m = {"centre": (angles, minus, xyz), "angles": (minus, centre, xyz),
                      "point": (angles, centre, minus)}[name]
            num = (_xy(*args_p).xy - _xy(*args_m).xy) / (2 * h)
            assert np.allclose(analytic[:, :, j], num, rtol=1e-6,
                               atol=1e-9 * np.abs(num).max()), (name, j)
    assert np.array_equal(pr.d_photo[:, :, :3], pr.d_centre)
    assert np.array_equal(pr.d_photo[:, :, 3:], pr.d_angles)
