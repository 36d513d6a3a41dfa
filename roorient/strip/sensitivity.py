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
* ``coplanarity_jacobian`` and ``collinearity_jacobian``: the same implicit derivative of
  each criterion's own solution, from the condition that defines it, g(x, obs) = 0
  (coplanarity: sum_i J_i f_i / n_i^2 = 0, the Gauss-Newton fixed point of its
  normalised determinants; collinearity: A^T W v = 0, its normal equations), so
  d x = -(d g / d x)^-1 (d g / d obs) d obs without re-solving.  d g / d x is a central
  difference of g (it holds the residuals' second-order terms, so the derivative is that
  of the solution itself); d g / d obs is a central difference of each point's own term
  (coplanarity) or exactly -A^T W (collinearity).
"""

from __future__ import annotations

import numpy as np

from roorient.relative.collinearity import normal_gradient
from roorient.relative.coplanarity import condition_terms
from roorient.relative.rays import CheckedPair, intersect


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
    return _with_points(dtheta, j_x, g_x)


def _with_points(dtheta: np.ndarray, j_x: np.ndarray, g_x: np.ndarray) -> np.ndarray:
    """(5 + 3n, 4n): d theta, then each intersected point's dX = (dX/d theta) d theta +
    (dX / d its own obs)."""
    n = len(j_x)
    out = np.zeros((5 + 3 * n, 4 * n))
    out[:5] = dtheta
    for i in range(n):
        rows = slice(5 + 3 * i, 8 + 3 * i)
        out[rows] = j_x[i] @ dtheta
        out[rows, 4 * i:4 * i + 4] += g_x[i]
    return out


def _steps(bx: float) -> np.ndarray:
    return np.array([1e-6 * bx, 1e-6 * bx, 1e-7, 1e-7, 1e-7])


def _point_derivatives(obs: np.ndarray, c: float, bx: float, theta: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """d X / d theta (n, 3, 5) and d X / d obs (n, 3, 4) of the intersected points."""
    n = len(obs)
    st = _steps(bx)
    j_x, g_x = np.empty((n, 3, 5)), np.empty((n, 3, 4))
    for j in range(5):
        up, dn = theta.copy(), theta.copy()
        up[j] += st[j]
        dn[j] -= st[j]
        j_x[:, :, j] = (_parallax_and_points(obs, c, bx, up)[1]
                        - _parallax_and_points(obs, c, bx, dn)[1]) / (2 * st[j])
    h = 1e-6 * c
    for j in range(4):
        up, dn = obs.copy(), obs.copy()
        up[:, j] += h
        dn[:, j] -= h
        g_x[:, :, j] = (_parallax_and_points(up, c, bx, theta)[1]
                        - _parallax_and_points(dn, c, bx, theta)[1]) / (2 * h)
    return j_x, g_x


def coplanarity_jacobian(obs: np.ndarray, c: float, bx: float, theta: np.ndarray,
                         sigma: np.ndarray | None) -> np.ndarray:
    """d q_k / d obs_k of the coplanarity criterion (``fit_coplanarity``: the raw
    determinant, or normalised by sigma |grad f| with a sigma), implicit (module
    docstring); shape (5 + 3n, 4n), the points those of the intersection."""
    n = len(obs)

    def terms(o: np.ndarray, t: np.ndarray) -> np.ndarray:
        f, jac, norm = condition_terms(o[:, 0], o[:, 1], o[:, 2], o[:, 3], c, bx, t, sigma,
                                       raw=True)
        return jac * (f / norm**2)[:, None]  # (n, 5): each point's term of g

    st = _steps(bx)
    g_t = np.empty((5, 5))
    for j in range(5):
        up, dn = theta.copy(), theta.copy()
        up[j] += st[j]
        dn[j] -= st[j]
        g_t[:, j] = (terms(obs, up).sum(axis=0) - terms(obs, dn).sum(axis=0)) / (2 * st[j])
    h = 1e-6 * c
    g_o = np.empty((5, n, 4))
    for j in range(4):
        up, dn = obs.copy(), obs.copy()
        up[:, j] += h
        dn[:, j] -= h
        g_o[:, :, j] = ((terms(up, theta) - terms(dn, theta)) / (2 * h)).T
    dtheta = -np.linalg.solve(g_t, g_o.reshape(5, 4 * n))
    return _with_points(dtheta, *_point_derivatives(obs, c, bx, theta))


def collinearity_jacobian(obs: np.ndarray, c: float, bx: float, theta: np.ndarray,
                          xyz: np.ndarray, sigma: np.ndarray | None) -> np.ndarray:
    """d q_k / d obs_k of the collinearity bundle (``fit_collinearity``; unknowns theta and
    the points ``xyz`` (n, 3), weights 1 / sigma^2), implicit: d x = H^-1 A^T W d obs with
    H = d (A^T W v) / d x (module docstring); shape (5 + 3n, 4n)."""
    n = len(obs)
    w = np.ones(n) if sigma is None else 1.0 / np.asarray(sigma, float) ** 2
    pair = CheckedPair("", None, tuple(str(i) for i in range(n)), (), obs[:, 0], obs[:, 1],
                       obs[:, 2], obs[:, 3], sigma, c, bx, "")
    x0 = np.concatenate([theta, np.asarray(xyz, float).ravel()])
    steps = np.concatenate([_steps(bx), np.full(3 * n, 1e-6 * bx)])
    hess = np.empty((len(x0), len(x0)))
    for j in range(len(x0)):
        up, dn = x0.copy(), x0.copy()
        up[j] += steps[j]
        dn[j] -= steps[j]
        gu = normal_gradient(pair, up[:5], up[5:].reshape(-1, 3), w)[0]
        gd = normal_gradient(pair, dn[:5], dn[5:].reshape(-1, 3), w)[0]
        hess[:, j] = (gu - gd) / (2 * steps[j])
    a = normal_gradient(pair, theta, x0[5:].reshape(-1, 3), w)[1]
    out: np.ndarray = np.linalg.solve(hess, a.T * np.repeat(w, 4)[None, :])
    return out
