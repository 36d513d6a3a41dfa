"""Robust estimation of a bundle: IRLS with the weight functions of ``adjust``
(``roorient.adjustment.robust.weight_factor``: huber, danish, igg3), then an ordinary
adjustment of the accepted image points.

Each image point (x and y together) gets the weight factor omega(u) of its larger
standardized residual u = v sqrt(p) / (s sqrt(r')), p its own weight, r' the redundancy
number in the reweighted adjustment, s the a priori sigma0 when given, else the robust
scale 1.4826 median |v sqrt(p) / sqrt(r')|.  Iterations stop when no factor changes by
more than ``IRLS_TOL`` (or after ``IRLS_MAXIT``); a factor is never below ``FLOOR``.
An image point is rejected when its final |u| exceeds the critical value of the w-test
at alpha0 or its factor is ``FLOOR``.

Re-admission (as ``adjust``'s IRLS does it): u over-states the test of a down-weighted
observation (its r' -> 1 while v -> the residual it would have if left out, whose std is
sigma / sqrt(p r), r its redundancy number among the others: u grows by 1 / sqrt(r)), so
good observations near the critical value are pushed out while the blunders still
distort the fit: 21 of 1538 in a 3 x 8 block with 5 % mismatches, against about 1.5 at
alpha0 = 0.001.  Each rejected image point is therefore tested against the adjustment
of the accepted ones: one adjustment with the rejected points at the weight factor
``FLOOR`` gives, for each of their coordinates, Baarda's w of the left-out observation
(its left-out residual v / r' over its std; a Q a^T = (1 - r') / (omega p) by
Sherman-Morrison):

    w = v sqrt(p) / (s sqrt(r'^2 + r' (1 - r') / omega)),  omega = FLOOR.

An image point whose |w| are both within the critical value is admitted again, where its
point has at least two accepted rays (else the others do not determine the point and
nothing tests the ray).  The final statistics are those of an ordinary adjustment of the
accepted and re-admitted points (a point then left with one ray is left out as well).
"""

from __future__ import annotations

import numpy as np

from roorient.adjustment.robust import IRLS_MAXIT, IRLS_TOL, weight_factor
from roorient.bundle.block import Block
from roorient.bundle.estimate import Solution, adjust_bundle
from roorient.stats import UNCONTROLLED_R, Levels

#: the least weight factor during the iterations: a point whose rays all weigh 0 would
#: make its 3 x 3 block singular; a factor this small is a rejection
FLOOR = 1e-6


def robust_bundle(b: Block, angles: np.ndarray, centres: np.ndarray, xyz: np.ndarray,
                  method: str, *, sigma0: float | None = None,
                  levels: Levels | None = None) -> Solution:
    lv = levels or Levels()
    factor = np.ones(len(b.photo))
    u = np.zeros(len(b.photo))
    for _ in range(IRLS_MAXIT):
        sol = adjust_bundle(b, angles, centres, xyz, sigma0=sigma0, levels=lv,
                            factor=factor)
        if not sol.converged:
            return sol
        angles, centres, xyz = sol.angles, sol.centres, sol.xyz
        rows = np.flatnonzero(sol.active)
        img = sol.kinds <= 1
        r = sol.stats.r[0][img].reshape(-1, 2)
        p = (1.0 / b.sigma[rows] ** 2)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(r > UNCONTROLLED_R, sol.v * np.sqrt(p) / np.sqrt(r), 0.0)
        scale = sigma0 if sigma0 is not None else 1.4826 * float(np.median(np.abs(z)))
        u = np.zeros(len(b.photo))
        u[rows] = np.abs(z).max(axis=1) / max(scale, 1e-300)
        new = np.where(sol.active, np.maximum(weight_factor(method, u), FLOOR), factor)
        change = float(np.abs(new - factor).max())
        factor = new
        if change < IRLS_TOL:
            break
    bad = (u > lv.critical_w) | (factor <= FLOOR)
    if bad.any():
        sol = adjust_bundle(b, angles, centres, xyz, sigma0=sigma0, levels=lv,
                            factor=np.where(bad, FLOOR, 1.0))
        if sol.converged:
            angles, centres, xyz = sol.angles, sol.centres, sol.xyz
            bad &= ~_agree(b, sol, bad, sigma0, lv)
    rejected = tuple(("image", int(i), -1) for i in np.flatnonzero(bad))
    return adjust_bundle(b, angles, centres, xyz, sigma0=sigma0, levels=lv, active=~bad,
                         rejected=rejected)


def _agree(b: Block, sol: Solution, bad: np.ndarray, sigma0: float | None,
           lv: Levels) -> np.ndarray:
    """(n,) bool: the rejected image points that agree with the adjustment of the accepted
    ones (``sol``: the rejected at the weight factor ``FLOOR``; see the module docstring):
    both left-out tests within the critical value, and at least two accepted rays on the
    point."""
    rows = np.flatnonzero(sol.active)
    r = sol.stats.r[0][sol.kinds <= 1].reshape(-1, 2)
    p = (1.0 / b.sigma[rows] ** 2)[:, None]
    om = np.where(bad[rows], FLOOR, 1.0)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        w = sol.v * np.sqrt(p) / np.sqrt(r * r + r * (1.0 - r) / om)
    scale = sigma0 if sigma0 is not None else sol.s0
    within = np.all(np.abs(w) / scale <= lv.critical_w, axis=1) & (r > UNCONTROLLED_R).all(1)
    accepted = np.bincount(b.point[rows][~bad[rows]], minlength=len(b.points))
    out = np.zeros(len(b.photo), bool)
    out[rows] = bad[rows] & within & (accepted[b.point[rows]] >= 2)
    return out
