"""How one model of a strip moves with its image coordinates: d q_k / d obs_k.

q_k = (by, bz, omega, phi, kappa, X_1, Y_1, Z_1, ...): the model's relative orientation
and its model points (Kraus system, ``roorient.relative.rays``), functions of the four
image coordinates (x1, y1, x2, y2) of each of its points.  The columns of every
Jacobian here are point by point (x1, y1, x2, y2); its rows are q_k.

* ``model_jacobian`` (the parallax criterion): the implicit derivative of the weighted
  least squares of the y-parallaxes p_Y, d theta = -(J^T W J)^-1 J^T W G d obs with
  J = d p_Y / d theta, G = d p_Y / d obs, W = 1 / sigma_pY^2; the points follow as
  d X = (dX / d theta) d theta + (dX / d obs) d obs.  The derivatives are central
  differences of the one intersection of rays (``roorient.relative.rays.intersect``;
  vectorised: a point's p_Y and X depend only on its own four coordinates and theta).
* ``pair_jacobian`` (coplanarity, collinearity): central differences of the criterion's
  whole solution, re-solved from the solution for every coordinate.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from roorient.relative.rays import intersect


def _parallax_and_points(obs: np.ndarray, c: float, bx: float, theta: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """p_Y (n,) and X, Y, Z (n, 3) of obs (n, 4) = x1, y1, x2, y2 at the totals theta."""
    i = intersect(obs[:, 0], obs[:, 1], obs[:, 2], obs[:, 3], c, bx, theta)
    return i.pY, np.column_stack([i.X, i.Y, i.Z])


def model_jacobian(obs: np.ndarray, c: float, bx: float, theta: np.ndarray,
                   sigma: np.ndarray) -> np.ndarray:
    """d q_k / d obs_k, shape (5 + 3n, 4n); obs_k ordered point by point (x1, y1, x2, y2)."""
    n = len(obs)
    th_step = np.array([1e-6 * bx, 1e-6 * bx, 1e-7, 1e-7, 1e-7])
    j_py = np.empty((n, 5))
    j_x = np.empty((n, 3, 5))
    for j in range(5):
        up, dn = theta.copy(), theta.copy()
        up[j] += th_step[j]
        dn[j] -= th_step[j]
        pu, xu = _parallax_and_points(obs, c, bx, up)
        pd, xd = _parallax_and_points(obs, c, bx, dn)
        j_py[:, j] = (pu - pd) / (2 * th_step[j])
        j_x[:, :, j] = (xu - xd) / (2 * th_step[j])
    h = 1e-6 * c
    g_py = np.empty((n, 4))
    g_x = np.empty((n, 3, 4))
    for j in range(4):
        up, dn = obs.copy(), obs.copy()
        up[:, j] += h
        dn[:, j] -= h
        pu, xu = _parallax_and_points(up, c, bx, theta)
        pd, xd = _parallax_and_points(dn, c, bx, theta)
        g_py[:, j] = (pu - pd) / (2 * h)
        g_x[:, :, j] = (xu - xd) / (2 * h)
    w = 1.0 / (sigma**2 * np.sum(g_py**2, axis=1))  # orient's weights 1 / sigma_pY^2
    g_full = np.zeros((n, 4 * n))
    for i in range(n):
        g_full[i, 4 * i:4 * i + 4] = g_py[i]
    n_mat = j_py.T @ (j_py * w[:, None])
    dtheta = -np.linalg.solve(n_mat, j_py.T @ (w[:, None] * g_full))  # (5, 4n)
    out = np.zeros((5 + 3 * n, 4 * n))
    out[:5] = dtheta
    for i in range(n):
        rows = slice(5 + 3 * i, 8 + 3 * i)
        out[rows] = j_x[i] @ dtheta
        out[rows, 4 * i:4 * i + 4] += g_x[i]
    return out


def pair_jacobian(solve: Callable[[np.ndarray], np.ndarray], obs: np.ndarray, c: float
                  ) -> np.ndarray:
    """d q_k / d obs_k by central differences of ``solve`` (obs_k (n, 4) -> q_k, any
    criterion); shape (5 + 3n, 4n), columns point by point (x1, y1, x2, y2)."""
    h = 1e-6 * c
    n = len(obs)
    cols = []
    for i in range(n):
        for j in range(4):
            up, dn = obs.copy(), obs.copy()
            up[i, j] += h
            dn[i, j] -= h
            cols.append((solve(up) - solve(dn)) / (2 * h))
    return np.column_stack(cols).reshape(-1, 4 * n)
