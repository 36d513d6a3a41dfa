"""Adjustment statistics, deterministic: identities, refits, two solvers, the JSON record."""

from __future__ import annotations

import math

import jsonschema
import numpy as np
import pytest
from conftest import TRUTH, gruber, parse_jsonl, random_model, run

from roorient import adjust
from roorient.model import base_centre, design_matrix, predicted_parallax
from roorient.stats import UNCONTROLLED_R, WEAK_R


def model(n=20, seed=3, blunder=None):
    b, x, y, z, py, sigma = random_model(n, seed)
    if blunder is not None:
        i, size = blunder
        py[i] += size
    return b, x, y, z, py, sigma


def design_of(res, x, y, z):
    return design_matrix(x, y, z, np.asarray(res.centre))


@pytest.mark.parametrize("sigma0", [None, 1.0])
def test_redundancy_identities(sigma0):
    b, x, y, z, py, sigma = model()
    res = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=sigma0)
    st = res.obs_stats
    assert st is not None
    f = res.n - 5
    assert st.r.sum() == pytest.approx(f, rel=1e-12)
    assert np.all((st.r >= 0) & (st.r <= 1))
    a = design_of(res, x, y, z)
    p = 1 / sigma**2
    # the normal equations are satisfied: A^T P v = 0 (relative to the size of the terms)
    atpv = a.T @ (p * res.v)
    scale = np.abs(a.T) @ (p * np.abs(res.v))
    assert np.all(np.abs(atpv) <= 1e-10 * scale)
    # r_i equals the diagonal of Q_vv P formed explicitly with the full matrices
    qvv = np.diag(1 / p) - a @ np.linalg.inv(a.T @ np.diag(p) @ a) @ a.T
    np.testing.assert_allclose(st.r, np.diag(qvv @ np.diag(p)), rtol=1e-10)
    # and v = -Q_vv P l
    np.testing.assert_allclose(res.v, -qvv @ (p * py), rtol=1e-7, atol=1e-12)


def test_blunder_and_t_equal_an_actual_refit():
    b, x, y, z, py, sigma = model(blunder=(4, 0.03))
    res = adjust(x, y, z, py, base=b, sigma=sigma)
    st = res.obs_stats
    for i in range(res.n):
        keep = np.arange(res.n) != i
        sub = adjust(x[keep], y[keep], z[keep], py[keep], base=b, sigma=sigma[keep])
        a_i = design_matrix(x[i:i + 1], y[i:i + 1], z[i:i + 1], np.asarray(sub.centre))[0]
        predicted = a_i @ sub.x  # p_y at point i from the refit without it
        assert st.blunder[i] == pytest.approx(py[i] - predicted, rel=1e-8)
        # t: the refit's predicted residual over its own std, with the refit's m0
        qpred = sigma[i] ** 2 + a_i @ sub.Q @ a_i
        t_refit = (predicted - py[i]) / (sub.m0 * math.sqrt(qpred))
        # v_i = -r_i * blunder has the sign of the refit's predicted residual
        assert st.t[i] == pytest.approx(t_refit, rel=1e-8)
    # the blundered point is the one the tests point at
    assert st.largest == 4 and st.outlier[4] and st.outlier.sum() == 1
    assert st.locatable


def test_w_tau_and_mdb_definitions():
    b, x, y, z, py, sigma = model()
    pri = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0)
    post = adjust(x, y, z, py, base=b, sigma=sigma)
    assert pri.obs_stats.test == "baarda_w" and post.obs_stats.test == "pope_tau"
    # tau = w * sigma0 / m0
    np.testing.assert_allclose(post.obs_stats.w, pri.obs_stats.w / post.m0, rtol=1e-12)
    lv = pri.obs_stats.levels
    assert lv.delta0 == pytest.approx(4.1321, abs=1e-4)
    # MDB = delta0 sigma_i / sqrt(r_i), and the w of an MDB-sized blunder is delta0
    np.testing.assert_allclose(pri.obs_stats.mdb, lv.delta0 * sigma / np.sqrt(pri.obs_stats.r),
                               rtol=1e-12)
    i = 7
    py2 = py.copy()
    py2[i] += pri.obs_stats.mdb[i]
    pri2 = adjust(x, y, z, py2, base=b, sigma=sigma, sigma0=1.0)
    assert pri2.obs_stats.w[i] - pri.obs_stats.w[i] == pytest.approx(-lv.delta0, rel=1e-9)
    # ... and moves the elements by exactly the reported effect (centred and base-centred)
    dx = pri2.x - pri.x
    np.testing.assert_allclose(dx, pri.obs_stats.effect[i], rtol=1e-7, atol=1e-15)
    np.testing.assert_allclose(pri2.base_x - pri.base_x, pri.obs_stats.base_effect[i],
                               rtol=1e-7, atol=1e-15)


def test_qr_and_cholesky_agree_on_every_statistic():
    b, x, y, z, py, sigma = model(blunder=(2, 0.02))
    r1 = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0, method="qr")
    r2 = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0, method="cholesky")
    for name in ("r", "w", "t", "blunder", "mdb", "effect", "base_effect"):
        np.testing.assert_allclose(getattr(r1.obs_stats, name), getattr(r2.obs_stats, name),
                                   rtol=1e-8, atol=1e-14, err_msg=name)
    assert r1.global_test.statistic == pytest.approx(r2.global_test.statistic, rel=1e-10)
    assert (r1.obs_stats.outlier == r2.obs_stats.outlier).all()


def test_global_test_values():
    ss = pytest.importorskip("scipy.stats")
    b, x, y, z, py, sigma = model()
    res = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0)
    gt = res.global_test
    f = res.n - 5
    assert gt.dof == f
    assert gt.statistic == pytest.approx(res.m0**2 * f, rel=1e-12)
    cdf = ss.chi2.cdf(gt.statistic, f)
    assert gt.p_value == pytest.approx(2 * min(cdf, 1 - cdf), rel=1e-9)
    assert gt.chi2_lower == pytest.approx(ss.chi2.ppf(0.025, f), rel=1e-10)
    assert gt.chi2_upper == pytest.approx(ss.chi2.ppf(0.975, f), rel=1e-10)
    assert gt.passed == (gt.chi2_lower <= gt.statistic <= gt.chi2_upper)
    # a sigma0 ten times too small fails it
    bad = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=0.1)
    assert not bad.global_test.passed and bad.global_test.p_value < 1e-6
    # without a priori sigma0 there is no global test
    assert adjust(x, y, z, py, base=b, sigma=sigma).global_test is None


def test_six_points_detect_but_never_locate():
    x, y = gruber()
    rng = np.random.default_rng(0)
    z = np.full(6, 150.0)
    py = predicted_parallax(TRUTH, x, y, z, base_centre(90.0)) + rng.normal(0, 0.003, 6)
    py[3] += 0.05  # a blunder
    res = adjust(x, y, z, py, base=90.0, sigma0=0.003)
    st = res.obs_stats
    assert res.redundancy == 1
    # every observation has the same |w|: f = 1 leaves one residual direction
    np.testing.assert_allclose(np.abs(st.w), np.abs(st.w[0]), rtol=1e-9)
    assert st.outlier.all()  # detected (all over critical) ...
    assert not st.locatable  # ... but not located
    assert res.global_test is not None and not res.global_test.passed
    note = st.note(res.points)
    assert "never located" in note
    # a posteriori: nothing can be tested at f = 1
    post = adjust(x, y, z, py, base=90.0)
    assert not post.obs_stats.outlier.any()
    assert "no blunder can be detected" in post.obs_stats.note(post.points)


def test_n5_has_no_tests():
    x, y = gruber()
    x, y = x[:5], y[:5]
    z = np.array([150.0, 150.0, 150.0, 150.0, 160.0])
    py = predicted_parallax(TRUTH, x, y, z, base_centre(90.0))
    res = adjust(x, y, z, py, base=90.0, sigma0=0.003)
    st = res.obs_stats
    assert res.global_test is None
    assert st.uncontrolled.all() and np.isnan(st.w).all() and np.isinf(st.mdb).all()
    rec = res.to_dict()
    assert rec["global_test"] is None
    assert all(e["w"] is None and e["mdb"] is None for e in rec["residuals"])
    assert all("uncontrolled" in e["markers"] for e in rec["residuals"])


def test_markers_weak_and_uncontrolled_thresholds():
    b, x, y, z, py, sigma = model(n=7, seed=11)
    res = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0)
    st = res.obs_stats
    for i in range(res.n):
        m = st.markers(i)
        assert ("weak" in m) == (UNCONTROLLED_R <= st.r[i] < WEAK_R)
        assert ("uncontrolled" in m) == (st.r[i] < UNCONTROLLED_R)
        assert ("outlier" in m) == bool(abs(st.w[i]) > st.critical)
    assert "largest" in st.markers(int(np.nanargmax(np.abs(st.w))))


def test_record_fields_and_schema(schema):
    b, x, y, z, py, sigma = model(blunder=(4, 0.03))
    pri = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0).to_dict(angle_unit="mgon",
                                                                        effects=True)
    post = adjust(x, y, z, py, base=b, sigma=sigma).to_dict()
    for rec in (pri, post):
        jsonschema.validate(rec, schema)
    assert pri["sigma0"] == {"value": 1.0, "source": "a priori"}
    assert post["sigma0"]["source"] == "a posteriori" and post["global_test"] is None
    gt = pri["global_test"]
    assert set(gt) >= {"statistic", "dof", "p_value", "passed"}
    e = pri["residuals"][4]
    assert e["test"] == "baarda_w" and e["outlier"] is True and "outlier" in e["markers"]
    assert post["residuals"][0]["test"] == "pope_tau"
    assert pri["statistics"]["critical_value"] == pytest.approx(3.2905, abs=1e-4)
    # effect in the element's unit: angles in mgon
    raw = adjust(x, y, z, py, base=b, sigma=sigma, sigma0=1.0).obs_stats.effect[4]
    k = 200_000 / math.pi
    assert e["mdb_effect"]["dphi"] == pytest.approx(raw[3] * k)
    assert e["mdb_effect"]["db_y"] == pytest.approx(raw[0])
    assert "mdb_effect" not in post["residuals"][4]  # behind effects=True (--effects)


def test_batch_statistics_equal_single_model(tmp_path):
    """A stack of models gives each model the statistics it gets alone."""
    from roorient.adjustment.stream import AdjustOptions, adjust_many
    from roorient.io.parallax import ParsedModel

    models = []
    for s in range(6):
        b, x, y, z, py, sigma = model(seed=s, blunder=(s, 0.02 * s))
        models.append(ParsedModel(name=f"m{s}", source=None,
                                  points=tuple(str(i) for i in range(20)), x=x, y=y, z=z,
                                  py=py, sigma=sigma, weight=None, base=b, height=None))
    batch = list(adjust_many(models, AdjustOptions(sigma0=1.0)))
    for m, r in zip(models, batch):
        one = adjust(m, sigma0=1.0)
        np.testing.assert_allclose(r.obs_stats.w, one.obs_stats.w, rtol=1e-12)
        assert r.global_test.p_value == pytest.approx(one.global_test.p_value, rel=1e-12)


def test_cli_table_report(tmp_path, capsys):
    from conftest import SAMPLES

    code, out, err = run(["adjust", str(SAMPLES / "model20.csv"), "--sigma0", "1",
                          "--format", "table", "--verbose"], capsys)
    assert code == 0, err
    for text in ("σ0 = 1 (a priori)", "global test", "χ²(15)", "critical value 3.291",
                 "delta0 = 4.132", "r [%]", "MDB", "markers", "correlation"):
        assert text in out, text
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--sigma0", "0.001",
                          "--format", "table"], capsys)
    assert code == 0 and "never located" in out


def test_cli_levels_and_config(tmp_path, capsys):
    from conftest import SAMPLES

    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--sigma0", "1",
                        "--alpha", "0.1", "--alpha0", "0.01", "--beta", "0.9"], capsys)
    assert code == 0
    rec = parse_jsonl(out)[0]
    st = rec["statistics"]
    assert (st["alpha"], st["alpha0"], st["beta"]) == (0.1, 0.01, 0.9)
    from roorient.distributions import norm_ppf

    assert st["delta0"] == pytest.approx(norm_ppf(0.995) + norm_ppf(0.9), rel=1e-12)
    assert rec["global_test"]["alpha"] == 0.1
    cfg = tmp_path / "c.yaml"
    cfg.write_text("alpha0: 1e-2\nsigma0: 1\n", encoding="utf-8")
    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--config", str(cfg)], capsys)
    assert code == 0 and parse_jsonl(out)[0]["statistics"]["alpha0"] == 0.01
    code, _, err = run(["adjust", str(SAMPLES / "model20.csv"), "--alpha", "1.5"], capsys)
    assert code == 2 and "Traceback" not in err and "--alpha" in err


def test_pope_tau_with_one_redundancy_is_not_a_test(capsys):
    """f = 1 without sigma0: |tau| = 1 for every reading whatever the data, so no test value
    is reported, nothing is marked largest, and the note says why."""
    import json

    from conftest import SAMPLES, run

    code, out, _ = run(["adjust", str(SAMPLES / "gruber6.csv")], capsys)
    rec = json.loads(out)
    assert code == 0 and rec["redundancy"] == 1
    assert all(e["w"] is None and not e["outlier"] for e in rec["residuals"])
    assert rec["statistics"]["largest"] is None and rec["statistics"]["largest_value"] is None
    assert "no blunder can be detected or located" in rec["statistics"]["note"]
    # with sigma0 the w-test works (and says it cannot locate)
    code, out, _ = run(["adjust", str(SAMPLES / "gruber6.csv"), "--sigma0", "0.003"], capsys)
    rec = json.loads(out)
    assert all(e["w"] is not None for e in rec["residuals"])
