"""roorient.relative.iterate: exact recovery, the coplanarity cross-check, invariances, failures."""

from __future__ import annotations

import numpy as np
import pytest
from _orient_data import BX, FOCAL, images, layout, totals

from roorient.errors import InputError, ModelError
from roorient.io.images import ImagePair
from roorient.relative.coplanarity import solve_coplanarity
from roorient.relative.iterate import intersect, orient, orient_pair, project_pair
from roorient.rotation import (
    angles_from_matrix,
    rotation_derivatives,
    rotation_matrix,
    small_rotation,
)

CASES = [
    totals(4.0, -3.0, 3.0, -4.0, 5.0),
    totals(-6.0, 5.0, -5.0, 3.0, -6.0),
    totals(8.0, 7.0, 4.0, 5.0, 2.0),
    totals(-3.0, -8.0, -2.0, -6.0, 8.0),
]
SCALE = np.array([BX, BX, 1.0, 1.0, 1.0])  # lengths relative to bx, angles in rad


# ---------------------------------------------------------------- the convention

def test_rotation_matrix_is_wolf_dewitt_elementwise():
    # Wolf & Dewitt, Elements of Photogrammetry, eq. (C-33), written out here
    w, p, k = 0.3, -0.2, 0.5
    sw, cw, sp, cp, sk, ck = np.sin(w), np.cos(w), np.sin(p), np.cos(p), np.sin(k), np.cos(k)
    expected = np.array([
        [cp * ck, sw * sp * ck + cw * sk, -cw * sp * ck + sw * sk],
        [-cp * sk, -sw * sp * sk + cw * ck, cw * sp * sk + sw * ck],
        [sp, -sw * cp, cw * cp],
    ])
    assert np.allclose(rotation_matrix(w, p, k), expected, atol=1e-15)


def test_angles_round_trip_and_derivatives():
    rng = np.random.default_rng(5)
    for _ in range(20):
        a = rng.uniform(-1.2, 1.2, 3)
        assert np.allclose(angles_from_matrix(rotation_matrix(*a)), a, atol=1e-12)
        h = 1e-6
        for j, dm in enumerate(rotation_derivatives(*a)):
            up, dn = a.copy(), a.copy()
            up[j] += h
            dn[j] -= h
            fd = (rotation_matrix(*up) - rotation_matrix(*dn)) / (2 * h)
            assert np.allclose(dm, fd, atol=1e-9)


def test_small_rotation_is_active_right_handed():
    r = small_rotation(np.array([0.0, 0.0, np.pi / 2]))
    assert np.allclose(r @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    t = np.array([0.1, -0.2, 0.3])
    assert np.allclose(small_rotation(t) @ small_rotation(-t), np.eye(3), atol=1e-15)


def test_image_plane_at_minus_c_and_omega_turns_the_bundle_about_x():
    # a point straight below the left camera images at the principal point ...
    x1, y1, x2, y2 = project_pair([0.0], [0.0], [-FOCAL], focal=FOCAL, bx=BX,
                                  totals=np.zeros(5))
    assert abs(x1[0]) < 1e-12 and abs(y1[0]) < 1e-12
    # ... and in the right image at x = -bx (the image is a positive, z = -c)
    assert np.isclose(x2[0], -BX) and abs(y2[0]) < 1e-12
    # omega > 0 tilts the right camera's view towards +Y: the nadir point then
    # appears at negative y (u ~ M (P - C))
    _, _, _, y2w = project_pair([BX], [0.0], [-FOCAL], focal=FOCAL, bx=BX,
                                totals=totals(0, 0, 1.0, 0, 0))
    assert y2w[0] < 0


# ---------------------------------------------------------------- exact data

@pytest.mark.parametrize("truth", CASES)
def test_exact_pairs_recover_the_truth(truth):
    x1, y1, x2, y2 = images(truth, seed=3)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert res.converged and res.status == "ok"
    assert np.all(np.abs(res.totals - truth) / SCALE < 1e-8), res.totals - truth
    # the model is free of parallax and the intersected points are the true ones
    assert np.max(np.abs(res.py)) < 1e-8
    X, Y, Z = layout(3)
    assert np.allclose(np.column_stack([res.X, res.Y, res.Z]), np.column_stack([X, Y, Z]),
                       atol=1e-7)
    # the corrections fall steadily
    corr = [h["max_correction"] for h in res.history]
    assert corr[-1] < res.tolerance
    assert all(b < a for a, b in zip(corr[:-1], corr[1:]))


@pytest.mark.parametrize("truth", CASES)
def test_coplanarity_agrees_on_exact_data(truth):
    x1, y1, x2, y2 = images(truth, seed=4)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    cop = solve_coplanarity(x1, y1, x2, y2, focal=FOCAL, bx=BX)
    assert cop.converged
    assert np.all(np.abs(res.totals - cop.totals) / SCALE < 1e-8)


def test_intersection_parallax_is_the_scaled_coplanarity_determinant():
    truth = CASES[0]
    x1, y1, x2, y2 = images(truth, seed=2)
    theta = truth + np.array([0.3, -0.2, 0.01, -0.02, 0.015])
    inter = intersect(x1, y1, x2, y2, FOCAL, BX, theta)
    r1 = np.column_stack([x1, y1, np.full_like(x1, -FOCAL)])
    r2 = np.column_stack([x2, y2, np.full_like(x2, -FOCAL)]) @ rotation_matrix(*theta[2:])
    cross = np.cross(r1, r2)
    det = cross @ np.array([BX, theta[0], theta[1]])
    assert np.allclose(inter.pY, det / cross[:, 1], rtol=1e-10, atol=1e-12)


def test_default_bx_is_the_mean_x_parallax_and_only_scales_the_base():
    truth = CASES[1]
    x1, y1, x2, y2 = images(truth, seed=6)
    res = orient(x1, y1, x2, y2, focal=FOCAL)
    assert np.isclose(res.bx, np.mean(x1 - x2))
    s = res.bx / BX
    assert np.allclose(res.totals[:2], truth[:2] * s, atol=1e-8 * BX)
    assert np.allclose(res.totals[2:], truth[2:], atol=1e-10)


# ---------------------------------------------------------------- noisy data

def _noisy(truth, sigma, seed):
    rng = np.random.default_rng(seed)
    return [c + rng.normal(0.0, sigma, c.shape) for c in images(truth, seed=7, n=20)]


@pytest.mark.parametrize("weights", ["unit", "sigma"])
def test_noisy_pair_within_std_and_agrees_with_coplanarity(weights):
    truth = CASES[0]
    sigma = 0.005
    x1, y1, x2, y2 = _noisy(truth, sigma, 11)
    s = sigma if weights == "sigma" else None
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX, sigma=s)
    cop = solve_coplanarity(x1, y1, x2, y2, focal=FOCAL, bx=BX, sigma=s)
    assert res.converged and res.std is not None and cop.std is not None
    z = (res.totals - truth) / res.std
    assert np.all(np.abs(z) < 3.5), z
    # the two estimates differ only at second order: far below the std
    assert np.all(np.abs(res.totals - cop.totals) < 0.1 * res.std)
    # and the two independent std computations agree
    assert np.allclose(res.std, cop.std, rtol=0.01)
    assert np.isclose(res.m0, cop.m0, rtol=1e-3)


def test_point_order_does_not_matter():
    truth = CASES[2]
    x1, y1, x2, y2 = _noisy(truth, 0.004, 3)
    names = [f"p{i}" for i in range(len(x1))]
    a = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX, points=names, sigma=0.004)
    perm = np.random.default_rng(0).permutation(len(x1))
    b = orient(x1[perm], y1[perm], x2[perm], y2[perm], focal=FOCAL, bx=BX,
               points=[names[i] for i in perm], sigma=0.004)
    assert np.allclose(a.totals, b.totals, rtol=0, atol=1e-11)
    assert np.allclose(a.std, b.std, rtol=1e-8)
    back = {p: v for p, v in zip(b.points, b.py)}
    assert np.allclose(a.py, [back[p] for p in a.points], atol=1e-12)


def test_a_priori_sigma0_scales_the_std():
    x1, y1, x2, y2 = _noisy(CASES[0], 0.005, 8)
    a = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX, sigma=0.005)
    b = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX, sigma=0.005, sigma0=1.0)
    assert np.allclose(a.std / a.m0, b.std, rtol=1e-9)


# ---------------------------------------------------------------- failures

def _pair(x1, y1, x2, y2, **kw):
    n = len(x1)
    return ImagePair(name="t", source="t.csv", points=tuple(str(i) for i in range(n)),
                     x1=np.asarray(x1), y1=np.asarray(y1), x2=np.asarray(x2),
                     y2=np.asarray(y2), lines=tuple(range(2, n + 2)), **kw)


def test_too_few_points():
    x1, y1, x2, y2 = images(CASES[0], n=4)
    with pytest.raises(ModelError, match="has 4 points; expected at least 5"):
        orient(x1, y1, x2, y2, focal=FOCAL)


def test_no_focal_is_an_input_error():
    x1, y1, x2, y2 = images(CASES[0])
    with pytest.raises(InputError, match="no focal length"):
        orient_pair(_pair(x1, y1, x2, y2))


def test_swapped_images_give_a_clear_error():
    x1, y1, x2, y2 = images(CASES[0])
    with pytest.raises(ModelError, match="expected a positive base"):
        orient(x2, y2, x1, y1, focal=FOCAL)


def test_point_behind_the_camera_names_the_point_and_line():
    x1, y1, x2, y2 = [c.copy() for c in images(CASES[0])]
    x2[3] = x1[3] + 40.0  # negative x-parallax: the rays meet behind the cameras
    with pytest.raises(ModelError, match="point '3' lies behind a camera") as info:
        orient_pair(_pair(x1, y1, x2, y2, focal=FOCAL))
    assert str(info.value).startswith("t.csv:5: ")


def test_non_convergence_is_a_failure_with_history():
    x1, y1, x2, y2 = images(CASES[2])
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX, max_iter=2)
    assert not res.converged and res.status == "failed"
    assert "did not converge in 2 iterations" in (res.error or "")
    assert len(res.history) == 2 and res.std is None
    rec = res.to_dict()
    assert rec["status"] == "failed" and rec["converged"] is False
    assert len(rec["history"]) == 2 and rec["elements"]["by"]["std"] is None


def test_coincident_points_are_a_geometry_failure():
    x1, y1, x2, y2 = images(CASES[0], n=5)
    rep = [np.repeat(c[:2], 3) for c in (x1, y1, x2, y2)]
    with pytest.raises(ModelError, match="not determined"):
        orient(*rep, focal=FOCAL, bx=BX)


def test_parallax_gradient_matches_finite_differences():
    from roorient.relative.iterate import check_pair, parallax_gradient

    truth = CASES[3]
    x1, y1, x2, y2 = images(truth, seed=9)
    theta = truth + np.array([0.5, -0.3, 0.02, 0.01, -0.03])  # away from parallax-free
    pair = check_pair(ImagePair("g", None, tuple(map(str, range(len(x1)))), x1, y1, x2, y2,
                                focal=FOCAL), bx=BX)
    g = parallax_gradient(pair, theta)
    h = 1e-5
    coords = [x1, y1, x2, y2]
    for k in range(4):
        up = [c.copy() for c in coords]
        dn = [c.copy() for c in coords]
        up[k] += h
        dn[k] -= h
        fd = (intersect(*up, FOCAL, BX, theta).pY - intersect(*dn, FOCAL, BX, theta).pY) / (2 * h)
        assert np.allclose(g[:, k], fd, rtol=1e-6, atol=1e-9)


def test_each_iteration_solves_eq1_with_the_adjust_code(monkeypatch):
    import roorient.relative.parallax_step as mod  # steps 1-2 of every iteration

    calls = []
    real = mod.adjust

    def counting(model, **kw):
        calls.append(kw["options"].centre)
        return real(model, **kw)

    monkeypatch.setattr(mod, "adjust", counting)
    x1, y1, x2, y2 = images(CASES[0], seed=3)
    res = orient(x1, y1, x2, y2, focal=FOCAL, bx=BX, std=False)
    # one solve at the start and one after every correction, about the diagonal centre
    assert len(calls) == res.iterations + 1 and set(calls) == {"diagonal"}
    assert res.adjustment.centre_mode == "diagonal"
