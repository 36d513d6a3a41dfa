"""Precision of the model points: sigma X, Y, Z of every point.

A model point P = (X, Y, Z) is the intersection of its two rays
(``roorient.relative.rays.intersect``: X and Z where the rays meet, Y the mean of the
two rays' Y), a function P(theta, u) of the five totals theta = (by, bz, omega,
phi, kappa) and of the point's four image coordinates u = (x1, y1, x2, y2).  To
first order

    C_P = J_theta C_theta J_theta^T + sigma_u^2 J_u J_u^T,

with C_theta = sigma0^2 Q_theta the covariance of the totals (the criterion's own,
propagated) and sigma_u the std of one image coordinate of that point.  Both
Jacobians are central differences of the intersection.  The small correlation
between theta and the point's own measurements (it is one of the N points that
determined theta) is neglected.  sigma_u is the image sigma of the point times the
ratio m0 (or the a priori sigma0) when the file has a sigma column; without one it
is the criterion's sigma0 turned into an image-coordinate std (see
``image_sigma``).  The collinearity bundle has the points among its unknowns and
gives C_P directly (``roorient.relative.collinearity``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.relative.rays import CheckedPair, intersect
from roorient.relative.result import OrientResult


def point_jacobians(u: list[np.ndarray], c: float, bx: float, theta: np.ndarray,
                    with_theta: bool = True) -> tuple[np.ndarray | None, np.ndarray]:
    """J_theta (N, 3, 5) and J_u (N, 3, 4) of the intersection P(theta, u) of every
    point's rays (``roorient.relative.rays.intersect``; u = [x1, y1, x2, y2], each (N,)):
    central differences, steps 1e-6 bx for by, bz, 1e-6 rad for the angles, 1e-6 c for
    the image coordinates.  J_theta is None unless ``with_theta``.  The one place these
    derivatives are taken (``roorient.absolute.model_cov`` rebuilds a model's covariance
    with them)."""
    def at(th: np.ndarray, uu: list[np.ndarray]) -> np.ndarray:
        i = intersect(uu[0], uu[1], uu[2], uu[3], c, bx, th)
        return np.column_stack([i.X, i.Y, i.Z])

    n = len(u[0])
    jt = None
    if with_theta:
        steps = np.array([1e-6 * bx, 1e-6 * bx, 1e-6, 1e-6, 1e-6])
        jt = np.empty((n, 3, 5))
        for j in range(5):
            up, dn = theta.copy(), theta.copy()
            up[j] += steps[j]
            dn[j] -= steps[j]
            jt[:, :, j] = (at(up, u) - at(dn, u)) / (2 * steps[j])
    h = 1e-6 * c
    ju = np.empty((n, 3, 4))
    for k in range(4):
        uu = [a.copy() for a in u]
        ud = [a.copy() for a in u]
        uu[k] += h
        ud[k] -= h
        ju[:, :, k] = (at(theta, uu) - at(theta, ud)) / (2 * h)
    return jt, ju


def point_covariance(p: CheckedPair, theta: np.ndarray, cov_theta: np.ndarray | None,
                     sigma_u: np.ndarray) -> np.ndarray:
    """(N, 3, 3) covariance of every model point (see the module docstring)."""
    n = len(p.x1)
    cov = np.zeros((n, 3, 3))
    jt, ju = point_jacobians([p.x1, p.y1, p.x2, p.y2], p.c, p.bx, theta,
                             with_theta=cov_theta is not None)
    if jt is not None:
        cov += jt @ cov_theta @ np.swapaxes(jt, 1, 2)
    cov += (sigma_u ** 2)[:, None, None] * (ju @ np.swapaxes(ju, 1, 2))
    return cov


def image_sigma(p: CheckedPair, sigma0: float | None, gradients: np.ndarray) -> np.ndarray | None:
    """sigma_u of every point: sigma_i * sigma0 with a sigma column, else the one image
    std that gives the condition's residuals the std sigma0 on average:
    sigma0 / rms_i |d g_i / d u_i| (``gradients`` (N, 4): of p_y or of the coplanarity
    determinant with respect to the image coordinates)."""
    if sigma0 is None:
        return None
    if p.sigma is not None:
        return np.asarray(p.sigma * sigma0, float)
    g2 = float(np.mean((gradients ** 2).sum(axis=1)))
    return np.full(len(p.x1), sigma0 / np.sqrt(g2) if g2 > 0 else np.nan)


def with_precision(res: OrientResult, p: CheckedPair, sigma_u: np.ndarray | None
                   ) -> OrientResult:
    """``res`` with ``point_std`` (N, 3) filled in (None when there is no sigma0)."""
    if sigma_u is None or not np.all(np.isfinite(res.totals)):
        return res
    cov_theta = None
    if res.cov_cofactor is not None and res.sigma0 is not None:
        cov_theta = res.cov_cofactor * res.sigma0 ** 2
    cov = point_covariance(p, res.totals, cov_theta, sigma_u)
    std = np.sqrt(np.clip(np.diagonal(cov, axis1=1, axis2=2), 0.0, None))
    return replace(res, point_std=std)
