"""The interior orientation's covariance flows on: refined coordinates -> orientation.

Monte Carlo (seeded): noisy fiducial marks and points, the spread of the elements over
their reported std (image part + interior part) is 1 within about 3 Monte Carlo standard
errors; the image part alone is too small (the test fails without the interior part).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import parse_jsonl, run

from roorient.interior.precision import cov_root, interior_factor, refine_jacobian
from roorient.interior.raw import interior_of, refined_observations
from roorient.interior.refine import refine
from roorient.interior.synthetic import FIDUCIALS, raw_pair
from roorient.interior.transform import apply
from roorient.io.images import ImagePair
from roorient.io.marks import PhotoRows
from roorient.relative.iterate import orient_pair

NOISE = 0.5  # px, marks and points alike
PIXEL = 0.021  # mm (the synthetic scan)
CORNERS = ("5", "6", "7", "8")  # four fiducials: a weak interior orientation


def _rows(photo, ids, uv):
    u, v = uv
    return PhotoRows(photo, "sim.csv", tuple(ids), np.asarray(u), np.asarray(v),
                     tuple(range(2, len(u) + 2)), 2)


def _pair(raw, marks, pixels, apriori=False):
    kw = {"sigma_measured": NOISE, "sigma0": 1.0} if apriori else {}
    ios = {p: interior_of(raw.camera, _rows(p, CORNERS, marks[p]), **kw) for p in "LR"}
    photos = [_rows(p, raw.points, pixels[p]) for p in "LR"]
    pair = refined_observations(raw.camera, photos, ios, "m").pair("L", "R",
                                                                  focal=raw.camera.focal)
    if apriori:  # the points' own sigma in mm: the scan's pixel is a scaled rotation
        pair = replace(pair, sigma=np.full(pair.n, NOISE * PIXEL))
    return pair


def test_the_factor_is_the_transform_covariance_carried_by_hand():
    """F Fᵀ of two points of one photo is J_i C_p J_jᵀ, J = ∂refined/∂p, derived here
    independently: central differences of apply + refine on every parameter."""
    raw = raw_pair(seed=2, n=5, noise_px=0.3)
    cam = raw.camera
    io = interior_of(cam, _rows("L", FIDUCIALS, raw.marks["L"]))
    u, v = raw.pixels["L"]
    f = interior_factor(cam, io, u, v)
    assert f is not None and f.shape == (5, 2, 6)
    jac = np.empty((5, 2, 6))
    for k in range(6):
        h = 1e-7 * max(1.0, abs(io.params[k]))
        up, dn = io.params.copy(), io.params.copy()
        up[k] += h
        dn[k] -= h
        ru, rd = refine(cam, *apply("affine", up, u, v)), refine(cam, *apply("affine", dn, u, v))
        jac[:, 0, k] = (ru.x - rd.x) / (2 * h)
        jac[:, 1, k] = (ru.y - rd.y) / (2 * h)
    want = np.einsum("iak,kl,jbl->iajb", jac, io.cov, jac)
    got = np.einsum("iak,jbk->iajb", f, f)
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-8 * np.abs(want).max())
    # the points of one photo are correlated through the one transform
    corr = got[0, 0, 1, 0] / np.sqrt(got[0, 0, 0, 0] * got[1, 0, 1, 0])
    assert abs(corr) > 0.1


def test_cov_root_and_refine_jacobian():
    c = np.array([[4e-14, 1e-10], [1e-10, 9.0]])
    c[0, 1] = c[1, 0] = 0.5 * np.sqrt(c[0, 0] * c[1, 1])
    root = cov_root(c)
    np.testing.assert_allclose(root @ root.T, c, rtol=1e-12)
    cam = raw_pair().camera
    j = refine_jacobian(cam, np.array([50.0]), np.array([-30.0]))
    assert np.all(np.abs(j[0] - np.eye(2)) < 1e-3) and np.any(j[0] != np.eye(2))


@pytest.mark.parametrize("criterion, rtol", [("parallax", 1e-4), ("coplanarity", 5e-3),
                                             ("collinearity", 5e-3)])
def test_the_sensitivity_reproduces_the_criterions_own_covariance(criterion, rtol):
    """Feed the points' own measurement noise as the extra covariance: the propagated
    part must equal the criterion's own sigma0² Q (independent ways to the same number)."""
    raw = raw_pair(seed=1, n=8)
    rng = np.random.default_rng(1)
    s = 0.01
    (x1, y1), (x2, y2) = raw.refined["L"], raw.refined["R"]
    x1, y1, x2, y2 = (a + rng.normal(0, s, a.shape) for a in (x1, y1, x2, y2))
    n = len(x1)
    f = np.zeros((n, 4, 4 * n))
    for i in range(n):
        f[i, :, 4 * i:4 * i + 4] = s * np.eye(4)
    pair = ImagePair("p", None, raw.points, x1, y1, x2, y2, sigma=np.full(n, s),
                     focal=raw.camera.focal, cov_factor=f)
    res = orient_pair(pair, bx=raw.bx, sigma0=1.0, criterion=criterion)
    np.testing.assert_allclose(res.std_interior, res.std_image, rtol=rtol)
    np.testing.assert_allclose(res.std, np.sqrt(2) * res.std_image, rtol=rtol)


def test_monte_carlo_spread_over_the_reported_std_is_one():
    r = 250
    raw = raw_pair(seed=1, n=30)
    at = [list(FIDUCIALS).index(f) for f in CORNERS]
    marks0 = {p: (raw.marks[p][0][at], raw.marks[p][1][at]) for p in "LR"}
    pred = orient_pair(_pair(raw, marks0, raw.pixels, apriori=True), bx=raw.bx, sigma0=1.0)
    assert pred.std_interior is not None and pred.std_image is not None
    rng = np.random.default_rng(20261218)
    est = np.empty((r, 5))
    for k in range(r):
        def noisy(uv):
            return tuple(a + rng.normal(0.0, NOISE, a.shape) for a in uv)
        res = orient_pair(_pair(raw, {p: noisy(marks0[p]) for p in "LR"},
                                {p: noisy(raw.pixels[p]) for p in "LR"}),
                          bx=raw.bx, std=False, start=raw.truth, tol=1e-9)
        assert res.converged
        est[k] = res.totals
    spread = est.std(axis=0, ddof=1)
    se = 1.0 / np.sqrt(2 * (r - 1))
    ratio = spread / pred.std
    print("spread / std", ratio, "spread / std_image", spread / pred.std_image)
    assert np.all(np.abs(ratio - 1.0) < 3 * se), ratio
    # the image part alone is too small for bz and kappa: what the test catches
    assert np.max(spread / pred.std_image) > 1.0 + 3 * se, spread / pred.std_image


def test_the_orient_record_splits_every_std(tmp_path, capsys):
    raw = raw_pair(seed=4, n=12, noise_px=0.3)
    marks = ["photo,fiducial,x,y"] + [
        f"{p},{f},{float(u)!r},{float(v)!r}" for p in "LR"
        for f, u, v in zip(FIDUCIALS, raw.marks[p][0], raw.marks[p][1])]
    obs = ["photo,point,x,y"] + [
        f"{p},{q},{float(u)!r},{float(v)!r}" for p in "LR"
        for q, u, v in zip(raw.points, raw.pixels[p][0], raw.pixels[p][1])]
    cam = raw.camera
    (tmp_path / "m.csv").write_text("\n".join(marks) + "\n")
    (tmp_path / "o.csv").write_text("\n".join(obs) + "\n")
    (tmp_path / "c.yaml").write_text(
        f"focal: {cam.focal}\nprincipal_point: [{cam.principal_point[0]}, "
        f"{cam.principal_point[1]}]\nfiducials:\n" + "".join(
            f'  "{k}": [{x}, {y}]\n' for k, (x, y) in FIDUCIALS.items()))
    code, out, err = run(["orient", str(tmp_path / "o.csv"), "--camera",
                          str(tmp_path / "c.yaml"), "--marks", str(tmp_path / "m.csv"),
                          "--bx", str(raw.bx), "--format", "jsonl"], capsys)
    assert code == 0, err
    rec = parse_jsonl(out)[0]
    assert rec["precision"]["interior"] is True
    for name, e in rec["elements"].items():
        assert e["std_interior"] > 0, name
        assert e["std"] == pytest.approx(np.hypot(e["std_image"], e["std_interior"]),
                                         rel=1e-9)
    for row in rec["points"]:
        assert row["sX_interior"] <= row["sX"]
    # a pair file has no interior orientation: std = std_image, std_interior null
    lines = ["point,x1,y1,x2,y2"]
    for i, q in enumerate(raw.points):
        lines.append(",".join([q] + [repr(float(raw.refined[p][a][i] + 0.003 * ((i + a) % 3 - 1)))
                                     for p in "LR" for a in (0, 1)]))
    (tmp_path / "pair.csv").write_text("\n".join(lines) + "\n")
    code, out, err = run(["orient", str(tmp_path / "pair.csv"), "--focal", str(cam.focal),
                          "--format", "jsonl"], capsys)
    rec = parse_jsonl(out)[0]
    assert rec["precision"]["interior"] is False
    for e in rec["elements"].values():
        assert e["std_interior"] is None and e["std"] == e["std_image"]


def test_the_strip_takes_the_interior_part_as_orient_does(capsys):
    """A two-photo strip from the raw samples: its model's interior part is orient's (the
    strip weights each y-parallax by 1/sigma_pY², orient by 1: close, not equal; by, bz
    and kappa, where the interior part matters, within 2 %)."""
    args = ["samples/raw/obs.csv", "--camera", "samples/raw/camera.yaml", "--marks",
            "samples/raw/marks.csv", "--bx", "92", "--format", "json"]
    code, out, err = run(["strip", *args], capsys)
    assert code == 0, err
    import json

    strip = json.loads(out)
    assert strip["precision"]["interior"] is True
    code, out, err = run(["orient", *args], capsys)
    assert code == 0, err
    pair = json.loads(out)["elements"]
    model = strip["models"][0]["elements"]
    for name, rel in (("by", 0.02), ("bz", 0.02), ("kappa", 0.02), ("omega", 0.1),
                      ("phi", 0.1)):
        assert model[name]["std_interior"] == pytest.approx(pair[name]["std_interior"],
                                                            rel=rel), name
    # without marks there is no interior part
    code, out, err = run(["strip", "samples/strips/strip6.csv", "--format", "json"], capsys)
    rec = json.loads(out)
    assert rec["precision"]["interior"] is False
    assert all("std_interior" not in e for e in rec["models"][0]["elements"].values())


def test_snooping_takes_the_interior_part_of_the_accepted_points():
    raw = raw_pair(seed=5, n=14, noise_px=0.3)
    u, v = raw.pixels["R"]
    v = v.copy()
    v[3] += 40.0  # a mismatch of 40 px in y (0.8 mm of y-parallax)
    at = [list(FIDUCIALS).index(f) for f in CORNERS]
    marks = {p: (raw.marks[p][0][at], raw.marks[p][1][at]) for p in "LR"}
    pair = _pair(raw, marks, {"L": raw.pixels["L"], "R": (u, v)})
    res = orient_pair(pair, bx=raw.bx, snoop=True)
    assert res.accepted is not None and not res.accepted[3] and res.accepted.sum() == 13
    keep = np.flatnonzero(res.accepted)
    alone = orient_pair(replace(pair, points=tuple(pair.points[i] for i in keep),
                                x1=pair.x1[keep], y1=pair.y1[keep], x2=pair.x2[keep],
                                y2=pair.y2[keep], lines=(), cov_factor=pair.cov_factor[keep]),
                        bx=raw.bx)
    np.testing.assert_allclose(res.std_interior, alone.std_interior, rtol=1e-6)
    assert res.point_std_interior is not None and res.point_std_interior.shape == (14, 3)
