"""Every tie point's rays checked on their own, with the photos held where a robust
adjustment put them: data snooping of one point's intersection.

Why (``roorient.bundle.robust``): IRLS weighs every image point at once from the first,
least-squares, solution, where a blunder has spread into the other rays of its point.
On a point seen on three photos of one strip the x-coordinates' redundancy numbers are
small (about 0.17) and their residuals strongly correlated, and the weight function
then sometimes pushes out a good ray and keeps the blunder: the point is left on two
rays, whose x along the base nobody checks, and its error grows by metres (1.3 m in a
3 x 8 block with 5 % mismatches).  With the photos of the robust solution (which the
blunders no longer distort) each point is a small adjustment of its own, where the
largest test points at the blunder.

For every point k whose coordinates are all unknowns (tie and check points; control
keeps the decisions of IRLS), from all its rays S:

1. intersect k from S with the photos fixed (Gauss-Newton on the collinearity
   equations, ``roorient.collinearity``, from the robust solution's coordinates);
2. the residuals v = computed - observed, the redundancy numbers r = 1 - p a Q_k a^T
   (Q_k = (sum A_p^T P A_p)^-1, the point's own 3 x 3 block: the photos' uncertainty
   is left out, so the tests are a little smaller than the bundle's) and the tests
   w = v sqrt(p) / (s sqrt(r)) of every coordinate;
3. if the largest |w| is over the critical value, leave out the ray with the largest
   test of its image point (x and y together) and every ray the tests cannot tell from
   it, and go to 1.

All points are done at once (arrays over the rays), at most as many rounds as the most
rays a point has.
"""

from __future__ import annotations

import numpy as np

from roorient.bundle.block import Block
from roorient.bundle.normals import group_sum
from roorient.collinearity import project, rotations
from roorient.stats import UNCONTROLLED_R

#: residuals correlated by more than this: a blunder in one cannot be told from one in
#: the other (the x of a point on three photos of one strip: 0.99 and more)
TIED = 0.95
#: Gauss-Newton steps of each intersection (from the robust solution: converged in 2-3)
STEPS = 4


def local_check(b: Block, angles: np.ndarray, centres: np.ndarray, xyz: np.ndarray,
                scale: float, critical: float) -> np.ndarray:
    """(n,) bool: the image points the check rejects; those of points with a known
    coordinate are False (see the module docstring)."""
    n_pts = len(b.points)
    own = checked(b)
    live = own[b.point].copy()  # the rays still in their point's intersection
    out = np.zeros(len(b.photo), bool)
    m, dm = rotations(angles)
    x = np.array(xyz, float)
    p = 1.0 / b.sigma ** 2
    for _ in range(int(np.bincount(b.point, minlength=n_pts).max()) + 1):
        rays = np.bincount(b.point[live], minlength=n_pts)
        todo = rays >= 2
        sel = live & todo[b.point]
        if not sel.any():
            break
        pt = b.point[sel]
        for _ in range(STEPS):
            a, v, pa, nn = _intersection(b, m, dm, centres, x, sel, p[sel], n_pts)
            rhs = group_sum(pt, -np.einsum("nij,ni->nj", pa, v), n_pts)
            # pinv: two rays that happen to be parallel give no LinAlgError
            x[todo] += (np.linalg.pinv(nn[todo], hermitian=True) @ rhs[todo][:, :, None]
                        )[:, :, 0]
        a, v, _, nn = _intersection(b, m, dm, centres, x, sel, p[sel], n_pts)
        nn[~todo] = np.eye(3)
        q = np.linalg.pinv(nn, hermitian=True)
        r = 1.0 - p[sel][:, None] * np.einsum("nij,njk,nik->ni", a, q[pt], a)
        with np.errstate(divide="ignore", invalid="ignore"):
            wc = np.where(r > UNCONTROLLED_R, np.abs(v) * np.sqrt(p[sel])[:, None]
                          / (scale * np.sqrt(np.clip(r, 0.0, 1.0))), 0.0)
        w = wc.max(axis=1)
        worst = np.full(n_pts, -1.0)
        np.maximum.at(worst, pt, w)
        over = worst > critical
        if not over.any():
            break
        drop = np.zeros(len(b.photo), bool)
        rows = np.flatnonzero(sel)
        for k in np.flatnonzero(over):
            at = np.flatnonzero(pt == k)
            drop[rows[at[_suspects(a[at], q[k], p[sel][at], v[at], wc[at])]]] = True
        live &= ~drop
        out |= drop
    return out


def _intersection(b: Block, m: np.ndarray, dm: np.ndarray, centres: np.ndarray,
                  x: np.ndarray, sel: np.ndarray, p: np.ndarray, n_pts: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rays ``sel`` at the points ``x`` (photos fixed): their design A_p (n, 2, 3),
    residuals v = computed - observed (n, 2), P A_p with the weights ``p`` (n,), and each
    point's normal matrix sum A_p^T P A_p (P, 3, 3)."""
    ph, pt = b.photo[sel], b.point[sel]
    pr = project(m[ph], dm[ph], centres[ph], x[pt], b.c)
    a = pr.d_point
    v = pr.xy - b.xy[sel]
    pa = p[:, None, None] * a
    return a, v, pa, group_sum(pt, np.swapaxes(a, 1, 2) @ pa, n_pts)


def checked(b: Block) -> np.ndarray:
    """(P,) bool: the points the check decides: every coordinate an unknown and seen on
    three photos or more (on two, the bundle's own tests, with the photos' uncertainty,
    are the sharper ones)."""
    return ~(b.fixed.any(axis=1) | (b.known_w > 0).any(axis=1)) & (b.n_rays >= 3)


def _suspects(a: np.ndarray, q: np.ndarray, p: np.ndarray, v: np.ndarray,
              w: np.ndarray) -> np.ndarray:
    """The rays (indices into a point's rays) to leave out: the one with the largest
    test of the image point, T = v^T Q_vv^-1 v over its x and y (its 2 x 2 block of
    Q_vv = P^-1 - A Q_k A^T, a pseudo-inverse where a coordinate is not checked:
    mismatches move both coordinates, and T weighs them together), and every ray with a
    coordinate whose residual is correlated by more than ``TIED`` with the largest test
    of that ray (the tests cannot tell them apart)."""
    n = len(a)
    aa = a.reshape(2 * n, 3)
    qvv = np.diag(np.repeat(1.0 / p, 2)) - aa @ q @ aa.T
    t = np.array([v[i] @ np.linalg.pinv(qvv[2 * i:2 * i + 2, 2 * i:2 * i + 2], rcond=1e-6,
                                        hermitian=True) @ v[i] for i in range(n)])
    i = int(np.argmax(t))
    k = 2 * i + int(np.argmax(np.abs(w[i])))
    d = np.sqrt(np.clip(np.diag(qvv), 1e-300, None))
    rho = np.abs(qvv[k]) / (d[k] * d)
    return np.unique(np.concatenate([[i], np.flatnonzero(rho > TIED) // 2]))
