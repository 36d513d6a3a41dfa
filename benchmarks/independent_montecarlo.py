"""Monte Carlo of orient's independent elements (issue 25): the std of kappa1, phi1,
kappa2, phi2, omega2 against their spread over RUNS noisy pairs, under each criterion.

    python benchmarks/independent_montecarlo.py [RUNS=1000] [SIGMA=0.004]

A grid of 16 model points (relief +-10 mm, b = 90 mm, c = 152 mm) seen from a known
independent orientation; every run adds N(0, SIGMA) to the four image coordinates.
Parallax: eq. (1i) iterated on the common frame's y-parallaxes
(``roorient.relative.independent.orient_parallax_independent``); coplanarity and
collinearity: the criterion's estimate converted exactly.  The predicted std is the
noise-free pair's, with the image sigma given (sigma0 = 1).  Not a test (about 0.03 s
per run and criterion); tests/test_independent_orient.py runs 300 (parallax).
Target: spread / std within 0.9 .. 1.1 for every element and criterion.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from roorient.io.images import ImagePair
from roorient.relative.independent import (
    NAMES,
    independent_block,
    independent_totals,
    orient_parallax_independent,
)
from roorient.relative.iterate import orient_pair
from roorient.relative.rays import check_pair
from roorient.rotation import rotation_matrix

FOCAL, B = 152.0, 90.0
TRUTH = np.radians([-1.6, -1.1, 1.5, -2.7, 1.9])


def clean_pair() -> ImagePair:
    rng = np.random.default_rng(7)
    gx, gy = np.meshgrid(np.linspace(-5, B + 5, 4), np.linspace(-80, 80, 4))
    pts = np.column_stack([gx.ravel(), gy.ravel(), -152.0 + rng.uniform(-10, 10, gx.size)])
    m1 = rotation_matrix(0.0, TRUTH[1], TRUTH[0])
    m2 = rotation_matrix(TRUTH[4], TRUTH[3], TRUTH[2])
    v1 = pts @ m1.T
    v2 = (pts - np.array([B, 0.0, 0.0])) @ m2.T
    return ImagePair(name="mc", source=None, points=tuple(str(i) for i in range(len(pts))),
                     x1=-FOCAL * v1[:, 0] / v1[:, 2], y1=-FOCAL * v1[:, 1] / v1[:, 2],
                     x2=-FOCAL * v2[:, 0] / v2[:, 2], y2=-FOCAL * v2[:, 1] / v2[:, 2],
                     sigma=None, focal=FOCAL)


def estimate(pair: ImagePair, criterion: str, std: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """(totals, their std or None) of the independent elements."""
    if criterion == "parallax":
        fit = orient_parallax_independent(check_pair(pair, None, B), np.zeros(5), sigma0=1.0,
                                          tol=1e-9, std=std)
        assert fit.converged
        sd = None if fit.cov_cofactor is None else np.sqrt(np.diag(fit.cov_cofactor))
        return fit.totals, sd
    res = orient_pair(pair, bx=B, criterion=criterion, sigma0=1.0, tol=1e-9, std=std)
    assert res.converged
    totals = independent_totals(res.bx, res.totals)[1]
    if not std:
        return totals, None
    block = independent_block(res)
    return totals, np.array([block["elements"][n]["std"] for n in NAMES])


def main(runs: int = 1000, sigma: float = 0.004) -> int:
    clean = clean_pair()
    n = len(clean.x1)
    weighted = replace(clean, sigma=np.full(n, sigma))
    rng = np.random.default_rng(2525)
    se = 1 / np.sqrt(2 * (runs - 1))
    worst = 0.0
    for criterion in ("parallax", "coplanarity", "collinearity"):
        _, sd = estimate(weighted, criterion, True)
        assert sd is not None
        est = np.empty((runs, 5))
        t0 = time.perf_counter()
        for i in range(runs):
            noisy = replace(weighted, **{k: getattr(clean, k) + rng.normal(0, sigma, n)
                                         for k in ("x1", "y1", "x2", "y2")})
            est[i] = estimate(noisy, criterion, False)[0]
        dt = (time.perf_counter() - t0) / runs
        ratio = est.std(axis=0, ddof=1) / sd
        bias = (est.mean(axis=0) - TRUTH) / sd
        worst = max(worst, float(np.max(np.abs(ratio - 1))))
        print(f"{criterion:12s} {runs} runs, {dt * 1e3:.1f} ms/run; spread/std "
              + " ".join(f"{k}={r:.3f}" for k, r in zip(NAMES, ratio))
              + f"; |bias|/std <= {np.max(np.abs(bias)):.3f}")
    print(f"largest |ratio - 1| = {worst:.3f} (Monte Carlo standard error {se:.3f}); "
          f"target 0.9 .. 1.1: {'met' if worst < 0.1 else 'NOT met'}")
    return 0 if worst < 0.1 else 1


if __name__ == "__main__":
    sys.exit(main(*(int(a) if i == 0 else float(a) for i, a in enumerate(sys.argv[1:]))))
