"""Issue 25: independent relative orientation from image coordinates: the exact
conversion between the dependent and independent totals, eq. (1i) iterated in the
independent model system, and orient --elements independent."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
from conftest import SAMPLES, printed, run

from roorient.io.images import ImagePair, read_image_pair
from roorient.relative.independent import (
    dependent_totals,
    independent_totals,
    model_turn,
    orient_parallax_independent,
)
from roorient.relative.iterate import orient_pair
from roorient.relative.rays import check_pair, intersect, intersect_rays
from roorient.relative.result import record_schema
from roorient.rotation import rotation_matrix

#: Lichti's Calgary example as printed (/work/shared/reference/README.md, section 1)
PRINTED = {"by": "5.0455", "bz": "2.1725", "omega": "0.4392", "phi": "1.5080",
           "kappa": "3.1575"}
FOCAL = 152.0
B = 90.0
#: an independent orientation (kappa1, phi1, kappa2, phi2, omega2), radians
TRUTH = np.radians([-1.6, -1.1, 1.5, -2.7, 1.9])


def _calgary(criterion):
    pair = read_image_pair(SAMPLES / "orient_pair_calgary.csv")
    return pair, orient_pair(pair, bx=92.0, criterion=criterion)


def _independent_pair(truth=TRUTH, b=B, noise=0.0, seed=1):
    """Image coordinates of a grid of model points seen from the independent orientation
    (b; truth): u ~ M (P - C), scaled to z = -c (no conversion used)."""
    rng = np.random.default_rng(seed)
    gx, gy = np.meshgrid(np.linspace(-5, b + 5, 4), np.linspace(-80, 80, 4))
    pts = np.column_stack([gx.ravel(), gy.ravel(),
                           -152.0 + rng.uniform(-10, 10, gx.size)])
    m1 = rotation_matrix(0.0, truth[1], truth[0])
    m2 = rotation_matrix(truth[4], truth[3], truth[2])
    v1 = pts @ m1.T
    v2 = (pts - np.array([b, 0.0, 0.0])) @ m2.T
    xy = [-FOCAL * v1[:, 0] / v1[:, 2], -FOCAL * v1[:, 1] / v1[:, 2],
          -FOCAL * v2[:, 0] / v2[:, 2], -FOCAL * v2[:, 1] / v2[:, 2]]
    xy = [a + rng.normal(0, noise, a.shape) for a in xy]
    return ImagePair(name="ind", source=None, points=tuple(str(i) for i in range(len(pts))),
                     x1=xy[0], y1=xy[1], x2=xy[2], y2=xy[3], sigma=None, focal=FOCAL)


def test_calgary_printed_orientation_converts_and_back_to_its_digits():
    deg = np.pi / 180
    print_ = np.array([5.0455, 2.1725, 0.4392 * deg, 1.5080 * deg, 3.1575 * deg])
    b, ind = independent_totals(92.0, print_)
    assert b == pytest.approx(np.linalg.norm([92.0, 5.0455, 2.1725]), rel=1e-12)
    back = dependent_totals(b, ind, 92.0)
    np.testing.assert_allclose(back, print_, rtol=1e-12, atol=1e-14)
    # the fitted orientation too: converted and back it prints the published digits
    _, res = _calgary("coplanarity")
    b, ind = independent_totals(res.bx, res.totals)
    back = dependent_totals(b, ind, res.bx)
    got = dict(zip(("by", "bz", "omega", "phi", "kappa"),
                   back * np.array([1, 1, 1 / deg, 1 / deg, 1 / deg])))
    assert all(printed(v, PRINTED[k]) for k, v in got.items()), got


def test_the_conversion_is_a_turn_of_the_model():
    """The independent rays are the dependent ones turned by G: the same model, turned
    (to rounding), the same intersection and the same y-parallax gap length."""
    for criterion in ("coplanarity", "collinearity", "parallax"):
        pair, res = _calgary(criterion)
        p = check_pair(pair, None, 92.0)
        dep = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, res.totals)
        b, ind = independent_totals(res.bx, res.totals)
        g = model_turn(res.bx, res.totals)
        m1 = rotation_matrix(0.0, ind[1], ind[0])
        m2 = rotation_matrix(ind[4], ind[3], ind[2])
        u1 = np.column_stack([p.x1, p.y1, np.full_like(p.x1, -p.c)])
        u2 = np.column_stack([p.x2, p.y2, np.full_like(p.x2, -p.c)])
        np.testing.assert_allclose(u1 @ m1, (g @ u1.T).T, atol=1e-12)
        ui = intersect_rays(u1 @ m1, u2 @ m2, b, 0.0, 0.0)
        turned = (g @ np.column_stack([dep.X, dep.Y, dep.Z]).T).T
        # the intersections differ only by the (tiny) parallax gap's direction
        gap = np.max(np.abs(dep.pY))
        np.testing.assert_allclose(np.column_stack([ui.X, ui.Y, ui.Z]), turned,
                                   atol=2 * gap + 1e-9)


@pytest.mark.parametrize("criterion", ["parallax", "coplanarity", "collinearity"])
def test_noise_free_independent_pair_comes_back_to_1e_10(criterion):
    pair = _independent_pair()
    res = orient_pair(pair, bx=B, criterion=criterion)
    assert res.converged
    _, ind = independent_totals(res.bx, res.totals)  # the scale is the dependent bx's
    np.testing.assert_allclose(ind, TRUTH, rtol=0, atol=1e-10)
    fit = orient_parallax_independent(check_pair(pair, None, B), np.zeros(5))
    assert fit.converged and fit.b == B
    np.testing.assert_allclose(fit.totals, TRUTH, rtol=0, atol=1e-10)


def test_eq_1i_iteration_converges_to_one_solution_from_any_start():
    pair = read_image_pair(SAMPLES / "orient_pair.csv")
    p = check_pair(pair, None, None)
    dep = orient_pair(pair)
    a = orient_parallax_independent(p, dep.totals)
    z = orient_parallax_independent(p, np.zeros(5))
    assert a.converged and z.converged
    np.testing.assert_allclose(a.totals, z.totals, atol=1e-12)
    assert np.max(np.abs(a.adjustment.x)) < 1e-9  # the model is free of parallax in (1i)
    # the same points, the same estimator as the dependent one up to the frame of p_y:
    # the m0 of the two parallax criteria agree to 1e-3 here, and each element to a
    # fraction of its std
    assert a.adjustment.m0 == pytest.approx(dep.m0, rel=1e-3)
    _, conv = independent_totals(dep.bx, dep.totals)
    std = np.sqrt(np.diag(a.cov_cofactor)) * a.adjustment.sigma0
    assert np.all(np.abs(a.totals - conv) < 0.1 * std)


def test_orient_cli_elements_independent(capsys):
    schema = record_schema()
    for criterion in ("coplanarity", "collinearity", "parallax"):
        code, out, err = run(["orient", str(SAMPLES / "orient_pair_calgary.csv"), "--bx", "92",
                              "--criterion", criterion, "--elements", "independent",
                              "--angle-unit", "deg", "--format", "json"], capsys)
        assert code == 0, err
        rec = json.loads(out)
        jsonschema.validate(rec, schema)
        ind = rec["independent"]
        assert list(ind["elements"]) == ["kappa1", "phi1", "kappa2", "phi2", "omega2"]
        assert ind["b"] == pytest.approx(np.linalg.norm([92.0, rec["elements"]["by"]["value"],
                                                         rec["elements"]["bz"]["value"]]),
                                         rel=1e-12)
        if criterion != "parallax":
            assert ind["m0"] == pytest.approx(rec["m0"], rel=1e-9)
        else:
            assert "from_dependent" in ind and ind["converged"]
        deg = np.pi / 180
        e = rec["elements"]
        dep = np.array([e["by"]["value"], e["bz"]["value"], e["omega"]["value"] * deg,
                        e["phi"]["value"] * deg, e["kappa"]["value"] * deg])
        conv = ind.get("from_dependent") or ind["elements"]
        got = np.array([conv[n]["value"] for n in ind["elements"]]) * deg
        np.testing.assert_allclose(got, independent_totals(92.0, dep)[1], rtol=1e-9,
                                   atol=1e-13)
        assert all(v["std"] > 0 for v in ind["elements"].values())
    code, out, err = run(["orient", str(SAMPLES / "orient_pair_calgary.csv"), "--bx", "92",
                          "--elements", "independent", "--format", "table"], capsys)
    assert code == 0 and "independent: base fixed" in out and "ω″" in out
    code, out, err = run(["orient", str(SAMPLES / "orient_pair_calgary.csv"),
                          "--format", "json"], capsys)
    assert "independent" not in json.loads(out)
