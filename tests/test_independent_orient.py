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
    assert fit.converged  # b = |B| at the dependent bx: the model's scale is a choice
    assert fit.b == pytest.approx(independent_totals(res.bx, res.totals)[0], rel=1e-10)
    np.testing.assert_allclose(fit.totals, TRUTH, rtol=0, atol=1e-10)


@pytest.mark.parametrize("name,bx", [("orient_pair_calgary.csv", 92.0),
                                     ("orient_pair.csv", None),
                                     ("orient_pair_mismatch.csv", None)])
def test_parallax_criterion_same_m0_and_model_in_both_element_sets(name, bx):
    """Issue 25: the dependent and independent solutions give the same m0 to 1e-9 and
    the same model.  The y-parallaxes are measured in one frame for both (the dependent
    model system); eq. (1i) iterated from zero in the independent elements reaches the
    dependent solution, converted exactly (docs/conventions.md)."""
    from roorient.relative.independent import independent_jacobian

    pair = read_image_pair(SAMPLES / name)
    p = check_pair(pair, None, bx)
    dep = orient_pair(pair, bx=bx)
    fit = orient_parallax_independent(p, np.zeros(5))
    again = orient_parallax_independent(p, dep.totals)
    assert fit.converged and again.converged and fit.iterations > 2
    assert fit.adjustment.m0 == pytest.approx(dep.m0, rel=1e-9)
    assert np.max(np.abs(fit.adjustment.x)) < 1e-9  # free of parallax in (1i)
    b, conv = independent_totals(dep.bx, dep.totals)
    assert fit.b == pytest.approx(b, rel=1e-12)
    np.testing.assert_allclose(fit.totals, conv, rtol=0, atol=1e-9)
    np.testing.assert_allclose(again.totals, fit.totals, rtol=0, atol=1e-9)
    # the same model: the dependent points turned into the independent system
    turned = np.column_stack([dep.X, dep.Y, dep.Z]) @ model_turn(dep.bx, dep.totals).T
    np.testing.assert_allclose(fit.X, turned, rtol=0, atol=1e-9 * np.abs(turned).max())
    # the same residuals (the same parallaxes, one frame), and the same precision: the
    # (1i) cofactor's K against the dependent K taken through the conversion
    np.testing.assert_allclose(fit.adjustment.v, dep.adjustment.v, rtol=1e-7,
                               atol=1e-9 * np.abs(dep.adjustment.v).max())
    jac = independent_jacobian(dep.bx, dep.totals)
    std_dep = np.sqrt(np.diag(jac @ dep.cov_cofactor @ jac.T))
    np.testing.assert_allclose(np.sqrt(np.diag(fit.cov_cofactor)), std_dep, rtol=1e-5)


def test_the_base_frame_parallaxes_are_another_function():
    """Why one frame: measured along the independent system's own Y (normal to the
    base), the y-parallaxes of the common solution are not free of (1i) corrections:
    that frame's least squares has another minimum (docs/conventions.md)."""
    from roorient.adjustment.options import AdjustOptions
    from roorient.adjustment.stream import adjust
    from roorient.io.parallax import ParsedModel

    pair = read_image_pair(SAMPLES / "orient_pair_calgary.csv")
    p = check_pair(pair, None, 92.0)
    fit = orient_parallax_independent(p, np.zeros(5), std=False)
    t = fit.totals
    u1 = np.column_stack([p.x1, p.y1, np.full_like(p.x1, -p.c)])
    u2 = np.column_stack([p.x2, p.y2, np.full_like(p.x2, -p.c)])
    m1, m2 = rotation_matrix(0.0, t[1], t[0]), rotation_matrix(t[4], t[3], t[2])
    ui = intersect_rays(u1 @ m1, u2 @ m2, fit.b, 0.0, 0.0)
    model = ParsedModel(name="base", source=None, points=p.points, x=ui.X, y=-ui.Y, z=-ui.Z,
                        py=-ui.pY, base=fit.b)
    base = adjust(model, options=AdjustOptions(elements="independent"))
    std = np.sqrt(np.diag(base.Q)) * base.sigma0
    assert np.max(np.abs(base.x)) > 1e-6  # ~1e-2 of a std: far above the tolerance 1e-10
    assert np.max(np.abs(base.x) / std) < 0.1
    assert base.m0 != pytest.approx(fit.adjustment.m0, rel=1e-4)


def test_monte_carlo_std_of_the_independent_parallax_solution():
    """Seeded Monte Carlo: the spread of orient's independent elements (parallax criterion)
    over R noisy pairs is their std (ratio within 3 MC standard errors of 1)."""
    r_runs, sigma = 300, 0.004
    clean = _independent_pair(seed=7)
    from dataclasses import replace

    def checked(pair):
        return check_pair(replace(pair, sigma=np.full(len(pair.x1), sigma)), None, B)

    pred = orient_parallax_independent(checked(clean), np.zeros(5), sigma0=1.0)
    std = np.sqrt(np.diag(pred.cov_cofactor))  # sigma0 = 1: the cofactor is the cov
    rng = np.random.default_rng(2512)
    est = np.empty((r_runs, 5))
    for i in range(r_runs):
        noisy = replace(clean, **{k: getattr(clean, k) + rng.normal(0, sigma, len(clean.x1))
                                  for k in ("x1", "y1", "x2", "y2")})
        fit = orient_parallax_independent(checked(noisy), np.zeros(5), tol=1e-9, std=False)
        assert fit.converged
        est[i] = fit.totals
    ratio = est.std(axis=0, ddof=1) / std
    se = 1 / np.sqrt(2 * (r_runs - 1))
    assert np.all(np.abs(ratio - 1) < 3 * se), ratio
    bias = (est.mean(axis=0) - TRUTH) / std
    assert np.all(np.abs(bias) < 3 / np.sqrt(r_runs)), bias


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
        assert ind["m0"] == pytest.approx(rec["m0"], rel=1e-9)  # every criterion
        if criterion == "parallax":
            assert "from_dependent" in ind and ind["converged"] and ind["start"] == "zero"
            adj = ind["adjustment"]
            assert adj["element_set"] == "independent"
            assert list(adj["elements"]) == ["dkappa1", "dphi1", "dkappa2", "dphi2",
                                             "domega2"]
            assert adj["m0"] == pytest.approx(rec["adjustment"]["m0"], rel=1e-9)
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
    assert code == 0 and "independent totals: base fixed" in out and "ω″" in out
    code, out, err = run(["orient", str(SAMPLES / "orient_pair_calgary.csv"),
                          "--format", "json"], capsys)
    assert "independent" not in json.loads(out)


def _independent_frame(p, res):
    """The rays u1, u2, the independent orientation (b; M1, M2) and G of ``res``."""
    b, ind = independent_totals(res.bx, res.totals)
    u1 = np.column_stack([p.x1, p.y1, np.full_like(p.x1, -p.c)])
    u2 = np.column_stack([p.x2, p.y2, np.full_like(p.x2, -p.c)])
    return (u1, u2, b, rotation_matrix(0.0, ind[1], ind[0]),
            rotation_matrix(ind[4], ind[3], ind[2]), model_turn(res.bx, res.totals))


def test_coplanarity_m0_recomputed_in_the_independent_system():
    """The coplanarity condition det[B; r1; r2] evaluated in the independent system (B =
    (b, 0, 0), both images turned) is the dependent one point by point, so its m0 (raw,
    the Calgary print's estimator) recomputed there is the dependent m0 to 1e-9."""
    pair, res = _calgary("coplanarity")
    p = check_pair(pair, None, 92.0)
    u1, u2, b, m1, m2, _ = _independent_frame(p, res)
    t = res.totals
    f_dep = np.cross(u1, u2 @ rotation_matrix(t[2], t[3], t[4])) @ np.array([92.0, t[0], t[1]])
    f_ind = np.cross(u1 @ m1, u2 @ m2) @ np.array([b, 0.0, 0.0])
    np.testing.assert_allclose(f_ind, f_dep, rtol=1e-10, atol=0)
    m0 = np.sqrt(np.sum(f_ind ** 2) / (len(f_ind) - 5))
    assert m0 == pytest.approx(res.m0, rel=1e-9)


def test_collinearity_m0_recomputed_in_the_independent_system():
    """The image residuals of the collinearity fit, recomputed by projecting the turned
    model points G P through the independent orientation, give the dependent m0."""
    pair, res = _calgary("collinearity")
    p = check_pair(pair, None, 92.0)
    _, _, b, m1, m2, g = _independent_frame(p, res)
    pts = np.column_stack([res.X, res.Y, res.Z]) @ g.T
    v1 = pts @ m1.T
    v2 = (pts - np.array([b, 0.0, 0.0])) @ m2.T
    img = np.column_stack([-p.c * v1[:, 0] / v1[:, 2], -p.c * v1[:, 1] / v1[:, 2],
                           -p.c * v2[:, 0] / v2[:, 2], -p.c * v2[:, 1] / v2[:, 2]])
    v = img - np.column_stack([p.x1, p.y1, p.x2, p.y2])
    m0 = np.sqrt(np.sum(v ** 2) / (len(p.x1) - 5))  # 4N observations, 5 + 3N unknowns
    assert m0 == pytest.approx(res.m0, rel=1e-9)


def test_robust_orient_independent_same_m0(capsys):
    """--robust: eq. (1i) on the accepted points gives the robust solution's m0."""
    code, out, err = run(["orient", str(SAMPLES / "orient_pair_mismatch.csv"), "--robust",
                          "huber", "--elements", "independent", "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert len(rec["rejected"]) >= 1 and rec["independent"]["converged"]
    assert rec["independent"]["m0"] == pytest.approx(rec["m0"], rel=1e-9)
    assert rec["independent"]["adjustment"]["n"] == rec["n_accepted"]
