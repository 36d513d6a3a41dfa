"""Monte Carlo: the std of the total elements is the spread of the estimates.

Seeded; about three Monte Carlo standard errors.  The standard error of a
standard deviation estimated from R repetitions is sigma / sqrt(2 (R - 1)).
"""

from __future__ import annotations

import numpy as np
from _orient_data import BX, FOCAL, images, totals

from roorient.relative.iterate import orient

R = 700
SIGMA = 0.005


def test_std_of_the_totals_matches_the_monte_carlo_spread():
    truth = totals(4.0, -3.0, 3.0, -4.0, 5.0)
    clean = images(truth, seed=21, n=15)
    predicted = orient(*clean, focal=FOCAL, bx=BX, sigma=SIGMA, sigma0=1.0).std
    assert predicted is not None
    rng = np.random.default_rng(20261213)
    est = np.empty((R, 5))
    m0sq = np.empty(R)
    for i in range(R):
        noisy = [c + rng.normal(0.0, SIGMA, c.shape) for c in clean]
        res = orient(*noisy, focal=FOCAL, bx=BX, sigma=SIGMA, tol=1e-9, std=False)
        assert res.converged
        est[i] = res.totals
        m0sq[i] = res.m0 ** 2
    spread = est.std(axis=0, ddof=1)
    se = 1.0 / np.sqrt(2 * (R - 1))
    ratio = spread / predicted
    assert np.all(np.abs(ratio - 1.0) < 3 * se), ratio
    # unbiased to well within the std
    bias = (est.mean(axis=0) - truth) / predicted
    assert np.all(np.abs(bias) < 3 / np.sqrt(R)), bias
    # with sigma given, m0^2 estimates 1 (f = 10: var(m0^2) = 2/f)
    assert abs(m0sq.mean() - 1.0) < 3 * np.sqrt(2 / 10 / R)
