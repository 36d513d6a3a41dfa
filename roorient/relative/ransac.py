"""A robust start for a pair with many mismatches: least median of squares over
minimal sets of eq. (1).

At the totals ``theta`` the rays are intersected (points whose rays do not meet in
front of both cameras are left out) and the linearised eq. (1) is written in the
paper's system about the base centre (b, 0, 0), so its five unknowns are the
base-centred elements that ``roorient.relative.iterate.apply_correction`` applies.
``SAMPLES`` random minimal sets of 5 points are solved exactly; the set whose
elements leave the smallest median |p_y - A x| over all points wins (least median
of squares: no threshold to choose, up to 50 % mismatches).  The winner is refined
by least squares on the points within 2.5 robust sigma (1.4826 x that median).
``relative.orient_robust`` applies it, ``ROUNDS`` times from zero, and then runs
the robust iteration from there.  The random sets are drawn from a fixed seed, so
a run is reproducible.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.model import base_centre, design_matrix
from roorient.relative.rays import CheckedPair, intersect

SAMPLES = 300
ROUNDS = 3
SEED = 20261215
#: inliers of the refit: |residual| below this many robust sigmas
INLIER = 2.5


def lmeds_step(p: CheckedPair, theta: np.ndarray, rng: np.random.Generator
               ) -> tuple[np.ndarray, dict[str, Any]]:
    """Base-centred elements (db_y, db_z, dkappa, dphi, domega) at ``theta`` and a log."""
    inter = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, theta)
    front = np.flatnonzero((inter.lam1 > 0) & (inter.lam2 > 0) & np.isfinite(inter.pY))
    x, y, z, py = inter.X[front], -inter.Y[front], -inter.Z[front], -inter.pY[front]
    a = design_matrix(x, y, z, base_centre(p.bx))
    n = len(front)
    if n < 5:
        return np.zeros(5), {"median": None, "inliers": 0}
    best, best_med = np.zeros(5), np.inf
    for _ in range(SAMPLES):
        idx = rng.choice(n, 5, replace=False)
        try:
            sol = np.linalg.solve(a[idx], py[idx])
        except np.linalg.LinAlgError:
            continue
        med = float(np.median(np.abs(a @ sol - py)))
        if med < best_med:
            best, best_med = sol, med
    r = np.abs(a @ best - py)
    inl = r <= INLIER * 1.4826 * best_med
    if np.count_nonzero(inl) >= 5:
        best = np.linalg.lstsq(a[inl], py[inl], rcond=None)[0]
    return best, {"median": best_med, "inliers": int(np.count_nonzero(inl))}
