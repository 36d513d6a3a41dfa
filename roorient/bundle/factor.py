"""The reduced camera system in its sparse structure: its ordering, its factor, its solves
and its selected inverse (``roorient.bundle.normals`` forms it).

The system M = [[S, B], [B^T, D]] has the 6 x 6 blocks S_ab of the photos that share a
point (a = b included) and, for a free network, the d = 7 bordering rows of the inner
constraints (B: 6K x 7, D: 7 x 7); d = 0 otherwise.

1. **Ordering.** The photos are renumbered by reverse Cuthill-McKee on the graph of
   photos that share a point (``order``; the photos' own order if its band is
   narrower): strips of a block come out in a narrow band.  With the band's width w
   (in photos), groups of ``bs = max(w, 2)`` consecutive photos make S block
   tridiagonal (a pair of photos sharing a point lies in one group or in two
   neighbouring ones).  Empty photos
   (identity blocks, coupled to nothing) are put in front so that every group has bs
   photos and the last one is full (a free network's datum needs two photos there:
   every leading principal block is then the system with at least two photos held,
   which is regular).
2. **Scaling.** M is scaled by its diagonal (M' = T M T, T = |diag M|^-1/2) before the
   factor and unscaled after (M^-1 = T M'^-1 T): metres and radians mixed.
3. **Factor** M = L Delta L^T by blocks, L unit lower with the blocks L_{i+1,i} and the
   border's L_{b,i}: Delta_0 = A_0, and for i = 0 .. m-2

       L_{i+1,i} = C_i Delta_i^-1,   L_{b,i} = F_i Delta_i^-1,
       Delta_{i+1} = A_{i+1} - C_i Delta_i^-1 C_i^T,
       F_{i+1} = B_{i+1} - F_i Delta_i^-1 C_i^T,   D <- D - F_i Delta_i^-1 F_i^T

   (A_i the diagonal blocks, C_i = M_{i+1,i}, F_i = M_{b,i}).  The last group and the
   border form the last pivot P = [[Delta_{m-1}, F_{m-1}^T], [F_{m-1}, D]], inverted
   densely: for a free network S is singular (the datum defect) and only P with its
   border is regular.  One group (a small block) is the dense solve, by the same code.
4. **Selected inverse** (Takahashi, Fagan & Chin 1973): Z = M^-1 only on the pattern
   of the factor (the blocks Z_ii, Z_{i,i+1} and the border's Z_{i,b}), backwards from
   the last pivot's inverse, from Z = Delta^-1 L^-1 + (I - L^T) Z:

       Z_{i,i+1} = -L_{i+1,i}^T Z_{i+1,i+1} - L_{b,i}^T Z_{b,i+1},
       Z_{i,b}   = -L_{i+1,i}^T Z_{i+1,b}   - L_{b,i}^T Z_{bb},
       Z_ii      = Delta_i^-1 - L_{i+1,i}^T Z_{i+1,i} - L_{b,i}^T Z_{b,i}.

Time O(K bs^2 * 36) and memory O(K bs * 36) instead of O(K^3) and O(K^2).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class ReducedSystem:
    """M by its blocks: ``pair_a``/``pair_b`` (m,) every ordered pair of photos that
    share a point (a = b included), ``blocks`` (m, 6, 6) S_ab, ``border`` (K, 6, d) and
    ``d_border`` (d, d)."""

    k: int
    pair_a: np.ndarray
    pair_b: np.ndarray
    blocks: np.ndarray
    border: np.ndarray
    d_border: np.ndarray

    @property
    def d(self) -> int:
        return int(self.d_border.shape[0])

    def dense(self) -> np.ndarray:
        """M as one dense matrix (6K + d)^2: for tests and small blocks only."""
        k, d = self.k, self.d
        s4 = np.zeros((k, k, 6, 6))
        s4[self.pair_a, self.pair_b] = self.blocks
        s = s4.transpose(0, 2, 1, 3).reshape(6 * k, 6 * k)
        b2 = self.border.reshape(6 * k, d)
        return np.block([[s, b2], [b2.T, self.d_border]])

    @cached_property
    def factor(self) -> Factor:
        return factorize(self)


@dataclass(frozen=True)
class Factor:
    """The factor of a ``ReducedSystem`` (module docstring): photo j sits in group
    ``group[j]`` at offset ``offset[j]``; every group has ``bs`` photos."""

    k: int
    d: int
    bs: int
    group: np.ndarray  # (K,)
    offset: np.ndarray  # (K,)
    scale: np.ndarray  # (m, 6 bs) T of the photos, padded photos 1
    scale_b: np.ndarray  # (d,)
    delta_inv: np.ndarray  # (m - 1, n, n), n = 6 bs
    low: np.ndarray  # (m - 1, n, n) L_{i+1,i}
    low_b: np.ndarray  # (m - 1, d, n) L_{b,i}
    last_inv: np.ndarray  # (n + d, n + d) P^-1

    @property
    def m(self) -> int:
        return int(self.scale.shape[0])

    def _to_groups(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(6K + d, r) in the photos' order -> (m, n, r) by groups, (d, r), scaled."""
        r = x.shape[1]
        xg = np.zeros((self.m, self.bs, 6, r))
        xg[self.group, self.offset] = x[:6 * self.k].reshape(self.k, 6, r)
        xg = xg.reshape(self.m, 6 * self.bs, r) * self.scale[:, :, None]
        return xg, x[6 * self.k:] * self.scale_b[:, None]

    def _from_groups(self, xg: np.ndarray, xb: np.ndarray) -> np.ndarray:
        xg = xg * self.scale[:, :, None]
        r = xg.shape[2]
        xc = xg.reshape(self.m, self.bs, 6, r)[self.group, self.offset].reshape(6 * self.k, r)
        return np.concatenate([xc, xb * self.scale_b[:, None]])

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """M^-1 rhs, for rhs (6K + d,) or (6K + d, r): forward, the pivots, backward."""
        one = rhs.ndim == 1
        y, yb = self._to_groups(rhs[:, None] if one else rhs)
        m, n = self.m, 6 * self.bs
        for i in range(m - 1):
            y[i + 1] -= self.low[i] @ y[i]
            yb = yb - self.low_b[i] @ y[i]
        x = np.empty_like(y)
        xf = self.last_inv @ np.concatenate([y[m - 1], yb])
        x[m - 1], xb = xf[:n], xf[n:]
        for i in range(m - 2, -1, -1):
            x[i] = (self.delta_inv[i] @ y[i] - self.low[i].T @ x[i + 1]
                    - self.low_b[i].T @ xb)
        out = self._from_groups(x, xb)
        return out[:, 0] if one else out

    @cached_property
    def selected(self) -> SelectedInverse:
        """Z = M^-1 on the factor's pattern (module docstring, 4.)."""
        m, n, d = self.m, 6 * self.bs, self.d
        zd = np.empty((m, n, n))
        zo = np.empty((max(m - 1, 0), n, n))
        zb = np.empty((m, n, d))
        zd[m - 1], zb[m - 1] = self.last_inv[:n, :n], self.last_inv[:n, n:]
        zbb = self.last_inv[n:, n:]
        for i in range(m - 2, -1, -1):
            lo, lb = self.low[i], self.low_b[i]
            zo[i] = -lo.T @ zd[i + 1] - lb.T @ zb[i + 1].T
            zb[i] = -lo.T @ zb[i + 1] - lb.T @ zbb
            zi = self.delta_inv[i] - zo[i] @ lo - zb[i] @ lb
            zd[i] = 0.5 * (zi + zi.T)
        t = self.scale
        zd *= t[:, :, None] * t[:, None, :]
        zo *= t[:-1, :, None] * t[1:, None, :]
        zb *= t[:, :, None] * self.scale_b[None, None, :]
        zbb = zbb * self.scale_b[:, None] * self.scale_b[None, :]
        return SelectedInverse(self, zd, zo, zb, zbb)


@dataclass(frozen=True)
class SelectedInverse:
    """The blocks of M^-1 on the factor's pattern: every photo pair in one group or in
    neighbouring groups (all pairs that share a point), and the border's columns."""

    factor: Factor
    zd: np.ndarray  # (m, n, n) Z_ii
    zo: np.ndarray  # (m - 1, n, n) Z_{i,i+1}
    zb: np.ndarray  # (m, n, d) Z_{i,b}
    zbb: np.ndarray  # (d, d)

    def photo_pair(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(..., 6, 6) the blocks Q_cc[a, b]; ValueError for a pair outside the pattern
        (photos that share no point and lie farther apart than one group)."""
        f = self.factor
        a, b = np.asarray(a), np.asarray(b)
        ga, gb, oa, ob = f.group[a], f.group[b], f.offset[a], f.offset[b]
        if np.any(np.abs(ga - gb) > 1):
            raise ValueError("a pair of photos outside the factor's pattern: solve for its "
                             "columns instead (Cofactors.covariance)")
        bs = f.bs
        shape = np.broadcast(a, b).shape
        out = np.empty((*shape, 6, 6))
        zd6 = self.zd.reshape(-1, bs, 6, bs, 6)
        zo6 = self.zo.reshape(-1, bs, 6, bs, 6)
        ga, gb, oa, ob = (np.broadcast_to(v, shape) for v in (ga, gb, oa, ob))
        same, up, down = ga == gb, gb == ga + 1, ga == gb + 1
        out[same] = zd6[ga[same], oa[same], :, ob[same], :]
        out[up] = zo6[ga[up], oa[up], :, ob[up], :]
        out[down] = np.swapaxes(zo6[gb[down], ob[down], :, oa[down], :], -1, -2)
        return out

    @cached_property
    def photo_diag(self) -> np.ndarray:
        k = self.factor.k
        return self.photo_pair(np.arange(k), np.arange(k))

    @cached_property
    def photo_border(self) -> np.ndarray:
        """(K, 6, d) the photos' rows of the border's columns."""
        f = self.factor
        return self.zb.reshape(f.m, f.bs, 6, f.d)[f.group, f.offset]


def order(k: int, pair_a: np.ndarray, pair_b: np.ndarray) -> np.ndarray:
    """The photos' positions (K,) by reverse Cuthill-McKee on the sharing graph: each
    component from a photo of least degree, breadth first, the neighbours in order of
    degree (then index), the whole order reversed (Cuthill & McKee 1969; George 1971).
    Plain Python over K photos: importing scipy.sparse.csgraph for it costs about a
    second, more than the ordering of 1000 photos."""
    off = pair_a != pair_b
    a, b = pair_a[off], pair_b[off]
    deg = np.bincount(a, minlength=k)
    srt = np.lexsort((deg[b], a))  # by photo, its neighbours by degree (then index)
    a, b = a[srt], b[srt]
    start = np.searchsorted(a, np.arange(k + 1))
    nbrs = b.tolist()
    seen = np.zeros(k, bool)
    out: list[int] = []
    for s0 in np.lexsort((np.arange(k), deg)).tolist():  # least degree first
        if seen[s0]:
            continue
        seen[s0] = True
        queue = [s0]
        head = 0
        while head < len(queue):
            u = queue[head]
            head += 1
            for w in nbrs[start[u]:start[u + 1]]:
                if not seen[w]:
                    seen[w] = True
                    queue.append(w)
        out.extend(queue)
    pos = np.empty(k, int)
    pos[np.array(out[::-1], int)] = np.arange(k)
    own = np.arange(k)  # the photos' own order (strip by strip) when its band is narrower
    if np.abs(own[a] - own[b]).max(initial=0) < np.abs(pos[a] - pos[b]).max(initial=0):
        return own
    return pos


def factorize(sys_: ReducedSystem) -> Factor:
    """The ordering, the scaling and the block factor (module docstring, 1.-3.)."""
    k, d = sys_.k, sys_.d
    pos = order(k, sys_.pair_a, sys_.pair_b)
    width = int(np.abs(pos[sys_.pair_a] - pos[sys_.pair_b]).max(initial=0))
    bs = min(max(width, 2), k)
    m = -(-k // bs)
    pos = pos + (m * bs - k)  # empty photos in front: the last group is full
    group, offset = pos // bs, pos % bs
    n = 6 * bs
    a6 = np.zeros((m, bs, 6, bs, 6))
    c6 = np.zeros((max(m - 1, 1), bs, 6, bs, 6))
    ga, gb = group[sys_.pair_a], group[sys_.pair_b]
    oa, ob = offset[sys_.pair_a], offset[sys_.pair_b]
    same, below = ga == gb, ga == gb + 1
    a6[ga[same], oa[same], :, ob[same], :] = sys_.blocks[same]
    c6[gb[below], oa[below], :, ob[below], :] = sys_.blocks[below]
    a = a6.reshape(m, n, n)
    c = c6.reshape(-1, n, n)
    fb = np.zeros((m, bs, 6, d))
    fb[group, offset] = sys_.border
    f = np.swapaxes(fb.reshape(m, n, d), 1, 2)  # (m, d, n)
    diag = np.diagonal(a, axis1=1, axis2=2).copy()
    diag[diag == 0] = 1.0  # the empty photos
    a[:, np.arange(n), np.arange(n)] = diag
    t = 1.0 / np.sqrt(np.abs(diag))
    db = np.abs(np.diagonal(sys_.d_border)).copy()
    tb = 1.0 / np.sqrt(np.where(db > 0, db, 1.0))
    a *= t[:, :, None] * t[:, None, :]
    c *= t[1:, :, None] * t[:-1, None, :] if m > 1 else 1.0
    f *= tb[None, :, None] * t[:, None, :]
    dd = sys_.d_border * tb[:, None] * tb[None, :]
    delta_inv = np.empty((m - 1, n, n))
    low = np.empty((m - 1, n, n))
    low_b = np.empty((m - 1, d, n))
    delta = a[0]
    fi = f[0]
    for i in range(m - 1):
        di = np.linalg.inv(delta)
        di = 0.5 * (di + di.T)
        delta_inv[i] = di
        low[i] = c[i] @ di
        low_b[i] = fi @ di
        dd = dd - low_b[i] @ fi.T
        delta = a[i + 1] - low[i] @ c[i].T
        fi = f[i + 1] - low_b[i] @ c[i].T
    last = np.block([[delta, fi.T], [fi, dd]])
    last_inv = np.linalg.inv(last)
    return Factor(k, d, bs, group, offset, t, tb, delta_inv, low, low_b,
                  0.5 * (last_inv + last_inv.T))
