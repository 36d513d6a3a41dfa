"""The interior orientation's part of a pair's precision: first-order propagation.

The pair's image coordinates obs (x1, y1, x2, y2 of every point) carry, besides their
own measuring error, the error of the two photos' interior orientations: an extra
covariance F Fᵀ (``CheckedPair.cov_factor``, (N, 4, m), from
``roorient.interior.precision``: m = k_left + k_right columns, fully correlating the
points of a photo).  The solution theta(obs) of any criterion moves to first order as
d theta = S d obs, S = ∂theta/∂obs, so

    Cov_interior(theta) = (S F)(S F)ᵀ,      Cov(theta) = Cov_image + Cov_interior,

Cov_image the criterion's own sigma0² Q (the image measurements; unchanged).  The two
parts add: the fiducial fits and the points' measurements are independent.  S F is m
directional derivatives of the solution, central differences along each column of F
(step: 1e-6 c of the largest image shift):

* parallax: the implicit-function derivative of the fixed point x_base(theta, obs) = 0
  of the iteration, S = -K ∂x_base/∂obs, with K = (∂x_base/∂theta)⁻¹ the orientation's
  own Jacobian (``total_jacobian``) and the weights held fixed, as in K itself: one
  differential adjustment per evaluation, no iteration;
* coplanarity, collinearity: the criterion solved again from the solution (tolerance
  1e-13) with the shifted coordinates.

The model points move with theta and with their own coordinates: their interior part is
the change of the intersection (``roorient.relative.rays.intersect``) along the same
directions, E_i = ∂P_i/∂theta (S F) + ∂P_i/∂obs_i F_i, and C_P += E_i E_iᵀ (for the
collinearity bundle too: its points are the intersection's to first order).

Why first-order propagation and not one adjustment of interior and relative orientation
together: the elements stay those of the orientation from the refined coordinates (the
published checks, relor and Jochmann's eq. (1), are reproduced unchanged), each step keeps
its own record and statistics, and the strip uses the same factors.  A joint adjustment
would also let the y-parallaxes improve the transforms (a few of their combinations,
such as a shear, cause y-parallax); with 4-8 fiducials per photo that gain is small, and
the propagated std are then slightly pessimistic, never optimistic.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from roorient.relative.rays import CheckedPair, intersect
from roorient.relative.result import OrientResult

#: the relative step of the directional derivatives (of c, for the largest image shift)
STEP = 1e-6

Solver = Callable[[CheckedPair], np.ndarray]


def shifted(p: CheckedPair, d: np.ndarray) -> CheckedPair:
    """The pair with its coordinates moved by d (N, 4) = dx1, dy1, dx2, dy2."""
    return replace(p, x1=p.x1 + d[:, 0], y1=p.y1 + d[:, 1], x2=p.x2 + d[:, 2],
                   y2=p.y2 + d[:, 3])


def _point_xyz(p: CheckedPair, theta: np.ndarray) -> np.ndarray:
    i = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, theta)
    return np.column_stack([i.X, i.Y, i.Z])


def _step(p: CheckedPair, d: np.ndarray) -> float:
    size = float(np.max(np.abs(d))) if d.size else 0.0
    return STEP * p.c / size if size > 0 else 0.0


def sensitivity(p: CheckedPair, solve: Solver, factor: np.ndarray) -> np.ndarray:
    """S F (5, m): the change of the totals along every column of ``factor`` (N, 4, m),
    per unit of that column."""
    sf = np.zeros((5, factor.shape[2]))
    for j in range(factor.shape[2]):
        d = factor[:, :, j]
        h = _step(p, d)
        if h > 0:
            sf[:, j] = (solve(shifted(p, h * d)) - solve(shifted(p, -h * d))) / (2 * h)
    return sf


def points_part(p: CheckedPair, theta: np.ndarray, sf: np.ndarray,
                factor: np.ndarray) -> np.ndarray:
    """E (N, 3, m): the change of every model point along each column of ``factor``, with
    the totals moving by the matching column of ``sf``."""
    e = np.zeros((len(p.x1), 3, factor.shape[2]))
    for j in range(factor.shape[2]):
        d = factor[:, :, j]
        h = _step(p, d)
        if h > 0:
            e[:, :, j] = (_point_xyz(shifted(p, h * d), theta + h * sf[:, j])
                          - _point_xyz(shifted(p, -h * d), theta - h * sf[:, j])) / (2 * h)
    return e


def refit_solver(criterion: str, theta: np.ndarray, sigma0: float | None) -> Solver:
    """The criterion solved again from ``theta`` on the shifted pair."""
    from roorient.relative.collinearity import fit_collinearity
    from roorient.relative.coplanarity import fit_coplanarity

    fit = fit_coplanarity if criterion == "coplanarity" else fit_collinearity

    def solve(q: CheckedPair) -> np.ndarray:
        return np.asarray(fit(q, sigma0=sigma0, tol=1e-13, max_iter=50, start=theta).totals)
    return solve


def with_interior(res: OrientResult, p: CheckedPair, sigma0: float | None,
                  parallax: Callable[[CheckedPair, OrientResult, float | None], Solver | None]
                  ) -> OrientResult:
    """``res`` with ``cov_interior`` and the points' std holding the interior part, when
    the pair has a ``cov_factor``; on the points the final solution used, theta(obs') is
    ``parallax(used, res, sigma0)`` for the parallax criterion (None: no sensitivity,
    ``res`` unchanged), else ``refit_solver``."""
    if p.cov_factor is None or not res.converged or not np.all(np.isfinite(res.totals)):
        return res
    used = p if res.accepted is None else p.subset(np.asarray(res.accepted, bool))
    solve = (parallax(used, res, sigma0) if res.criterion == "parallax"
             else refit_solver(res.criterion, res.totals, sigma0))
    if solve is None:
        return res
    sf = sensitivity(used, solve, np.asarray(used.cov_factor))
    e = points_part(p, res.totals, sf, np.asarray(p.cov_factor))
    interior_std = np.sqrt(np.sum(e ** 2, axis=-1))
    point_std = res.point_std
    if point_std is not None:
        point_std = np.sqrt(point_std ** 2 + interior_std ** 2)
    return replace(res, cov_interior=sf @ sf.T, point_std=point_std,
                   point_std_interior=interior_std)
