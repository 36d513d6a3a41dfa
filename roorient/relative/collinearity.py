"""The collinearity criterion: a bundle of the pair with the model points as unknowns.

B. A. Dewitt's ``relor`` method (Wolf & Dewitt, *Elements of Photogrammetry*):
the unknowns are the five totals theta = (by, bz, omega, phi, kappa) and the
model coordinates P_i = (X, Y, Z) of every point; the observations are the four
image coordinates of every point, each with its own residual.  Convention as in
``roorient.relative.rays``: left camera at the origin with M1 = I, right camera at
C = (bx, by, bz) with M2 = M_kappa M_phi M_omega, and for a camera (M, C)

    v = M (P - C),   x = -c v_x / v_z,   y = -c v_y / v_z.

Gauss-Newton from the coplanarity solution and the intersected points (any
start close enough will do).  The normal equations are reduced to the five
totals by eliminating each point's 3 x 3 block (the Schur complement S), so
N = 500 points cost 500 small solves:

    S = N_tt - sum_i N_tP,i N_PP,i^-1 N_Pt,i,  Q_theta = S^-1,
    Q_P,i = N_PP,i^-1 + N_PP,i^-1 N_Pt,i Q_theta N_tP,i N_PP,i^-1.

Weights 1 (or 1/sigma_i^2 with a sigma column); m0 = sqrt(v^T P v / (N - 5)) in
the image unit (or a ratio to the sigmas).  Residuals v = computed - observed.
sigma X, Y, Z of every point are sigma0 sqrt(diag Q_P,i): the rigorous
propagation of the same normal equations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.collinearity import image_coordinates, project, rotations
from roorient.relative.coplanarity import solve_coplanarity
from roorient.relative.rays import CheckedPair, intersect
from roorient.relative.result import Fit, OrientResult


def _normal(p: CheckedPair, t: np.ndarray, pts: np.ndarray, w: np.ndarray
            ) -> tuple[np.ndarray, ...]:
    """Residuals (N, 4), A_P (N, 4, 3), A_t (N, 4, 5) at (t, pts), by the one set of
    collinearity equations (``roorient.collinearity``): left camera M = I, C = 0."""
    n = len(pts)
    xy1, d1 = image_coordinates(pts, p.c)
    m2, dm2 = rotations(t[2:5])
    centre = np.array([p.bx, t[0], t[1]])
    right = project(np.repeat(m2, n, axis=0), np.repeat(dm2, n, axis=0),
                    np.broadcast_to(centre, (n, 3)), pts, p.c)
    v = np.column_stack([xy1 - np.column_stack([p.x1, p.y1]),
                         right.xy - np.column_stack([p.x2, p.y2])])
    a_p = np.concatenate([d1, right.d_point], axis=1)  # (N, 4, 3)
    a_t = np.zeros((n, 4, 5))
    a_t[:, 2:, 0:2] = right.d_centre[:, :, 1:3]
    a_t[:, 2:, 2:] = right.d_angles
    return v, a_p, a_t


def _reduced(a_p: np.ndarray, a_t: np.ndarray, v: np.ndarray, w: np.ndarray
             ) -> tuple[np.ndarray, ...]:
    wp = w[:, None, None]
    n_pp = np.swapaxes(a_p, 1, 2) @ (wp * a_p)
    n_pt = np.swapaxes(a_p, 1, 2) @ (wp * a_t)  # (N, 3, 5)
    n_tt = (np.swapaxes(a_t, 1, 2) @ (wp * a_t)).sum(axis=0)
    l_p = -np.einsum("nij,ni->nj", a_p, w[:, None] * v)
    l_t = -np.einsum("nij,ni->j", a_t, w[:, None] * v)
    inv_pp = np.linalg.inv(n_pp)
    s = n_tt - (np.swapaxes(n_pt, 1, 2) @ inv_pp @ n_pt).sum(axis=0)
    r = l_t - np.einsum("nji,nj->i", n_pt, np.einsum("nij,nj->ni", inv_pp, l_p))
    return inv_pp, n_pt, s, r, l_p


def fit_collinearity(p: CheckedPair, *, sigma0: float | None = None, tol: float = 1e-10,
                     max_iter: int = 50, start: Any = None,
                     warnings: tuple[str, ...] = ()) -> OrientResult:
    """The collinearity criterion on a checked pair, as an ``OrientResult``."""
    n = len(p.x1)
    w = np.ones(n) if p.sigma is None else 1.0 / np.asarray(p.sigma, float) ** 2
    t = solve_coplanarity(p.x1, p.y1, p.x2, p.y2, focal=p.c, bx=p.bx, sigma=p.sigma,
                          start=start, tol=tol, max_iter=max_iter).totals
    inter = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, t)
    pts = np.column_stack([inter.X, inter.Y, inter.Z])
    converged = False
    k = 0
    for k in range(1, max_iter + 1):  # noqa: B007
        v, a_p, a_t = _normal(p, t, pts, w)
        inv_pp, n_pt, s, r, l_p = _reduced(a_p, a_t, v, w)
        dt = np.linalg.solve(s, r)
        dp = np.einsum("nij,nj->ni", inv_pp, l_p - n_pt @ dt)
        t = t + dt
        pts = pts + dp
        step = max(abs(dt[0]) / p.bx, abs(dt[1]) / p.bx, *np.abs(dt[2:]),
                   float(np.abs(dp).max()) / p.bx)
        if not np.all(np.isfinite(t)):
            break
        if step < tol:
            converged = True
            break
    v, a_p, a_t = _normal(p, t, pts, w)
    inv_pp, n_pt, s, _, _ = _reduced(a_p, a_t, v, w)
    q_t = np.linalg.inv(s)
    g = inv_pp @ n_pt  # (N, 3, 5)
    q_p = inv_pp + g @ q_t @ np.swapaxes(g, 1, 2)
    vtpv = float((w[:, None] * v * v).sum())
    m0 = float(np.sqrt(vtpv / (n - 5))) if n > 5 else None
    s0 = sigma0 if sigma0 is not None else m0
    rows = []
    for i in range(n):
        rows.append({"point": p.points[i], "vx1": float(v[i, 0]), "vy1": float(v[i, 1]),
                     "vx2": float(v[i, 2]), "vy2": float(v[i, 3]),
                     "v_rms": float(np.sqrt(np.mean(v[i] ** 2)))})
    weighted = p.sigma is not None
    rms = {"x1": v[:, 0], "y1": v[:, 1], "x2": v[:, 2], "y2": v[:, 3], "all": v.ravel()}
    fit = Fit(m0=m0, sigma0=s0, sigma0_source=None if s0 is None else (
        "a priori" if sigma0 is not None else "a posteriori"),
        weighting="sigma" if weighted else "unit",
        m0_unit=("1 (ratio to the image-coordinate sigma)" if weighted else
                 f"{p.unit} (image coordinate)"),
        residuals=tuple(rows),
        extra={"image_rms": {k2: float(np.sqrt(np.mean(a ** 2))) for k2, a in rms.items()}})
    error = None if converged else (
        f"did not converge in {max_iter} iterations (collinearity criterion); check the "
        "point identifications and the focal length, or raise --max-iter")
    inter = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, t)
    point_std = None
    if s0 is not None:
        point_std = s0 * np.sqrt(np.clip(np.diagonal(q_p, axis1=1, axis2=2), 0.0, None))
    return OrientResult(p.name, p.source, n, p.c, p.bx, p.unit, t, q_t, None, converged,
                        k, tol, max_iter, (), error, p.points, p.lines, pts[:, 0], pts[:, 1],
                        pts[:, 2], -inter.pY, None, criterion="collinearity", fit=fit,
                        point_std=point_std, warnings=warnings)


def normal_gradient(p: CheckedPair, t: np.ndarray, pts: np.ndarray, w: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """A^T W v of the bundle at (t, pts): the gradient of (1/2) v^T W v with respect to
    the unknowns (totals, then X, Y, Z of every point; zero at the solution), and the
    design matrix A (4N, 5 + 3N) = d v / d unknowns (rows point by point x1, y1, x2, y2)."""
    v, a_p, a_t = _normal(p, t, pts, w)
    n = len(pts)
    a = np.zeros((n, 4, 5 + 3 * n))
    a[:, :, :5] = a_t
    for i in range(n):
        a[i, :, 5 + 3 * i:8 + 3 * i] = a_p[i]
    design = a.reshape(4 * n, -1)
    return design.T @ (np.repeat(w, 4) * v.ravel()), design
