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

Datum over the photos instead (``photo_constraints``): the same 7 constraints over the
projection centres (E_j^T dc_j summed over the photos, the angles' rows zero: the minimum
trace of the centres' covariance); the border is then E itself (W = 0, D = 0).

The reduced system is kept in its sparse structure (``roorient.bundle.factor``: the
6 x 6 blocks of the photo pairs that share a point, ordered into a band, factored by
blocks), and the covariance is formed in blocks, never as one dense matrix of every
unknown: Q_cc = S^-1 only on the factor's pattern (the selected inverse: every pair of
photos that see a common point), and for each point and each observation the blocks
Q_pp,k = V_k^-1 + G_k^T S^-1 G_k and Q_cp,jk = -S^-1_j. G_k with G_k = W_k V_k^-1 (only
the rows of the photos that see point k).  The full covariance of chosen photos and
points (``Cofactors.covariance``) solves the factor for their columns only.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from roorient.bundle.factor import ReducedSystem, SelectedInverse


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

    @cached_property
    def photo_pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The pairs of photos that share a point (a, b: every ordered pair, a = b for
        every photo), the pair of each pair of observations and of each photo with
        itself."""
        k = self.n_photos
        key = np.concatenate([self.photo[self.pair_i] * k + self.photo[self.pair_j],
                              np.arange(k) * (k + 1)])
        uniq, inv = np.unique(key, return_inverse=True)
        inv = inv.ravel()
        return uniq // k, uniq % k, inv[:len(self.pair_i)], inv[len(self.pair_i):]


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
    photo_datum: np.ndarray | None = None  # (K, 6, 7) inner constraints over the centres


@dataclass(frozen=True)
class Reduced:
    """The normal equations reduced to the photos (and the datum's multipliers)."""

    s: ReducedSystem  # (6K + d)^2 by its blocks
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
    pa, pb, pair_of, diag_of = st.photo_pairs
    blocks = group_sum(pair_of, -(y[st.pair_i] @ np.swapaxes(w_obs[st.pair_j], 1, 2)),
                       len(pa))
    blocks[diag_of] += u
    rhs_p = np.einsum("nij,nj->ni", y, b_p[st.point])
    r_c = b_c - group_sum(st.photo, rhs_p, k)
    rhs = r_c.ravel()
    e_v = None
    border, d = np.zeros((k, 6, 0)), np.zeros((0, 0))
    if ex.datum is not None:
        e = ex.datum * free[:, :, None]
        e_v = np.swapaxes(e, 1, 2) @ v_inv  # (P, 7, 3)
        border = group_sum(st.photo, -(y @ e[st.point]), k)
        d = -(e_v @ e).sum(axis=0)
        rhs = np.concatenate([rhs, -np.einsum("kij,kj->i", e_v, b_p)])
    elif ex.photo_datum is not None:
        border, d = ex.photo_datum, np.zeros((7, 7))
        rhs = np.concatenate([rhs, np.zeros(7)])
    s = ReducedSystem(k, pa, pb, blocks, border, d)
    return Reduced(s, rhs, v_inv, y, b_p, w_obs, e_v)


def solve_step(st: Structure, red: Reduced) -> tuple[np.ndarray, np.ndarray]:
    """The increments of the photos (K, 6) and the points (P, 3)."""
    k = st.n_photos
    x = red.s.factor.solve(red.rhs)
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

    photo_blocks: SelectedInverse  # Q_cc on the pairs of photos that share a point
    points: np.ndarray  # (P, 3, 3) Q_pp,k
    obs_cp: np.ndarray  # (n, 6, 3) Q_cp of each observation's photo and point
    st: Structure
    red: Reduced
    fixed: np.ndarray  # (P, 3)

    @property
    def photo_diag(self) -> np.ndarray:
        """(K, 6, 6): the cofactor block of every photo with itself."""
        return self.photo_blocks.photo_diag

    def photo_pair(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """(m, 6, 6): the cofactor blocks Q_cc[i, j] of photos that see a common point
        (the only pairs the statistics need)."""
        return self.photo_blocks.photo_pair(i, j)

    def covariance(self, photos: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The full cofactor matrix of the chosen photos (6 each: X, Y, Z, omega, phi,
        kappa) and points (3 each), in that order, with their cross blocks: the factor
        solved for their columns only, G = [I_J, Y_k] with Y_k = [W_k; E_k^T] V_k^-1,
        Q = diag(1, -1) G^T M^-1 G diag(1, -1) + diag(0, V_k^-1).  Fixed coordinates 0."""
        st, red = self.st, self.red
        k, d = st.n_photos, red.s.d
        photos, points = np.asarray(photos, int), np.asarray(points, int)
        nj, nk = len(photos), len(points)
        g = np.zeros((6 * k + d, 6 * nj + 3 * nk))
        for c, j in enumerate(photos):
            g[6 * j:6 * j + 6, 6 * c:6 * c + 6] = np.eye(6)
        for c, kp in enumerate(points):
            cols = slice(6 * nj + 3 * c, 6 * nj + 3 * c + 3)
            for i in np.flatnonzero(st.point == kp):
                g[6 * st.photo[i]:6 * st.photo[i] + 6, cols] += red.y[i]
            if red.e_v is not None:
                g[6 * k:, cols] = red.e_v[kp]
        q = g.T @ red.s.factor.solve(g)
        sign = np.concatenate([np.ones(6 * nj), -np.ones(3 * nk)])
        q = sign[:, None] * q * sign[None, :]
        for c, kp in enumerate(points):
            q[6 * nj + 3 * c:6 * nj + 3 * c + 3, 6 * nj + 3 * c:6 * nj + 3 * c + 3] += \
                red.v_inv[kp]
        free = np.concatenate([np.ones(6 * nj, bool), ~self.fixed[points].ravel()])
        q = 0.5 * (q + q.T)
        return q * free[:, None] * free[None, :]


def cofactors(st: Structure, red: Reduced, fixed: np.ndarray) -> Cofactors:
    """The covariance blocks (see the module docstring); fixed coordinates get 0."""
    z = red.s.factor.selected
    pi, pj = st.pair_i, st.pair_j
    blocks = z.photo_pair(st.photo[pi], st.photo[pj])  # (n_pairs, 6, 6)
    # Q_cp of observation i (its photo, its point): -sum_j S^-1[photo_i, photo_j] Y_j
    qcp = -group_sum(pi, blocks @ red.y[pj], len(st.photo))
    g_qg = group_sum(st.point[pi], np.swapaxes(red.y[pi], 1, 2) @ blocks @ red.y[pj],
                     st.n_points)
    if red.e_v is not None:
        s_cl = z.photo_border  # (K, 6, 7)
        s_ll = z.zbb
        ev = red.e_v[st.point]  # (n, 7, 3)
        qcp -= s_cl[st.photo] @ ev
        cross = np.swapaxes(red.y, 1, 2) @ s_cl[st.photo] @ ev  # (n, 3, 3)
        g_qg += group_sum(st.point, cross + np.swapaxes(cross, 1, 2), st.n_points)
        g_qg += np.swapaxes(red.e_v, 1, 2) @ s_ll @ red.e_v
    q_pp = red.v_inv + g_qg
    free = ~fixed
    q_pp = q_pp * free[:, :, None] * free[:, None, :]
    qcp = qcp * free[st.point][:, None, :]
    return Cofactors(z, q_pp, qcp, st, red, fixed)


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


def photo_constraints(centres: np.ndarray) -> np.ndarray:
    """E_j (K, 6, 7) of the minimum-trace datum over the projection centres: the
    constraints of ``inner_constraints`` on the centres' X, Y, Z, the angles' rows 0."""
    e = np.zeros((len(centres), 6, 7))
    e[:, :3] = inner_constraints(centres)
    return e
