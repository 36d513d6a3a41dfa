"""The precision of a strip: first-order propagation of every model's full covariance.

How (docs/strips.md, "How the std are propagated"):

1. Each model k has the parameters q_k = (by, bz, omega, phi, kappa, X_1, Y_1, Z_1, ...):
   its relative orientation and its model points.  They are functions of the image
   coordinates of photos k and k+1.  At the solution, the relative orientation is the
   weighted least squares of the y-parallaxes p_Y (Kraus: Y_right - Y_left of the two
   rays intersected in X and Z), so to first order
   d theta = -(J^T W J)^-1 J^T W G d obs, J = d p_Y / d theta, G = d p_Y / d obs,
   W = 1 / sigma_pY^2 (sigma_pY = sigma |d p_Y / d obs|, the weights of ``orient``);
   the points follow as d X = (dX/d theta) d theta + (dX/d obs) d obs.  J, G and the
   point derivatives are central differences of the intersection (vectorised: a point's
   p_Y and X depend only on its own four coordinates and on theta).
2. Stacking every model gives d q = D d obs over all the strip's image coordinates.  The
   stacked covariance D Sigma_obs D^T holds the correlations of the models (neighbours
   share a photo, so the same coordinates) and, within a model, those of the orientation
   with the points.
3. The chaining function F (``roorient.strip.chain.chain``: scales, projection
   centres, rotations, points) is differentiated numerically (central differences):
   Cov(F) = (dF/dq) D Sigma_obs D^T (dF/dq)^T, Sigma_obs = sigma0^2 diag(sigma_i^2).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from roorient.rotation import angles_from_matrix, rotation_matrix
from roorient.strip.chain import ModelGeometry, chain, point_index, transfer_points


def intersection(obs: np.ndarray, c: float, bx: float, theta: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """p_Y (n,) and X, Y, Z (n, 3) of the rays of obs (n, 4) = x1, y1, x2, y2 (Kraus)."""
    n = len(obs)
    u1 = np.column_stack([obs[:, 0], obs[:, 1], np.full(n, -c)])
    u2 = np.column_stack([obs[:, 2], obs[:, 3], np.full(n, -c)])
    r1, r2 = u1, u2 @ rotation_matrix(float(theta[2]), float(theta[3]), float(theta[4]))
    by, bz = theta[0], theta[1]
    d = r1[:, 2] * r2[:, 0] - r1[:, 0] * r2[:, 2]
    lam1 = (r2[:, 0] * bz - r2[:, 2] * bx) / d
    lam2 = (r1[:, 0] * bz - r1[:, 2] * bx) / d
    y_left = lam1 * r1[:, 1]
    y_right = by + lam2 * r2[:, 1]
    xyz = np.column_stack([lam1 * r1[:, 0], 0.5 * (y_left + y_right), lam1 * r1[:, 2]])
    return y_right - y_left, xyz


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
        pu, xu = intersection(obs, c, bx, up)
        pd, xd = intersection(obs, c, bx, dn)
        j_py[:, j] = (pu - pd) / (2 * th_step[j])
        j_x[:, :, j] = (xu - xd) / (2 * th_step[j])
    h = 1e-6 * c
    g_py = np.empty((n, 4))
    g_x = np.empty((n, 3, 4))
    for j in range(4):
        up, dn = obs.copy(), obs.copy()
        up[:, j] += h
        dn[:, j] -= h
        pu, xu = intersection(up, c, bx, theta)
        pd, xd = intersection(dn, c, bx, theta)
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


def outputs(models: tuple[ModelGeometry, ...], q: np.ndarray) -> np.ndarray:
    """F(q): scales, then per photo X, Y, Z, omega, phi, kappa, then the points' X, Y, Z."""
    ch = chain(models, q)
    ang = np.array([angles_from_matrix(m) for m in ch.rotations])
    return np.concatenate([ch.scales, np.column_stack([ch.centres, ang]).ravel(),
                           ch.xyz.ravel()])


def numeric_jacobian(f: Callable[[np.ndarray], np.ndarray], q: np.ndarray,
                     steps: np.ndarray) -> np.ndarray:
    f0 = f(q)
    out = np.empty((len(f0), len(q)))
    for j in range(len(q)):
        up, dn = q.copy(), q.copy()
        up[j] += steps[j]
        dn[j] -= steps[j]
        out[:, j] = (f(up) - f(dn)) / (2 * steps[j])
    return out


def steps_of(models: tuple[ModelGeometry, ...], q: np.ndarray) -> np.ndarray:
    """The central-difference steps of q: 1e-6 bx for lengths, 1e-7 rad for angles."""
    steps = np.empty(len(q))
    i = 0
    for m in models:
        steps[i:i + 2] = 1e-6 * m.bx
        steps[i + 2:i + 5] = 1e-7
        steps[i + 5:i + m.size] = 1e-6 * m.bx
        i += m.size
    return steps


def chain_jacobian(models: tuple[ModelGeometry, ...], q: np.ndarray) -> np.ndarray:
    """dF/dq of ``outputs``.

    A model point that is not a transfer point (not shared with the previous or the next
    model) moves nothing but its own strip coordinates, linearly: P = s_k M_k^T P_m + C_k,
    averaged over the models that hold it, so its columns are s_k M_k^T / (number of
    models) -- exactly what a central difference of that linear map gives.  Every other
    parameter (each model's five elements and the transfer points, which move the scales
    and so the rest of the strip) is differentiated numerically (central differences).
    The cost is then about (5 + 3 transfer points) chain evaluations per model instead of
    5 + 3 n.
    """
    ch = chain(models, q)
    k_models = len(models)
    f0 = outputs(models, q)
    out = np.zeros((len(f0), len(q)))
    _, index, counts = point_index(models)
    off = k_models + 6 * (k_models + 1)
    numeric: list[int] = []
    i = 0
    for k, m in enumerate(models):
        shared = set(transfer_points(models[k - 1], m)) if k > 0 else set()
        if k + 1 < k_models:
            shared |= set(transfer_points(m, models[k + 1]))
        numeric.extend(range(i, i + 5))
        lin = ch.scales[k] * ch.rotations[k]  # row c: d P / d P_m[c] = s_k (M_k^T)[:, c]
        for a, p in enumerate(m.points):
            cols = i + 5 + 3 * a
            if p in shared:
                numeric.extend(range(cols, cols + 3))
                continue
            r = off + 3 * int(index[k][a])
            out[r:r + 3, cols:cols + 3] = lin.T / counts[index[k][a]]
        i += m.size
    steps = steps_of(models, q)
    for j in numeric:
        up, dn = q.copy(), q.copy()
        up[j] += steps[j]
        dn[j] -= steps[j]
        out[:, j] = (outputs(models, up) - outputs(models, dn)) / (2 * steps[j])
    return out


def propagate(models: tuple[ModelGeometry, ...], q: np.ndarray, d_q_obs: np.ndarray,
              sigma_obs: np.ndarray) -> np.ndarray:
    """Cov(F) = (dF/dq) D Sigma_obs D^T (dF/dq)^T; sigma_obs (n_obs,) the coordinates' std."""
    t = chain_jacobian(models, q) @ d_q_obs
    ts = t * sigma_obs[None, :]
    cov: np.ndarray = ts @ ts.T
    return cov
