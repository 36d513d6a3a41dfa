"""roorient.distributions against scipy (an independent implementation, tests only)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roorient import distributions as d

ss = pytest.importorskip("scipy.stats")

PROBS = [1e-9, 1e-4, 0.0005, 0.025, 0.2, 0.5, 0.8, 0.975, 0.9995, 1 - 1e-9]
DOFS = [1, 2, 3, 5, 14, 15, 30, 95, 400]


@pytest.mark.parametrize("q", PROBS)
def test_norm_ppf(q):
    assert d.norm_ppf(q) == pytest.approx(ss.norm.ppf(q), rel=1e-12, abs=1e-13)


def test_norm_cdf_sf():
    x = np.linspace(-9, 9, 181)
    np.testing.assert_allclose(d.norm_cdf(x), ss.norm.cdf(x), rtol=1e-13, atol=1e-300)
    np.testing.assert_allclose(d.norm_sf(x), ss.norm.sf(x), rtol=1e-13, atol=1e-300)


def test_delta0_default():
    # alpha0 = 0.001 two-sided, beta = 0.80: the classic 4.13
    delta0 = d.norm_ppf(1 - 0.0005) + d.norm_ppf(0.8)
    assert delta0 == pytest.approx(ss.norm.isf(0.0005) + ss.norm.ppf(0.8), rel=1e-13)
    assert round(delta0, 2) == 4.13


@pytest.mark.parametrize("f", DOFS)
def test_chi2(f):
    x = np.concatenate([[0.0, 1e-6], np.linspace(0.01, 6 * f + 40, 60)])
    np.testing.assert_allclose(d.chi2_cdf(x, f), ss.chi2.cdf(x, f), rtol=1e-11, atol=1e-15)
    sf = ss.chi2.sf(x, f)
    np.testing.assert_allclose(d.chi2_sf(x, f), sf, rtol=1e-10, atol=1e-300)
    for q in PROBS[1:-1]:
        assert d.chi2_ppf(q, f) == pytest.approx(ss.chi2.ppf(q, f), rel=1e-11)


@pytest.mark.parametrize("nu", [1, 2, 3, 4, 9, 19, 60, 300])
def test_student_t(nu):
    t = np.linspace(-40, 40, 161)
    np.testing.assert_allclose(d.t_cdf(t, nu), ss.t.cdf(t, nu), rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(d.t_sf(t, nu), ss.t.sf(t, nu), rtol=1e-10, atol=1e-300)
    for q in PROBS[1:-1]:
        assert d.t_ppf(q, nu) == pytest.approx(ss.t.ppf(q, nu), rel=1e-10, abs=1e-14)


def test_betainc():
    sp = pytest.importorskip("scipy.special")
    rng = np.random.default_rng(1)
    a = rng.uniform(0.1, 60, 300)
    b = rng.uniform(0.1, 60, 300)
    x = rng.uniform(0, 1, 300)
    np.testing.assert_allclose(d.betainc(a, b, x), sp.betainc(a, b, x), rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("f", [2, 3, 5, 15, 50])
def test_tau_matches_its_definition(f):
    # tau_f = t sqrt(f) / sqrt(f - 1 + t^2), t ~ t_{f-1}: the cdf of tau at tau(t)
    # is the t_{f-1} cdf at t (scipy's t is the reference)
    t = np.linspace(-30, 30, 121)
    tau = t * math.sqrt(f) / np.sqrt(f - 1 + t * t)
    np.testing.assert_allclose(d.tau_cdf(tau, f), ss.t.cdf(t, f - 1), rtol=1e-10, atol=1e-14)
    for q in (0.95, 0.975, 0.9995):
        tq = ss.t.ppf(q, f - 1)
        assert d.tau_ppf(q, f) == pytest.approx(tq * math.sqrt(f) / math.sqrt(f - 1 + tq * tq),
                                                rel=1e-10)
        assert d.tau_ppf(q, f) < math.sqrt(f)


def test_tau_needs_two_dof():
    with pytest.raises(ValueError):
        d.tau_ppf(0.975, 1)


def test_tau_is_a_normalized_residual_distribution():
    """Pope: tau_f is the distribution of a residual normalized by m0 when f dof.

    Monte Carlo against a simple regression: v_i / (m0 sqrt(q_vv,ii)) for f = 4
    exceeds tau_ppf(0.975, 4) two-sided with probability 5 % (+-3 MC std errors).
    """
    rng = np.random.default_rng(5)
    n, k, m = 7, 3, 20000
    a = rng.normal(size=(n, k))
    h = a @ np.linalg.solve(a.T @ a, a.T)
    qvv = np.diag(np.eye(n) - h)
    e = rng.normal(size=(m, n))
    v = e @ (np.eye(n) - h).T
    m0 = np.sqrt(np.sum(v * v, axis=1) / (n - k))
    tau = v[:, 0] / (m0 * np.sqrt(qvv[0]))
    rate = np.mean(np.abs(tau) > d.tau_ppf(0.975, n - k))
    assert abs(rate - 0.05) < 3 * math.sqrt(0.05 * 0.95 / m)
