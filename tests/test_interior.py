"""Interior orientation: the Noobeed example to its printed digits, the transforms on
known truth, the statistics (a bad fiducial flagged), and the minimum number of marks."""

from __future__ import annotations

import jsonschema
import numpy as np
import pytest
from conftest import printed

from roorient.errors import ModelError
from roorient.interior.record import record_schema, to_dict
from roorient.interior.snoop import snoop_interior
from roorient.interior.transform import TRANSFORMS, apply, fit_interior, needed

# /work/shared/reference/README.md section 2 (Noobeed "Interior Orientation Report")
NOOBEED = np.array([
    [-110.022, -0.255, 227.500, 2038.500],
    [0.256, -110.021, 2062.500, 205.500],
    [-0.254, 110.024, 2061.500, 3873.500],
    [110.015, 0.258, 3895.500, 2041.500],
])


def _noobeed(**kw):
    x, y, u, v = NOOBEED.T
    return fit_interior(u, v, x, y, transform="affine", fiducials=["1", "2", "3", "4"], **kw)


def test_noobeed_parameters_to_the_printed_digits():
    res = _noobeed()
    a, b, c, d, tx, ty = res.params
    assert printed(a, "0.059988375432533")
    assert printed(b, "-0.000122683929039")
    assert printed(c, "0.000090795180294")
    assert printed(d, "0.059990480540713")
    assert printed(tx, "-123.432")
    assert printed(ty, "-122.551")
    # residuals about ±0.0128 (x) and ±0.0150 (y), antisymmetric with four fiducials
    assert printed(np.abs(res.vx).mean(), "0.0128")
    assert printed(np.abs(res.vy).mean(), "0.0150")
    assert res.vx.sum() == pytest.approx(0, abs=1e-12) and res.redundancy == 2
    assert printed(res.s0, "0.0278")  # unweighted: sqrt(v'v / 2) mm


def test_noobeed_variances_to_the_printed_digits():
    # The printed variances are those of the weighted adjustment with the report's own
    # sigmas (calibrated fiducials 0.003 mm, measurements 0.300 px), each fiducial's
    # (x, y) with the covariance 0.003² I + 0.3² J Jᵀ: with these var(a) != var(c).
    res = _noobeed(sigma_fiducial=0.003, sigma_measured=0.3)
    cov = res.cov
    assert printed(cov[0, 0], "1.15148e-10")
    assert printed(cov[1, 1], "1.15148e-10")
    assert printed(cov[2, 2], "1.15156e-10")
    assert printed(cov[3, 3], "1.15156e-10")
    assert printed(cov[0, 4], "-2.37278428e-07")
    # the same parameters as the unweighted fit (every fiducial has the same covariance)
    np.testing.assert_allclose(res.params, _noobeed().params, rtol=1e-12)
    # unweighted, s0^2 (A'A)^-1 gives var(a) = var(c), not the print
    plain = _noobeed().cov
    assert plain[0, 0] == pytest.approx(plain[2, 2], rel=1e-12)
    assert f"{plain[0, 0]:.5e}" != "1.15148e-10"


def _truth(transform):
    return {"similarity": [0.05, 0.0003, -120.0, -118.0],
            "affine": [0.05, 0.0003, -0.0002, -0.0501, -120.0, 121.0],
            "projective": [0.05, 0.0003, -0.0002, -0.0501, -120.0, 121.0, 2e-7, -1e-7]}[transform]


def _marks(transform, noise=0.0, seed=0, n=8):
    ang = np.arange(n) * 2 * np.pi / n
    u = 2400 + 2200 * np.cos(ang) * np.where(np.arange(n) % 2, 0.9, 1.0)
    v = 2400 + 2200 * np.sin(ang)
    x, y = apply(transform, _truth(transform), u, v)
    rng = np.random.default_rng(seed)
    return u, v, x + rng.normal(0, noise, n), y + rng.normal(0, noise, n)


@pytest.mark.parametrize("transform", list(TRANSFORMS))
def test_each_transform_recovers_known_truth(transform):
    u, v, x, y = _marks(transform)
    res = fit_interior(u, v, x, y, transform=transform)
    np.testing.assert_allclose(res.params, _truth(transform), rtol=1e-9, atol=1e-15)
    assert np.max(np.abs(res.vx)) < 1e-9
    assert res.redundancy == 16 - len(TRANSFORMS[transform])


def test_derived_scales_rotation_and_non_orthogonality():
    s, t = 0.05, np.deg2rad(10.0)
    p = [s * np.cos(t), -s * np.sin(t), s * np.sin(t), s * np.cos(t), 1.0, 2.0]  # a b c d
    u = np.array([0.0, 4000.0, 0.0, 4000.0])
    v = np.array([0.0, 0.0, 4000.0, 4000.0])
    x, y = apply("affine", p, u, v)
    der = fit_interior(u, v, x, y).derived()
    assert der["scale_x"] == pytest.approx(s) and der["scale_y"] == pytest.approx(s)
    assert der["rotation"] == pytest.approx(t)
    assert der["non_orthogonality"] == pytest.approx(0.0, abs=1e-12)
    assert der["mirrored"] is False


def test_one_badly_measured_fiducial_of_eight_is_flagged():
    sigma = 0.002  # mm
    hits = snooped = 0
    ids = [f"F{i}" for i in range(8)]
    for seed in range(20):
        u, v, x, y = _marks("affine", noise=sigma, seed=seed)
        x = x.copy()
        x[5] += 15 * sigma  # one bad mark (15 sigma; MDB is about 4.13/sqrt(0.6) = 5.3 sigma)
        res = fit_interior(u, v, x, y, fiducials=ids, sigma_fiducial=sigma, sigma0=1.0)
        assert res.stats.test == "baarda_w"
        assert res.global_test is not None and not res.global_test.passed
        hits += res.largest == "F5" and "F5" in res.outliers
        sn = snoop_interior(u, v, x, y, fiducials=ids, sigma_fiducial=sigma, sigma0=1.0)
        snooped += [r["fiducial"] for r in sn.rejected] == ["F5"] and sn.outliers == []
        assert len(sn.fiducials) == 7 and sn.redundancy == 8
    assert hits == 20  # the bad mark has the largest |w| and is flagged
    assert snooped >= 19  # snooping removes it, and only it (a false alarm is ~1 % a run)
    clean = fit_interior(*_marks("affine", noise=sigma, seed=3), sigma_fiducial=sigma,
                         sigma0=1.0)
    assert clean.outliers == []


def test_global_test_holds_its_level_on_clean_marks():
    sigma, runs = 0.002, 200
    rejected = 0
    for seed in range(runs):
        res = fit_interior(*_marks("affine", noise=sigma, seed=100 + seed),
                           sigma_fiducial=sigma, sigma0=1.0)
        rejected += not res.global_test.passed
    # alpha = 0.05: expected 10 of 200, MC std sqrt(200 * 0.05 * 0.95) = 3.1
    assert abs(rejected - 10) <= 3 * 3.1


@pytest.mark.parametrize("transform", list(TRANSFORMS))
def test_too_few_fiducials_says_how_many_are_needed(transform):
    u, v, x, y = _marks(transform, n=needed(transform) - 1 if needed(transform) > 2 else 1)
    with pytest.raises(ModelError, match=f"needs at least {needed(transform)}"):
        fit_interior(u, v, x, y, transform=transform, photo="P1")
    assert needed(transform) == {"similarity": 2, "affine": 3, "projective": 4}[transform]


def test_record_is_valid_against_the_shipped_schema():
    rec = to_dict(_noobeed(), angle_unit="deg")
    jsonschema.validate(rec, record_schema())
    assert rec["schema"] == "roorient/interior/1"
    assert [r["fiducial"] for r in rec["residuals"]] == ["1", "2", "3", "4"]
    assert rec["parameters"]["tx"]["value"] == pytest.approx(-123.432, abs=5e-4)


def test_weights_from_the_measurement_sigma_alone():
    # only the marks' sigma (pixels): C = 0.3² J Jᵀ; the first step is unweighted (J = 0 at
    # the zero start); then the fit is the unweighted one (same C for every mark)
    res = _noobeed(sigma_measured=0.3)
    np.testing.assert_allclose(res.params, _noobeed().params, rtol=1e-12)
    # s0 is a ratio: the residuals (about 0.014 mm) over 0.3 px * 0.06 mm/px = 0.018 mm
    assert 0.5 < res.s0 < 2.5 and res.weighted


def _by_hand_q_and_s0():
    """(AᵀA)⁻¹ and s0 of the unweighted affine fit of the Noobeed marks, built here."""
    x, y, u, v = NOOBEED.T
    a = np.zeros((8, 6))
    a[0::2, 0], a[0::2, 1], a[0::2, 4] = u, v, 1.0
    a[1::2, 2], a[1::2, 3], a[1::2, 5] = u, v, 1.0
    obs = np.empty(8)
    obs[0::2], obs[1::2] = x, y
    p, *_ = np.linalg.lstsq(a, obs, rcond=None)
    r = a @ p - obs
    return np.linalg.inv(a.T @ a), float(np.sqrt(r @ r / 2))


def test_an_a_priori_sigma0_gives_the_std_and_s0_is_tested_against_it():
    q, s0 = _by_hand_q_and_s0()
    res = _noobeed(sigma0=0.005)  # mm: unweighted, so sigma0 is in mm
    assert res.std_from == "sigma0"
    np.testing.assert_allclose(res.std, 0.005 * np.sqrt(np.diag(q)), rtol=1e-9)
    assert res.s0 == pytest.approx(s0, rel=1e-9)
    # the global test is of s0 against sigma0: T = f s0² / sigma0²
    assert res.global_test.statistic == pytest.approx(2 * s0 ** 2 / 0.005 ** 2, rel=1e-9)
    ten = _noobeed(sigma0=0.05)
    np.testing.assert_allclose(ten.std, 10 * res.std, rtol=1e-12)
    # without one the std come from s0, as before
    plain = _noobeed()
    assert plain.std_from == "s0"
    np.testing.assert_allclose(plain.std, s0 * np.sqrt(np.diag(q)), rtol=1e-9)
    rec = to_dict(res)
    assert rec["std_from"] == "sigma0" and rec["sigma0"]["source"] == "a priori"
    assert to_dict(plain)["std_from"] == "s0"
    jsonschema.validate(rec, record_schema())


def test_two_photos_of_one_geometry_get_the_same_std_from_sigma0():
    """Their own s0 differ; with an a priori sigma0 their std do not."""
    u, v, x, y = _marks("affine", noise=0.002, seed=7)
    u2, v2, x2, y2 = _marks("affine", noise=0.002, seed=8)
    np.testing.assert_allclose(u, u2)  # the same geometry (only the noise differs)
    a = fit_interior(u, v, x, y, sigma_fiducial=0.002, sigma0=1.0)
    b = fit_interior(u2, v2, x2, y2, sigma_fiducial=0.002, sigma0=1.0)
    assert abs(a.s0 / b.s0 - 1) > 0.05
    np.testing.assert_allclose(a.std, b.std, rtol=1e-6)
