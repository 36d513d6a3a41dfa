"""Robust estimation of a bundle: IRLS with the weight functions of ``adjust``
(``roorient.adjustment.robust.weight_factor``: huber, danish, igg3), then an ordinary
adjustment of the accepted image points.

Each image point (x and y together) gets the weight factor omega(u) of its larger
standardized residual u = v sqrt(p) / (s sqrt(r')), p its own weight, r' the redundancy
number in the reweighted adjustment, s the a priori sigma0 when given, else the robust
scale 1.4826 median |v sqrt(p) / sqrt(r)| of the first (least-squares) solution, over the
coordinates with r > UNCONTROLLED_R, held through the iterations.  Iterations stop when no factor changes by
more than ``IRLS_TOL`` (or after ``IRLS_MAXIT``); a factor is never below ``FLOOR``.
An image point is rejected when its final |u| exceeds the critical value of the w-test
at alpha0 or its factor is ``FLOOR``; then every tie and check point's rays are checked
on their own with the photos of this solution (``roorient.bundle.local``), whose
decision replaces that of the weight function for those points: it undoes the good rays
IRLS pushed out while a blunder it kept still distorted their point.  The final
statistics are those of an ordinary adjustment without the rejected points (a point
then left with one ray is left out as well).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.adjustment.robust import IRLS_MAXIT, IRLS_TOL, weight_factor
from roorient.bundle.block import Block
from roorient.bundle.estimate import Solution, adjust_bundle
from roorient.bundle.local import checked, local_check
from roorient.stats import UNCONTROLLED_R, Levels

#: the least weight factor during the iterations: a point whose rays all weigh 0 would
#: make its 3 x 3 block singular; a factor this small is a rejection
FLOOR = 1e-6


def robust_bundle(b: Block, angles: np.ndarray, centres: np.ndarray, xyz: np.ndarray,
                  method: str, *, sigma0: float | None = None,
                  levels: Levels | None = None) -> Solution:
    lv = levels or Levels()
    final_b, b = b, replace(b, cov_factor=None)  # the interior part: the final one only
    factor = np.ones(len(b.photo))
    u = np.zeros(len(b.photo))
    scale = 1.0
    first = True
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
        # the robust scale over the coordinates that have a residual to speak of: the x
        # of a point seen twice has r = 0 and z = 0, and with them the median shrank
        # (a block of 6 points a model: m0 0.77 on clean data, 16 good rays rejected)
        # Held from the first (least-squares) solution on: re-estimated from the
        # reweighted ones it shrank iteration by iteration (danish on a clean block:
        # 0.97, then 0.76, and 14 good rays rejected).
        live = (r > UNCONTROLLED_R) & sol.active[rows][:, None]
        if sigma0 is not None:
            scale = sigma0
        elif first:
            scale = 1.4826 * float(np.median(np.abs(z[live])) if live.any() else 0.0)
            first = False
        u = np.zeros(len(b.photo))
        u[rows] = np.abs(z).max(axis=1) / max(scale, 1e-300)
        new = np.where(sol.active, np.maximum(weight_factor(method, u), FLOOR), factor)
        change = float(np.abs(new - factor).max())
        factor = new
        if change < IRLS_TOL:
            break
    bad = (u > lv.critical_w) | (factor <= FLOOR)
    own = checked(b)[b.point]
    bad = np.where(own, local_check(b, angles, centres, xyz, scale, lv.critical_w), bad)
    rejected = tuple(("image", int(i), -1) for i in np.flatnonzero(bad))
    return adjust_bundle(final_b, angles, centres, xyz, sigma0=sigma0, levels=lv,
                         active=~bad, rejected=rejected)
