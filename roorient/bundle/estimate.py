"""The bundle adjustment: Gauss-Newton on the collinearity equations, the statistics of
``roorient.stats`` and data snooping.

Observations and weights (docs/bundle.md): every image coordinate with
p = 1 / sigma^2 (``Block.sigma``), every used control coordinate with 1 / s^2 (its
role's coordinates; control without sigmas is held fixed), every measured camera
centre coordinate with 1 / s^2.  Residuals v = computed - observed.  Unknowns: the six
elements of every photo (X, Y, Z of the centre; omega, phi, kappa of
M = R3(kappa) R2(phi) R1(omega), object to image) and X, Y, Z of every point.

Datum: the control (and the centres) when they determine it; without any, a free
network with the minimum trace over the points (``normals.inner_constraints``) or, with
``Block.datum`` "photos", over the projection centres (``normals.photo_constraints``).

Gauss-Newton with damping: a step that raises v^T P v is halved (at most 20 times)
before it is taken.  Converged when no element changes by more than ``tol`` (radians;
lengths relative to the mean distance from the photos to the points).

Statistics: f = n - u (+ 7 for a free network); the diagonal of A Q A^T from the
blocks of Q (``normals.cofactors``) gives the redundancy numbers, and
``roorient.stats.stack_stats`` the rest: sigma0 a priori (Baarda's w, the global
test) or m0 (Pope's tau), the MDB.  Snooping removes the image point (both
coordinates) or the control coordinate with the largest |w| over its critical value,
and adjusts again, while f stays >= 2.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from roorient.bundle.block import Block
from roorient.bundle.normals import (
    Cofactors,
    Extra,
    Structure,
    cofactors,
    inner_constraints,
    photo_constraints,
    reduce,
    solve_step,
    structure,
)
from roorient.collinearity import project, rotations
from roorient.errors import ModelError
from roorient.stats import TIE_RHO, Levels, StackStats, stack_stats

MAX_HALVINGS = 20


@dataclass(frozen=True)
class Solution:
    block: Block
    angles: np.ndarray  # (K, 3) omega, phi, kappa
    centres: np.ndarray  # (K, 3)
    xyz: np.ndarray  # (P, 3)
    v: np.ndarray  # (n, 2) image residuals
    v_control: np.ndarray  # (P, 3) adjusted - known (NaN where not known)
    v_centres: np.ndarray  # (K, 3)
    cof: Cofactors
    stats: StackStats  # over the observations of ``kinds`` order
    kinds: np.ndarray  # (N_obs,) 0 image x, 1 image y, 2 control, 3 centre
    index: np.ndarray  # (N_obs, 2): (observation or point or photo, coordinate)
    dof: int
    vtpv: float
    m0: float | None
    sigma0: float | None  # a priori
    free: bool
    iterations: int
    converged: bool
    halvings: int
    active: np.ndarray  # (n,) bool: the image points in the final solution
    rejected: tuple[tuple[str, int, int], ...]  # snooped: (kind, index, coordinate)
    dropped: np.ndarray  # (P,) bool: points left with fewer than two rays by snooping
    ties: tuple[int, ...] = ()  # observations indistinguishable from the largest test
    #: the interior orientation's part of the photos' (K, 6) and the points' (P, 3)
    #: variances (``roorient.bundle.interior``), or None without one
    var_interior: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def s0(self) -> float:
        s = self.sigma0 if self.sigma0 is not None else self.m0
        return float("nan") if s is None else float(s)

    def photo_std(self) -> np.ndarray:
        """s0 sqrt(diag Q) of every photo's six elements, with the interior part."""
        d = np.diagonal(self.cof.photo_diag, axis1=1, axis2=2)
        extra = 0.0 if self.var_interior is None else self.var_interior[0]
        return np.sqrt(self.s0 ** 2 * np.clip(d, 0.0, None) + extra)

    def point_std(self) -> np.ndarray:
        d = np.diagonal(self.cof.points, axis1=1, axis2=2)
        extra = 0.0 if self.var_interior is None else self.var_interior[1]
        return np.sqrt(self.s0 ** 2 * np.clip(d, 0.0, None) + extra)


def _extra(b: Block, xyz: np.ndarray, centres: np.ndarray, w_known: np.ndarray,
           free: bool, fixed: np.ndarray | None = None, datum: str = "points") -> Extra:
    pv = np.where(w_known > 0, xyz - np.nan_to_num(b.known), 0.0)
    cv = np.where(b.centres_w > 0, centres - np.nan_to_num(b.centres), 0.0)
    return Extra(w_known, pv, b.centres_w, cv, b.fixed if fixed is None else fixed,
                 inner_constraints(xyz) if free and datum == "points" else None,
                 photo_constraints(centres) if free and datum == "photos" else None)


def _residuals(b: Block, st: Structure, angles: np.ndarray, centres: np.ndarray,
               xyz: np.ndarray, active: np.ndarray):  # noqa: ANN202
    m, dm = rotations(angles)
    pr = project(m[st.photo], dm[st.photo], centres[st.photo], xyz[st.point], b.c)
    return pr, pr.xy - b.xy[active]


def _cost(v: np.ndarray, p: np.ndarray, ex: Extra) -> float:
    return float(np.sum(p * v * v) + np.sum(ex.point_w * ex.point_v0 ** 2)
                 + np.sum(ex.photo_w * ex.photo_v0 ** 2))


def _datum_check(b: Block, w_known: np.ndarray) -> bool:
    """True for a free network; ModelError when control exists but does not fix the
    datum (fewer than 7 coordinates, or the points on one line)."""
    fixed_or_w = (w_known > 0) | b.fixed
    n_c = int(fixed_or_w.sum()) + int((b.centres_w > 0).sum())
    if n_c == 0:
        return True
    if n_c < 7:
        raise ModelError(f"the control gives {n_c} coordinate(s); expected at least 7 (e.g. "
                         "two full control points and one height) to fix the datum, or none "
                         "for a free network")
    pts = np.concatenate([b.known[fixed_or_w.any(axis=1)],
                          b.centres[(b.centres_w > 0).any(axis=1)]])
    s = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False) if len(pts) > 1 else [0, 0]
    if len(pts) < 3 or s[1] <= 1e-9 * max(s[0], 1e-300):
        raise ModelError("the control points lie on one line; expected at least three not "
                         "on one line: a rotation about that line is not determined")
    h = fixed_or_w[:, :2].all(axis=1).sum() + (b.centres_w[:, :2] > 0).all(axis=1).sum()
    if h < 2:
        raise ModelError(f"the control has {h} point(s) with X and Y; expected at least 2 "
                         "to fix the scale and the azimuth")
    return False


def adjust_bundle(b: Block, angles: np.ndarray, centres: np.ndarray, xyz: np.ndarray, *,
                  sigma0: float | None = None, levels: Levels | None = None,
                  tol: float = 1e-12, max_iter: int = 50, snoop: bool = False,
                  active: np.ndarray | None = None, factor: np.ndarray | None = None,
                  rejected: tuple[tuple[str, int, int], ...] = ()) -> Solution:
    """Adjust the block from the approximations (see the module docstring).  ``active``
    (n,) leaves image points out (a point then left with one ray is left out too),
    ``factor`` (n,) multiplies the image points' weights (robust IRLS); a free
    network's inner constraints are those of ``b.datum``."""
    active = np.ones(len(b.photo), bool) if active is None else np.array(active, bool)
    dropped = np.bincount(b.point[active], minlength=len(b.points)) < 2
    active &= ~dropped[b.point]
    w_known = np.where(dropped[:, None], 0.0, b.known_w)
    rejected_l = list(rejected)
    while True:
        sol = _adjust_once(b, angles, centres, xyz, active, dropped, w_known, sigma0,
                           levels, tol, max_iter, factor)
        rejected = tuple(rejected_l)
        if not snoop or not sol.converged:
            return replace(sol, rejected=tuple(rejected))
        s = sol.stats
        k = int(s.largest[0])
        if k < 0 or not s.outlier[0, k] or sol.dof - 2 < 2:
            return replace(sol, rejected=tuple(rejected))
        kind, (i, c) = int(sol.kinds[k]), sol.index[k]
        if kind <= 1:
            active = active.copy()
            for kk in (k, *sol.ties):  # a blunder that cannot be located: all its suspects
                row = int(np.flatnonzero(sol.active)[sol.index[kk][0]])
                if active[row]:
                    active[row] = False
                    rejected_l.append(("image", row, int(sol.index[kk][1])))
            alone = np.bincount(b.point[active], minlength=len(b.points)) < 2
            for k_pt in np.flatnonzero(alone & ~dropped):  # a point left with one ray
                dropped = dropped.copy()
                dropped[k_pt] = True
                w_known = w_known.copy()
                w_known[k_pt] = 0.0
                for r2 in np.flatnonzero(active & (b.point == k_pt)):
                    active[r2] = False
                    rejected_l.append(("image", int(r2), -1))
        elif kind == 2:
            w_known = w_known.copy()
            w_known[i, c] = 0.0
            rejected_l.append(("control", int(i), int(c)))
        else:
            return replace(sol, rejected=tuple(rejected))
        angles, centres, xyz = sol.angles, sol.centres, sol.xyz


def _adjust_once(b: Block, angles: np.ndarray, centres: np.ndarray, xyz: np.ndarray,
                 active: np.ndarray, dropped: np.ndarray, w_known: np.ndarray,
                 sigma0: float | None, levels: Levels | None, tol: float, max_iter: int,
                 factor: np.ndarray | None = None) -> Solution:
    free = _datum_check(b, w_known)
    datum = b.datum
    fixed = b.fixed | dropped[:, None]
    st = structure(b.photo[active], b.point[active], len(b.photos), len(b.points))
    p_own = 1.0 / b.sigma[active] ** 2
    if factor is not None:
        p_own = p_own * np.asarray(factor, float)[active]
    p = np.repeat(p_own[:, None], 2, axis=1)
    angles, centres, xyz = (np.array(a, float) for a in (angles, centres, xyz))
    xyz[b.fixed] = b.known[b.fixed]  # control held fixed: its known coordinates
    scale = float(np.mean(np.linalg.norm(centres[st.photo] - xyz[st.point], axis=1)))
    converged, halvings, it = False, 0, 0
    pr, v = _residuals(b, st, angles, centres, xyz, active)
    ex = _extra(b, xyz, centres, w_known, free, fixed, datum)
    cost = _cost(v, p, ex)
    for it in range(1, max_iter + 1):  # noqa: B007
        try:
            red = reduce(st, pr.d_photo, pr.d_point, v, p, ex)
            dc, dp = solve_step(st, red)
        except np.linalg.LinAlgError:
            raise ModelError("the normal equations are singular: the block does not "
                             "determine every photo and point (check the ties and the "
                             "control)") from None
        t = 1.0
        for _ in range(MAX_HALVINGS):
            a2, c2, x2 = angles + t * dc[:, 3:], centres + t * dc[:, :3], xyz + t * dp
            pr2, v2 = _residuals(b, st, a2, c2, x2, active)
            ex2 = _extra(b, x2, c2, w_known, free, fixed, datum)
            cost2 = _cost(v2, p, ex2)
            if np.isfinite(cost2) and cost2 <= cost * (1 + 1e-9) + 1e-300:
                break
            t *= 0.5
            halvings += 1
        else:
            break
        angles, centres, xyz, pr, v, ex, cost = a2, c2, x2, pr2, v2, ex2, cost2
        step = max(float(np.abs(t * dc[:, 3:]).max()),
                   float(np.abs(t * dc[:, :3]).max()) / scale,
                   float(np.abs(t * dp).max()) / scale if dp.size else 0.0)
        if not np.isfinite(step):
            break
        if step < tol or (step < 1e3 * tol and t == 1.0 and it > 1):
            converged = True
            break
    if converged and np.any(pr.depth >= 0):
        raise ModelError(f"{int(np.sum(pr.depth >= 0))} image point(s) lie behind their "
                         "camera in the solution; check the approximations and the ids")
    try:
        red = reduce(st, pr.d_photo, pr.d_point, v, p, ex)
        cof = cofactors(st, red, fixed)
    except np.linalg.LinAlgError:
        raise ModelError("the normal equations are singular: the block does not determine "
                         "every photo and point (check the ties and the control)") from None
    return _statistics(b, st, angles, centres, xyz, v, p, ex, cof, free, sigma0, levels,
                       it, converged, halvings, active, w_known, dropped)


def _statistics(b: Block, st: Structure, angles: np.ndarray, centres: np.ndarray,
                xyz: np.ndarray, v: np.ndarray, p: np.ndarray, ex: Extra, cof: Cofactors,
                free: bool, sigma0: float | None, levels: Levels | None, it: int,
                converged: bool, halvings: int, active: np.ndarray, w_known: np.ndarray,
                dropped: np.ndarray) -> Solution:
    m, dm = rotations(angles)
    pr = project(m[st.photo], dm[st.photo], centres[st.photo], xyz[st.point], b.c)
    a_c, a_p = pr.d_photo, pr.d_point * (~ex.fixed)[st.point][:, None, :]
    q_cc = cof.photo_diag[st.photo]  # (n, 6, 6)
    hat_img = (np.einsum("nij,njk,nik->ni", a_c, q_cc, a_c)
               + 2 * np.einsum("nij,njk,nik->ni", a_c, cof.obs_cp, a_p)
               + np.einsum("nij,njk,nik->ni", a_p, cof.points[st.point], a_p))
    n_img = len(st.photo)
    ctrl = np.argwhere(w_known > 0)
    cent = np.argwhere(b.centres_w > 0)
    k_photos = len(b.photos)
    q_cen = cof.photo_diag
    hat = np.concatenate([hat_img.ravel(), cof.points[ctrl[:, 0], ctrl[:, 1], ctrl[:, 1]],
                          q_cen[cent[:, 0], cent[:, 1], cent[:, 1]]])
    pw = np.concatenate([p.ravel(), w_known[ctrl[:, 0], ctrl[:, 1]],
                         b.centres_w[cent[:, 0], cent[:, 1]]])
    vc = xyz - b.known
    vk = centres - b.centres
    vall = np.concatenate([v.ravel(), vc[ctrl[:, 0], ctrl[:, 1]], vk[cent[:, 0], cent[:, 1]]])
    kinds = np.concatenate([np.tile([0, 1], n_img), np.full(len(ctrl), 2),
                            np.full(len(cent), 3)])
    index = np.concatenate([np.column_stack([np.repeat(np.arange(n_img), 2),
                                             np.tile([0, 1], n_img)]),
                            ctrl, cent]).astype(int)
    u = 6 * k_photos + 3 * len(b.points) - int(ex.fixed.sum())
    dof = len(vall) - u + (7 if free else 0)
    vtpv = float(np.sum(pw * vall * vall))
    stats = stack_stats(np.zeros((1, len(vall), 1)), pw[None], vall[None],
                        np.zeros((1, 1, 1)), np.array([vtpv]), max(dof, 0),
                        sigma0_prior=sigma0, levels=levels, hat=hat[None])
    m0 = float(np.sqrt(vtpv / dof)) if dof > 0 else None
    ties = _ties(st, cof, a_c, a_p, stats, kinds, index)
    var_int = None
    if b.cov_factor is not None and converged:
        from roorient.bundle.interior import interior_variances

        f = b.cov_factor.reshape(len(b.photo), 2, -1)[active].reshape(2 * n_img, -1)
        var_int = interior_variances(st, pr.d_photo, pr.d_point, p, ex, f)
    return Solution(b, angles, centres, xyz, v, vc, vk, cof, stats, kinds, index, dof, vtpv,
                    m0, sigma0, free, it, converged, halvings, active, (), dropped, ties,
                    var_int)


def _ties(st: Structure, cof: Cofactors, a_c: np.ndarray, a_p: np.ndarray,
          stats: StackStats, kinds: np.ndarray, index: np.ndarray) -> tuple[int, ...]:
    """The image coordinates of the largest test's point whose residuals are perfectly
    correlated with the largest one's (|rho| > TIE_RHO: e.g. y on the two photos of a
    point seen twice), in the statistics' order: a blunder there cannot be located."""
    k = int(stats.largest[0])
    if k < 0 or kinds[k] > 1:
        return ()
    i, c = index[k]
    same = np.flatnonzero(st.point == st.point[i])
    ak_c, ak_p = a_c[i, c], a_p[i, c]
    out = []
    for j in same:
        q_cc = cof.photo_pair(st.photo[i], st.photo[j])
        for d in (0, 1):
            if j == i and d == c:
                continue
            aqa = (ak_c @ q_cc @ a_c[j, d] + ak_c @ cof.obs_cp[i] @ a_p[j, d]
                   + ak_p @ cof.obs_cp[j].T @ a_c[j, d] + ak_p @ cof.points[st.point[i]]
                   @ a_p[j, d])
            kk = 2 * int(j) + d
            qvv_kj = -aqa  # Q_vv = P^-1 - A Q A^T, P diagonal
            rho = qvv_kj / np.sqrt(stats.qvv[0, k] * stats.qvv[0, kk])
            if abs(rho) > TIE_RHO and not stats.uncontrolled[0, kk]:
                out.append(kk)
    return tuple(out)
