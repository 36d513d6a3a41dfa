"""Seeded Monte Carlo of the statistics, vectorised through the stacked solver.

M noisy repetitions of one 20-point model (relief, per-point sigma) are solved
as one stack (``solve_stack``) and tested as one stack (``stack_stats``).
Tolerances are three Monte Carlo standard errors:

- a standard deviation estimated from M draws: se = s / sqrt(2 (M - 1));
- a rate: se = sqrt(p (1 - p) / M), with p the rate predicted by theory.
  For rates pooled over the N observations of a model the single-observation
  se is used (the variance of a mean of correlated indicators is at most the
  largest single variance), so the pooled checks are conservative.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from roorient.distributions import norm_cdf, norm_ppf, t_ppf
from roorient.model import design_matrix, diagonal_centre, to_base_matrix
from roorient.solve import solve_stack
from roorient.stats import Levels, stack_stats

M = 4000
N = 20
B = 90.0
TRUTH = np.array([0.012, -0.018, 1.2e-4, -2.1e-4, 1.6e-4])  # about the centre


def layout(seed=2):
    rng = np.random.default_rng(seed)
    x = np.repeat([0.0, B / 2, B], 7)[:N] + rng.uniform(-4, 4, N)
    y = np.tile(np.linspace(-80, 80, 7), 3)[:N] + rng.uniform(-4, 4, N)
    z = 152.0 + rng.uniform(-10, 10, N)
    sigma = rng.choice([0.002, 0.004], N)
    return x, y, z, sigma


def stack(seed, blunders=None, sigma0=1.0, levels=None):
    """M repetitions; ``blunders`` (M,) sizes added to observation m % N."""
    x, y, z, sigma = layout()
    p = 1.0 / sigma**2
    centre = diagonal_centre(x, y, z, p)
    a1 = design_matrix(x, y, z, centre)
    rng = np.random.default_rng(seed)
    e = rng.normal(size=(M, N)) * sigma
    l = a1 @ TRUTH + e
    idx = np.arange(M) % N
    if blunders is not None:
        l[np.arange(M), idx] += blunders
    a = np.broadcast_to(a1, (M, N, 5))
    pm = np.broadcast_to(p, (M, N))
    sol = solve_stack(a, l, pm)
    t = np.broadcast_to(to_base_matrix(centre, B), (M, 5, 5))
    st = stack_stats(a, pm, sol.v, sol.Q, sol.vtpv, N - 5, base_t=t, sigma0_prior=sigma0,
                     levels=levels)
    return sol, st, idx, centre, a1, p


def rate_tol(p):
    return 3 * math.sqrt(p * (1 - p) / M)


def test_empirical_std_of_elements_equals_predicted():
    sol, _, _, centre, _, _ = stack(seed=10)
    t = to_base_matrix(centre, B)
    predicted = np.sqrt(np.diag(sol.Q[0]))  # sigma0 = 1: sigmas are the true ones
    base_pred = np.sqrt(np.diag(t @ sol.Q[0] @ t.T))
    err = sol.x - TRUTH
    emp = err.std(axis=0, ddof=1)
    base_emp = np.einsum("ij,mj->mi", t, err).std(axis=0, ddof=1)
    tol = 3 / math.sqrt(2 * (M - 1))
    assert np.all(np.abs(emp / predicted - 1) < tol), emp / predicted
    assert np.all(np.abs(base_emp / base_pred - 1) < tol), base_emp / base_pred
    # and the mean error is zero within 3 standard errors of the mean
    assert np.all(np.abs(err.mean(axis=0)) < 3 * predicted / math.sqrt(M))


@pytest.mark.parametrize("alpha", [0.05, 0.2])
def test_global_test_false_alarm_rate_is_alpha(alpha):
    _, st, _, _, _, _ = stack(seed=20, levels=Levels(alpha=alpha))
    rate = np.mean(~st.passed)
    assert abs(rate - alpha) < rate_tol(alpha), rate
    # p-values are uniform under H0
    assert abs(np.mean(st.p_value < 0.3) - 0.3) < rate_tol(0.3)


def test_single_tests_false_alarm_rate_is_alpha0():
    alpha0 = 0.05
    lv = Levels(alpha0=alpha0)
    _, st_w, _, _, _, _ = stack(seed=30, sigma0=1.0, levels=lv)
    _, st_tau, _, _, _, _ = stack(seed=31, sigma0=None, levels=lv)
    assert st_w.test == "baarda_w" and st_tau.test == "pope_tau"
    assert abs(np.mean(st_w.outlier) - alpha0) < rate_tol(alpha0)
    assert abs(np.mean(st_tau.outlier) - alpha0) < rate_tol(alpha0)
    # externally studentized t against t_{f-1}
    k = t_ppf(1 - alpha0 / 2, N - 5 - 1)
    assert abs(np.mean(np.abs(st_tau.t) > k) - alpha0) < rate_tol(alpha0)
    # the estimated blunder -v/r is N(0, sigma_i^2 / r_i) when there is none
    _, _, _, sigma = layout()
    z = st_w.blunder[:, 0] * np.sqrt(st_w.r[:, 0]) / sigma[0]
    assert abs(z.mean()) < 3 / math.sqrt(M)
    assert abs(z.std(ddof=1) - 1) < 3 / math.sqrt(2 * (M - 1))


def test_mdb_sized_blunder_is_detected_with_probability_beta():
    lv = Levels()  # alpha0 = 0.001, beta = 0.80
    _, st0, _, _, _, _ = stack(seed=40)
    idx = np.arange(M) % N
    mdb = st0.mdb[0, idx]  # MDB depends on the geometry only
    _, st, idx, _, _, _ = stack(seed=41, blunders=mdb)
    w_i = st.w[np.arange(M), idx]
    detected = np.abs(w_i) > lv.critical_w
    # power of a two-sided test at non-centrality delta0: beta plus the far tail
    k = lv.critical_w
    power = float(norm_cdf(lv.delta0 - k) + norm_cdf(-lv.delta0 - k))
    assert power == pytest.approx(lv.beta, abs=1e-6)
    assert abs(detected.mean() - power) < rate_tol(power), detected.mean()


def test_8_sigma_blunder_in_20_points_is_detected_and_located():
    x, y, z, sigma = layout()
    idx = np.arange(M) % N
    size = 8 * sigma[idx] * np.where(np.arange(M) % 2 == 0, 1, -1)
    _, st, idx, _, _, _ = stack(seed=50, blunders=size)
    rows = np.arange(M)
    w_i = st.w[rows, idx]
    detected = np.abs(w_i) > st.critical
    located = detected & (st.largest == idx)
    # expected detection rate: the w of observation i is N(8 sqrt(r_i), 1)
    r = st.r[rows, idx]
    k = norm_ppf(1 - 0.0005)
    expected = float(np.mean(norm_cdf(8 * np.sqrt(r) - k) + norm_cdf(-8 * np.sqrt(r) - k)))
    assert abs(detected.mean() - expected) < rate_tol(expected)
    assert detected.mean() > 0.98
    assert located.mean() > 0.97, located.mean()
    # the estimated blunder is unbiased: mean of (blunder_hat - size) / its std ~ 0
    se = sigma[idx] / np.sqrt(r)
    zscore = (st.blunder[rows, idx] - size) / se
    assert abs(zscore.mean()) < 3 / math.sqrt(M)
    assert abs(zscore.std() - 1) < 3 / math.sqrt(2 * (M - 1))
