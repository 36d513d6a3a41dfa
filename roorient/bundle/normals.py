"""The bundle's normal equations in their sparse structure, reduced to the photos.

Unknowns: 6 elements of every photo (X_C, Y_C, Z_C, omega, phi, kappa) and 3
coordinates of every point.  Observations: the image coordinates (design blocks
A_c (2 x 6) on the photo, A_p (2 x 3) on the point, ``roorient.collinearity``), the
control coordinates (on the point) and the measured camera centres (on the photo),
all with diagonal weights.  Linearised, v = A dx + v0 (v0 = computed - observed at the
approximations), so the normal equations are N dx = -A^T P v0 with

    N = [[U, W], [W^T, V]],  U block diagonal by photo (6 x 6),
                               V block diagonal by point (3 x 3).

Elimination of the points (Schur complement; Triggs et al. 2000, "Bundle adjustment:
a modern synthesis", sec. 6.1):

    S = U - W V^-1 W^T,  S dc = b_c - W V^-1 b_p,  dp = V^-1 (b_p - W^T dc).

Datum without control (a free network): 7 inner constraints E^T dp = 0 over the
points (translation, rotation, scale about their centroid: the minimum trace of the
points' covariance) enter as Lagrange multipliers; they are 7 more unknowns of the
reduced system with U = 0 and W_k = E_k^T for point k, so that the same elimination
gives the bordered system and its inverse gives the covariance in that datum.

Fixed coordinates (control without sigmas, held error-free) have no column: their
derivatives are zero, their V diagonal is 1 and their covariance 0.

The covariance is formed in blocks, never as one dense matrix of every unknown:
Q_cc = S^-1 (the photos, dense: 6 x 6 per pair of photos), and for each point and each
observation the blocks Q_pp,k = V_k^-1 + G_k^T S^-1 G_k and Q_cp,jk = -S^-1_j. G_k with
G_k = W_k V_k^-1 (only the rows of the photos that see point k).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def group_sum(index: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    """sum of ``values`` rows by ``index`` (n groups): np.add.at, by np.bincount per
    column (many times faster for small blocks)."""
    flat = values.reshape(len(values), -1)
    out = np.empty((n, flat.shape[1]))
    for j in range(flat.shape[1]):
        out[:, j] = np.bincount(index, weights=flat[:, j], minlength=n)
    return out.reshape((n, *values.shape[1:]))


@dataclass(frozen=True)
class Structure:
    """Who sees what: the observations by photo and point, and the pairs of observations
    of one point (everything the reduced system and its covariance blocks need)."""

    photo: np.ndarray  # (n,) photo index of each image observation
    point: np.ndarray  # (n,) point index
    n_photos: int
    n_points: int
    pair_i: np.ndarray  # (n_pairs,) two observations of one point (every ordered pair)
    pair_j: np.ndarray


def structure(photo: np.ndarray, point: np.ndarray, n_photos: int, n_points: int
              ) -> Structure:
    order = np.argsort(point, kind="stable")
    counts = np.bincount(point, minlength=n_points)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    k_sorted = point[order]
    reps = counts[k_sorted]
    pair_i = np.repeat(order, reps)
    group_start = np.repeat(start[k_sorted], reps)
    offs = np.arange(len(pair_i)) - np.repeat(np.cumsum(reps) - reps, reps)
    pair_j = order[group_start + offs]
    return Structure(np.asarray(photo), np.asarray(point), n_photos, n_points,
                     pair_i, pair_j)


@dataclass(frozen=True)
class Extra:
    """Observations of the unknowns themselves, with diagonal weights (0: none)."""

    point_w: np.ndarray  # (P, 3) weights of the control coordinates
    point_v0: np.ndarray  # (P, 3) computed - observed
    photo_w: np.ndarray  # (K, 3) weights of the measured centres
    photo_v0: np.ndarray  # (K, 3)
    fixed: np.ndarray  # (P, 3) bool: coordinates held fixed (no unknown)
    datum: np.ndarray | None  # (P, 3, 7) inner constraints E_k, or None


@dataclass(frozen=True)
class Reduced:
    """The normal equations reduced to the photos (and the datum's multipliers)."""

    s: np.ndarray  # (6K + d, 6K + d)
    rhs: np.ndarray  # (6K + d,)
    v_inv: np.ndarray  # (P, 3, 3)
    y: np.ndarray  # (n, 6, 3): W_i V_k^-1 of each observation
    b_p: np.ndarray  # (P, 3)
    w_obs: np.ndarray  # (n, 6, 3): W_i = A_c^T P A_p
    e_v: np.ndarray | None  # (P, 7, 3): E_k^T V_k^-1


def reduce(st: Structure, a_c: np.ndarray, a_p: np.ndarray, v0: np.ndarray,
           p: np.ndarray, ex: Extra) -> Reduced:
    """Form U, V, W and eliminate the points; ``a_c`` (n, 2, 6), ``a_p`` (n, 2, 3),
    ``v0`` and ``p`` (n, 2)."""
    k, n_pts = st.n_photos, st.n_points
    free = ~ex.fixed
    a_p = a_p * free[st.point][:, None, :]
    pa_c = p[:, :, None] * a_c
    pa_p = p[:, :, None] * a_p
    u = group_sum(st.photo, np.swapaxes(a_c, 1, 2) @ pa_c, k)
    idx = np.arange(3)
    u[:, idx, idx] += ex.photo_w
    vv = group_sum(st.point, np.swapaxes(a_p, 1, 2) @ pa_p, n_pts)
    vv[:, idx, idx] += ex.point_w * free + ex.fixed
    w_obs = np.swapaxes(a_c, 1, 2) @ pa_p  # (n, 6, 3)
    b_c = group_sum(st.photo, -np.einsum("nij,ni->nj", pa_c, v0), k)
    b_c[:, :3] -= ex.photo_w * ex.photo_v0
    b_p = group_sum(st.point, -np.einsum("nij,ni->nj", pa_p, v0), n_pts)
    b_p -= ex.point_w * ex.point_v0 * free
    v_inv = np.linalg.inv(vv)
    y = w_obs @ v_inv[st.point]  # (n, 6, 3)
    s4 = group_sum(st.photo[st.pair_i] * k + st.photo[st.pair_j],
                   -(y[st.pair_i] @ np.swapaxes(w_obs[st.pair_j], 1, 2)), k * k
                   ).reshape(k, k, 6, 6)
    s4[np.arange(k), np.arange(k)] += u
    s = s4.transpose(0, 2, 1, 3).reshape(6 * k, 6 * k)
    rhs_p = np.einsum("nij,nj->ni", y, b_p[st.point])
    r_c = b_c - group_sum(st.photo, rhs_p, k)
    rhs = r_c.ravel()
    e_v = None
    if ex.datum is not None:
        e = ex.datum * free[:, :, None]
        e_v = np.swapaxes(e, 1, 2) @ v_inv  # (P, 7, 3)
        b = group_sum(st.photo, -(y @ e[st.point]), k)
        b2 = b.reshape(6 * k, 7)
        d = -(e_v @ e).sum(axis=0)
        s = np.block([[s, b2], [b2.T, d]])
        rhs = np.concatenate([rhs, -np.einsum("kij,kj->i", e_v, b_p)])
    return Reduced(s, rhs, v_inv, y, b_p, w_obs, e_v)


def solve_step(st: Structure, red: Reduced) -> tuple[np.ndarray, np.ndarray]:
    """The increments of the photos (K, 6) and the points (P, 3)."""
    k = st.n_photos
    x = np.linalg.solve(red.s, red.rhs)
    dc = x[:6 * k].reshape(k, 6)
    t = red.b_p - group_sum(st.point, np.einsum("nji,nj->ni", red.w_obs, dc[st.photo]),
                            st.n_points)
    dp = np.einsum("kij,kj->ki", red.v_inv, t)
    if red.e_v is not None:
        dp -= np.einsum("kji,j->ki", red.e_v, x[6 * k:])
    return dc, dp


@dataclass(frozen=True)
class Cofactors:
    """The blocks of Q = N^-1 that the precision and the statistics need."""

    photos: np.ndarray  # (K, K, 6, 6) Q_cc, every pair of photos
    points: np.ndarray  # (P, 3, 3) Q_pp,k
    obs_cp: np.ndarray  # (n, 6, 3) Q_cp of each observation's photo and point

    @property
    def photo_diag(self) -> np.ndarray:
        """(K, 6, 6): the cofactor block of every photo with itself."""
        k = self.photos.shape[0]
        return self.photos[np.arange(k), np.arange(k)]

    def photo_pair(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """(m, 6, 6): the cofactor blocks Q_cc[i, j] of photos that see a common point
        (the only pairs the statistics need)."""
        return self.photos[i, j]


def cofactors(st: Structure, red: Reduced, fixed: np.ndarray) -> Cofactors:
    """The covariance blocks (see the module docstring); fixed coordinates get 0."""
    k = st.n_photos
    s_inv = np.linalg.inv(red.s)
    q_cc = s_inv[:6 * k, :6 * k].reshape(k, 6, k, 6).transpose(0, 2, 1, 3)
    pi, pj = st.pair_i, st.pair_j
    blocks = q_cc[st.photo[pi], st.photo[pj]]  # (n_pairs, 6, 6)
    # Q_cp of observation i (its photo, its point): -sum_j S^-1[photo_i, photo_j] Y_j
    qcp = -group_sum(pi, blocks @ red.y[pj], len(st.photo))
    g_qg = group_sum(st.point[pi], np.swapaxes(red.y[pi], 1, 2) @ blocks @ red.y[pj],
                     st.n_points)
    if red.e_v is not None:
        s_cl = s_inv[:6 * k, 6 * k:].reshape(k, 6, -1)  # (K, 6, 7)
        s_ll = s_inv[6 * k:, 6 * k:]
        ev = red.e_v[st.point]  # (n, 7, 3)
        qcp -= s_cl[st.photo] @ ev
        cross = np.swapaxes(red.y, 1, 2) @ s_cl[st.photo] @ ev  # (n, 3, 3)
        g_qg += group_sum(st.point, cross + np.swapaxes(cross, 1, 2), st.n_points)
        g_qg += np.swapaxes(red.e_v, 1, 2) @ s_ll @ red.e_v
    q_pp = red.v_inv + g_qg
    free = ~fixed
    q_pp = q_pp * free[:, :, None] * free[:, None, :]
    qcp = qcp * free[st.point][:, None, :]
    return Cofactors(q_cc, q_pp, qcp)


def inner_constraints(xyz: np.ndarray) -> np.ndarray:
    """E_k (P, 3, 7) of the minimum-trace datum over the points: shifts, rotations about
    the centroid and the scale, of the centred coordinates scaled to a unit rms."""
    c = xyz - xyz.mean(axis=0)
    c = c / max(float(np.sqrt(np.mean(np.sum(c * c, axis=1)))), 1e-300)
    e = np.zeros((len(xyz), 3, 7))
    e[:, :, :3] = np.eye(3)
    x, y, z = c[:, 0], c[:, 1], c[:, 2]
    zero = np.zeros_like(x)
    e[:, :, 3] = np.column_stack([zero, -z, y])
    e[:, :, 4] = np.column_stack([z, zero, -x])
    e[:, :, 5] = np.column_stack([-y, x, zero])
    e[:, :, 6] = c
    return e
