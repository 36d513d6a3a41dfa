"""sigma X, Y, Z of the model points: against a seeded Monte Carlo with known truth."""

from __future__ import annotations

import numpy as np
import pytest
from _orient_data import BX, FOCAL, images, totals

from roorient.io.images import ImagePair
from roorient.relative.iterate import orient_pair

TRUTH = totals(3.0, -2.0, 2.0, -1.5, 2.5)
N, SIGMA, RUNS = 15, 0.005, 150


def _pair(rng, exact, weighted=True):
    x1, y1, x2, y2 = (c + rng.normal(0, SIGMA, N) for c in exact)
    return ImagePair(name="p", source=None, points=tuple(str(i) for i in range(N)),
                     x1=x1, y1=y1, x2=x2, y2=y2,
                     sigma=np.full(N, SIGMA) if weighted else None, focal=FOCAL)


@pytest.mark.parametrize("criterion", ["coplanarity", "collinearity"])
def test_point_sigmas_match_the_scatter_of_a_monte_carlo(criterion):
    exact = images(TRUTH, seed=3, n=N)
    rng = np.random.default_rng(1)
    est, pred = [], []
    for _ in range(RUNS):
        r = orient_pair(_pair(rng, exact), bx=BX, criterion=criterion, sigma0=1.0)
        est.append(np.column_stack([r.X, r.Y, r.Z]))
        pred.append(r.point_std)
    ratio = np.mean(pred, axis=0) / np.std(est, axis=0)
    # one std from RUNS samples has a relative standard error of 1/sqrt(2 RUNS) = 5.8 %
    assert np.all((ratio > 0.75) & (ratio < 1.25)), ratio
    assert 0.88 < ratio.mean() < 1.12


def test_point_sigmas_are_in_the_record_and_agree_between_criteria():
    exact = images(TRUTH, seed=3, n=N)
    pair = _pair(np.random.default_rng(5), exact)
    recs = {c: orient_pair(pair, bx=BX, criterion=c, sigma0=1.0).to_dict()
            for c in ("parallax", "coplanarity", "collinearity")}
    s = {c: np.array([[p["sX"], p["sY"], p["sZ"]] for p in rec["points"]])
         for c, rec in recs.items()}
    assert np.all(s["parallax"] > 0)
    assert np.allclose(s["parallax"], s["coplanarity"], rtol=0.05)
    assert np.allclose(s["parallax"], s["collinearity"], rtol=0.1)
    # depth is the weakest coordinate of a vertical pair
    assert np.all(s["parallax"][:, 2] > s["parallax"][:, 0])


def test_without_a_sigma_column_the_image_sigma_comes_from_m0():
    exact = images(TRUTH, seed=3, n=N)
    rng = np.random.default_rng(9)
    r = orient_pair(_pair(rng, exact, weighted=False), bx=BX, criterion="collinearity")
    # the bundle's m0 is the image sigma (unit weights): about SIGMA
    assert r.m0 == pytest.approx(SIGMA, rel=0.35)
    assert r.point_std is not None and np.all(np.isfinite(r.point_std))
