"""The sign relations between the totals and the paper's differential elements.

Each test perturbs the exact (parallax-free) configuration by a small motion of
the right camera and looks at which of the paper's elements (eq. 1, solved by
the adjust code on the intersected model) picks it up, and with which sign.
The relations asserted are the ones stated in roorient/orient.py and in the
README: at the normal case

    db_y = -d by,  db_z = -d bz,  dkappa = -d kappa,  dphi = -d phi,
    domega = -d omega,

where d(...) is the departure of the right camera from the parallax-free
orientation in the Kraus system (X along the base, Z up).
"""

from __future__ import annotations

import numpy as np
import pytest
from _orient_data import BX, FOCAL, totals

from roorient.adjustment.stream import AdjustOptions
from roorient.io.images import ImagePair
from roorient.model import ELEMENTS
from roorient.relative.iterate import check_pair, differential, project_pair
from roorient.rotation import angles_from_matrix, rotation_matrix, small_rotation

EPS = 1e-6


def _grid(relief: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    gx, gy = np.meshgrid([0.0, BX / 2, BX], [-80.0, -40.0, 0.0, 40.0, 80.0], indexing="ij")
    rng = np.random.default_rng(2)
    Z = -FOCAL * (1 + relief * rng.uniform(-1, 1, gx.size))
    return gx.ravel(), gy.ravel(), Z


def _elements(truth: np.ndarray, current: np.ndarray, relief: float = 0.0) -> np.ndarray:
    """Base-centred (db_y, db_z, dkappa, dphi, domega) of ``current`` on images of ``truth``."""
    x1, y1, x2, y2 = project_pair(*_grid(relief), focal=FOCAL, bx=BX, totals=truth)
    pair = check_pair(ImagePair("s", None, tuple(map(str, range(len(x1)))), x1, y1, x2, y2,
                                focal=FOCAL), bx=BX)
    res, _, _ = differential(pair, np.asarray(current, float), AdjustOptions(base=BX))
    return res.base_x


def _rotated(theta: np.ndarray, axis: int, angle: float) -> np.ndarray:
    """theta with the right bundle turned actively (right-handed) about a model axis."""
    t = np.zeros(3)
    t[axis] = angle
    m = rotation_matrix(*theta[2:]) @ small_rotation(t).T  # r' = R r  =>  M' = M R^T
    out = theta.copy()
    out[2:] = angles_from_matrix(m)
    return out


NORMAL = np.zeros(5)
# (name of the total, how to perturb the right camera, the paper element that must
# pick it up, the sign)
MOTIONS = [
    ("by: shift +Y", lambda t: t + np.array([EPS * BX, 0, 0, 0, 0]), "db_y", EPS * BX),
    ("bz: shift +Z (up)", lambda t: t + np.array([0, EPS * BX, 0, 0, 0]), "db_z", EPS * BX),
    ("omega: turn about +X", lambda t: _rotated(t, 0, EPS), "domega", EPS),
    ("phi: turn about +Y", lambda t: _rotated(t, 1, EPS), "dphi", EPS),
    ("kappa: turn about +Z", lambda t: _rotated(t, 2, EPS), "dkappa", EPS),
]


@pytest.mark.parametrize("name,move,element,size", MOTIONS, ids=[m[0] for m in MOTIONS])
def test_normal_case_each_motion_is_picked_up_by_one_element_with_minus_sign(
        name, move, element, size):
    x = _elements(NORMAL, move(NORMAL))
    expected = np.zeros(5)
    expected[ELEMENTS.index(element)] = -size
    scale = np.array([BX, BX, 1, 1, 1]) * EPS
    assert np.all(np.abs(x - expected) < 1e-4 * scale), (x / scale, expected / scale)


def test_normal_case_total_angles_are_the_model_axis_turns():
    # at omega = phi = kappa = 0 a change of the angle itself is the turn about the axis
    for j, element in ((2, "domega"), (3, "dphi"), (4, "dkappa")):
        cur = NORMAL.copy()
        cur[j] += EPS
        x = _elements(NORMAL, cur)
        assert abs(x[ELEMENTS.index(element)] + EPS) < 1e-4 * EPS


@pytest.mark.parametrize("name,move,element,size", MOTIONS, ids=[m[0] for m in MOTIONS])
def test_rotated_case_keeps_the_signs(name, move, element, size):
    # rotations of several degrees, by and bz well away from zero, relief: the paper's
    # coefficients are then approximate, but the same element dominates, same sign
    truth = totals(4.0, -3.0, 3.0, -4.0, 5.0)
    x = _elements(truth, move(truth), relief=0.1)
    k = ELEMENTS.index(element)
    assert x[k] / -size == pytest.approx(1.0, abs=0.1)


def test_operator_convention_py_equals_A_x():
    # the parallaxes of a displaced right camera are reproduced by eq. (1) with the
    # solved elements, and p_y = -(Y_right - Y_left): a right camera shifted +Y gives
    # Y_right - Y_left = +d by, so the paper's p_y is -d by everywhere
    from roorient.relative.iterate import intersect

    x1, y1, x2, y2 = project_pair(*_grid(), focal=FOCAL, bx=BX, totals=NORMAL)
    cur = NORMAL + np.array([1e-4 * BX, 0, 0, 0, 0])
    inter = intersect(x1, y1, x2, y2, FOCAL, BX, cur)
    assert np.allclose(inter.pY, 1e-4 * BX, rtol=1e-8)
