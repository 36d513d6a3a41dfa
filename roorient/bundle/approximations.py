"""Approximate values of a block, found without any: pairs, models, their connection.

1. The photos are connected through the points they share: a spanning tree grown from
   the photo with the most shared points (Prim), always adding the pair (a placed
   photo a, a new photo b) with the most points already placed (the scale transfer),
   then the most shared points (ties: the earliest placed a, then the first b); a pair
   needs ``MIN_PAIR`` shared points.  The candidates wait in a heap whose keys are
   raised as points become placed: time O(sum of n_rays^2 log) over the points, not
   O(K^2) over the photos.
2. Each pair of the tree is oriented by the coplanarity criterion
   (``roorient.relative.coplanarity.solve_coplanarity`` on the pair checked by
   ``roorient.relative.rays.check_pair``; no statistics: they are the bundle's).
   Before that, both images are turned about their z axes: image b
   onto image a by the 2D similarity of their shared points, and both so that the
   mean x-parallax lies along +x.  A model so made has its left camera at the origin
   with M1 = R_a^T and its right one at B = (bx, by, bz) with M2 = R_b^T M(totals)
   (R_a, R_b those turns, ``rotation.m_kappa``).
3. The models are joined by successive model connection, as ``roorient.strip.chain``
   joins a strip, with the tree's parent in place of the previous photo: the model
   goes to the block as P = s R P_m + C_a with R = M_a^T M1 (so photo a keeps its
   rotation M_a = M1 R^T), the scale s from the points the model shares with the
   block so far (s = sum a.b / sum b.b, a = P - C_a, b = R P_m), and photo b gets
   C_b = C_a + s R B, M_b = M2 R^T.
4. Every point is intersected from all its photos (least squares of the rays).
5. With control (or measured centres) the block is brought to it by the similarity of
   ``roorient.absolute.similarity.solve_similarity``; a free network stays in the
   system of the first model (its scale: bx = the first pair's mean x-parallax).
6. Where the tree does not reach every photo (strips whose side overlap holds one row of
   points: no pair across them has MIN_PAIR points, and a strip could turn about that
   row), the rest grow as further groups, each from its photo with the most shared
   points, in a frame of its own; each group is brought to the control and centres it
   sees by a similarity of its own (step 5, from its points intersected by its own
   rays), and then every point is intersected from all its rays.  A photo alone, or a
   block with neither control nor centres, has no approximations (exit 1).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from roorient.absolute.similarity import camera_in_object, solve_similarity
from roorient.bundle.block import Block
from roorient.bundle.normals import group_sum
from roorient.errors import ModelError, RoorientError
from roorient.io.images import ImagePair
from roorient.relative.coplanarity import solve_coplanarity
from roorient.relative.rays import check_pair, intersect
from roorient.rotation import angles_from_matrix, m_kappa, rotation_matrix

#: a pair of the tree needs at least this many shared points
MIN_PAIR = 6
#: and at least this many points already placed (the scale transfer)
MIN_TRANSFER = 2


@dataclass(frozen=True)
class Approximations:
    angles: np.ndarray  # (K, 3)
    centres: np.ndarray  # (K, 3)
    xyz: np.ndarray  # (P, 3)
    tree: tuple[tuple[int, int], ...]  # (parent, child) photo indices, in order


def _turns(z1: np.ndarray, z2: np.ndarray) -> tuple[float, float]:
    """kappa turns of images 1 and 2 (``m_kappa``: z' = exp(-i kappa) z) that align
    image 2 with image 1 and put the mean parallax z1 - z2 along +x."""
    d1, d2 = z1 - z1.mean(), z2 - z2.mean()
    a = np.sum(d2 * np.conj(d1)) / np.sum(np.abs(d1) ** 2)  # z2 ~ a z1 + b
    k2 = float(np.angle(a))
    par = np.mean(z1 - z2 * np.exp(-1j * k2))
    k1 = float(np.angle(par))
    return k1, k1 + k2


def _model(b: Block, rows: dict[int, dict[int, int]], ia: int, ib: int
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[int]]:
    """M1, M2, B and the model points (n, 3) of pair (ia, ib), and their point indices."""
    common = [k for k in rows[ia] if k in rows[ib]]
    i1 = np.array([rows[ia][k] for k in common])
    i2 = np.array([rows[ib][k] for k in common])
    z1 = b.xy[i1, 0] + 1j * b.xy[i1, 1]
    z2 = b.xy[i2, 0] + 1j * b.xy[i2, 1]
    k1, k2 = _turns(z1, z2)
    w1, w2 = z1 * np.exp(-1j * k1), z2 * np.exp(-1j * k2)
    sig = np.sqrt(0.5 * (b.sigma[i1] ** 2 + b.sigma[i2] ** 2))
    pair = ImagePair(f"{b.photos[ia]}-{b.photos[ib]}", b.source,
                     tuple(b.points[k] for k in common), w1.real, w1.imag, w2.real, w2.imag,
                     sigma=sig, focal=b.c, unit=b.unit)
    try:
        cp = check_pair(pair, b.c)
        sol = solve_coplanarity(cp.x1, cp.y1, cp.x2, cp.y2, focal=cp.c, bx=cp.bx,
                                sigma=cp.sigma, tol=1e-10, raw=True)
    except RoorientError as exc:
        raise ModelError(f"pair {pair.name} could not be oriented for the approximations: "
                         f"{exc.message}; give --approx") from None
    t = sol.totals
    inter = intersect(cp.x1, cp.y1, cp.x2, cp.y2, cp.c, cp.bx, t)
    if not sol.converged or not np.all((inter.lam1 > 0) & (inter.lam2 > 0)):
        why = ("the coplanarity criterion did not converge" if not sol.converged else
               "a point lies behind a camera at the coplanarity solution")
        raise ModelError(f"pair {pair.name} could not be oriented for the approximations: "
                         f"{why}; give --approx")
    r1, r2 = m_kappa(k1), m_kappa(k2)
    m1 = r1.T
    m2 = r2.T @ rotation_matrix(float(t[2]), float(t[3]), float(t[4]))
    base = np.array([cp.bx, t[0], t[1]])
    pm = np.column_stack([inter.X, inter.Y, inter.Z])
    return m1, m2, base, pm, common


def intersect_all(b: Block, rot: np.ndarray, cen: np.ndarray, photo: np.ndarray,
                  point: np.ndarray, xy: np.ndarray, n_points: int | None = None
                  ) -> np.ndarray:
    """Least-squares intersection of every point's rays (P, 3); ``point`` indexes
    ``n_points`` points (default: the block's)."""
    u = np.column_stack([xy, np.full(len(xy), -b.c)])
    d = np.einsum("nji,nj->ni", rot[photo], u)  # M^T u
    d /= np.linalg.norm(d, axis=1)[:, None]
    proj = np.eye(3)[None] - d[:, :, None] * d[:, None, :]
    n = len(b.points) if n_points is None else n_points
    a = group_sum(point, proj, n)
    r = group_sum(point, np.einsum("nij,nj->ni", proj, cen[photo]), n)
    return np.linalg.solve(a, r[:, :, None])[:, :, 0]


def approximate(b: Block) -> Approximations:
    """Approximate values of every photo and point (see the module docstring)."""
    k = len(b.photos)
    rows: dict[int, dict[int, int]] = {j: {} for j in range(k)}
    for i, (j, pt) in enumerate(zip(b.photo.tolist(), b.point.tolist())):
        rows[j][pt] = i
    seen_by: dict[int, list[int]] = {}
    for j in range(k):
        for pt in rows[j]:
            seen_by.setdefault(pt, []).append(j)
    shared: dict[tuple[int, int], int] = {}  # (a, c), a != c: points in common
    for photos in seen_by.values():
        for a in photos:
            for c in photos:
                if a != c:
                    shared[a, c] = shared.get((a, c), 0) + 1
    near: dict[int, list[int]] = {j: [] for j in range(k)}
    total = np.zeros(k, int)
    for (a, c), n in shared.items():
        if n >= MIN_PAIR:
            near[a].append(c)
        total[a] += n
    g = _Growth(b, rows, seen_by, shared, near)
    groups = []
    while len(g.placed) < k:
        free = np.array([j not in g.placed for j in range(k)])
        groups.append(g.grow(int(np.argmax(np.where(free, total, -1)))))
    if len(groups) == 1:
        xyz = intersect_all(b, g.rot, g.cen, b.photo, b.point, b.xy)
        xyz, rot, cen = _to_control(b, xyz, g.rot, g.cen)
    else:
        rot, cen = _join(b, groups, g.rot, g.cen, g.pair_errors)
        xyz = intersect_all(b, rot, cen, b.photo, b.point, b.xy)
    angles = np.array([angles_from_matrix(m) for m in rot])
    return Approximations(angles, cen, xyz, tuple(g.tree))


class _Growth:
    """The spanning tree grown photo by photo (step 1 of the module docstring) and the
    models joined along it (step 3), one group of connected photos at a time."""

    def __init__(self, b: Block, rows: dict[int, dict[int, int]],
                 seen_by: dict[int, list[int]], shared: dict[tuple[int, int], int],
                 near: dict[int, list[int]]) -> None:
        self.b, self.rows, self.seen_by, self.shared, self.near = b, rows, seen_by, shared, near
        k = len(b.photos)
        self.rot = np.zeros((k, 3, 3))
        self.cen = np.zeros((k, 3))
        self.placed: set[int] = set()
        self.tree: list[tuple[int, int]] = []
        self.pair_errors: list[str] = []  # pairs that could not be oriented

    def grow(self, start: int) -> list[int]:
        """The group grown from ``start`` in a frame of its own (its first model's), as
        far as pairs of MIN_PAIR shared and MIN_TRANSFER placed points reach."""
        b, rows, seen_by, shared, near = self.b, self.rows, self.seen_by, self.shared, self.near
        rot, cen = self.rot, self.cen
        order = {start: 0}  # this group's photos and their order
        self.placed.add(start)
        rot[start] = np.eye(3)
        known: dict[int, np.ndarray] = {}
        n_known: dict[tuple[int, int], int] = {}  # (a, c): their points in common placed
        failed: set[tuple[int, int]] = set()
        heap: list[tuple[int, int, int, int, int]] = []

        def offer(a: int, c: int) -> None:
            """Candidate (placed a, new c), keyed (most placed, most shared, first a, c)."""
            if c in self.placed or (a, c) in failed or shared.get((a, c), 0) < MIN_PAIR:
                return
            n_t = n_known.get((a, c), 0)
            if known and n_t < MIN_TRANSFER:
                return
            heapq.heappush(heap, (-(n_t if known else 0), -shared[a, c], order[a], c, a))

        for c in near[start]:
            offer(start, c)
        while True:
            best = None
            while heap:
                nt, _, _, c, a = heapq.heappop(heap)
                if c in self.placed or (a, c) in failed or -nt != (
                        n_known.get((a, c), 0) if known else 0):
                    continue  # placed since, or a stale key
                best = (a, c)
                break
            if best is None:
                return list(order)
            a, c = best
            try:
                m1, m2, base, pm, common = _model(b, rows, a, c)
            except ModelError as exc:  # another pair may reach c, or c's group its control
                failed.add((a, c))
                self.pair_errors.append(exc.message)
                continue
            r = rot[a].T @ m1
            bm = pm @ r.T
            tp = [i for i, p in enumerate(common) if p in known]
            if known:
                av = np.array([known[common[i]] for i in tp]) - cen[a]
                bv = bm[tp]
                s = float(np.sum(av * bv) / np.sum(bv * bv))
            else:
                s = 1.0
            if not (np.isfinite(s) and s > 0):
                failed.add((a, c))
                continue
            first = not known
            touched: set[tuple[int, int]] = set()
            for i, p in enumerate(common):
                if p not in known:
                    known[p] = s * bm[i] + cen[a]
                    for u in seen_by[p]:
                        for w in seen_by[p]:
                            if u != w:
                                n_known[u, w] = n_known.get((u, w), 0) + 1
                                touched.add((u, w))
            cen[c] = cen[a] + s * (r @ base)
            rot[c] = m2 @ r.T
            order[c] = len(order)
            self.placed.add(c)
            self.tree.append((a, c))
            if first:  # every key changes from (0, shared) to (placed, shared)
                heap.clear()
                touched = {(u, w) for u in order for w in near[u]}
            for w in near[c]:
                touched.add((c, w))
            for u, w in touched:
                if u in order:
                    offer(u, w)


def _join(b: Block, groups: list[list[int]], rot: np.ndarray, cen: np.ndarray,
          pair_errors: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Groups of photos that no pair of the tree connects (strips whose side overlap
    holds one row of points, on which a strip could turn): each is brought to the
    control and measured centres it sees by a similarity of its own, from its points
    intersected by its own rays."""
    def why(members: list[int]) -> str:
        names = ", ".join(b.photos[j] for j in members[:8]) + (" ..." if len(members) > 8
                                                                else "")
        return (f"photo(s) {names}: they share fewer than {MIN_PAIR} points with any "
                f"other photo, or fewer than {MIN_TRANSFER} placed points with an oriented "
                "one" + (f" (and {pair_errors[0]})" if pair_errors else ""))

    alone = [g[0] for g in groups if len(g) < 2]
    anchored = ((b.known_w > 0) | b.fixed).any() or (b.centres_w > 0).any()
    if alone or not anchored:
        left = alone or [j for g in groups[1:] for j in g]
        raise ModelError(f"no approximations for {why(left)}; give --approx")
    rot, cen = rot.copy(), cen.copy()
    for members in groups:
        mine = np.isin(b.photo, members)
        rays = np.bincount(b.point[mine], minlength=len(b.points))
        sel = mine & (rays[b.point] >= 2)
        pts = np.flatnonzero(rays >= 2)
        remap = np.full(len(b.points), -1)
        remap[pts] = np.arange(len(pts))
        xyz = np.full((len(b.points), 3), np.nan)
        xyz[pts] = intersect_all(b, rot, cen, b.photo[sel], remap[b.point[sel]], b.xy[sel],
                                 n_points=len(pts))
        try:
            _, rot_g, cen_g = _to_control(b, xyz, rot, cen, photos=np.array(members))
        except ModelError as exc:
            raise ModelError(f"no approximations for {why(members)}; and the control they "
                             f"see does not place them ({exc.message}); give --approx"
                             ) from None
        rot[members], cen[members] = rot_g[members], cen_g[members]
    return rot, cen


def _to_control(b: Block, xyz: np.ndarray, rot: np.ndarray, cen: np.ndarray,
                photos: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The block (or its ``photos`` and the points they intersect, xyz not NaN) brought
    to its control points and measured centres by a similarity."""
    used_p = ((b.known_w > 0) | b.fixed) & np.isfinite(xyz)
    used_c = b.centres_w > 0
    if photos is not None:
        used_c = used_c & np.isin(np.arange(len(cen)), photos)[:, None]
    pts = np.flatnonzero(used_p.any(axis=1))
    cps = np.flatnonzero(used_c.any(axis=1))
    if len(pts) + len(cps) == 0:
        if photos is not None:
            raise ModelError("no control point or measured centre among them")
        return xyz, rot, cen
    model = np.concatenate([xyz[pts], cen[cps]])
    known = np.concatenate([b.known[pts], b.centres[cps]])
    used = np.concatenate([used_p[pts], used_c[cps]])
    names = tuple(b.points[i] for i in pts) + tuple(b.photos[i] for i in cps)
    sim = solve_similarity(names, model, np.nan_to_num(known), used)
    new = [camera_in_object(sim, cen[j], rot[j]) for j in range(len(cen))]
    cen2 = np.array([c for c, _ in new], float)
    rot2 = np.array([m for _, m in new], float)
    return sim.apply(xyz), rot2, cen2
