"""Absolute orientation: the 7-parameter similarity from model to object space.

Convention (named here and in docs/strips.md):

* r_o = lambda R r_m + t: a model point r_m (model system of ``roorient orient``,
  Kraus: X along the base, Z up) goes to the object point r_o;
* R = R3(kappa) R2(phi) R1(omega) with the elementary matrices of ``roorient.rotation``
  (Wolf & Dewitt: R1 = M_omega, R2 = M_phi, R3 = M_kappa), i.e.
  R = ``rotation_matrix(omega, phi, kappa)``; angles in radians; lambda dimensionless
  (object unit per model unit); t in the object unit;
* a camera whose model rotation is M_m (u ~ M_m (P_m - C_m)) has the object-space
  rotation M_o = M_m R^T and centre C_o = lambda R C_m + t.

Estimation: Gauss-Markov least squares of the used control coordinates
(l = known X, Y and/or Z; v = transformed - known; weights 1/s^2 from sx, sy, sz, else 1).
The model coordinates are held fixed (error-free).  The iteration starts from a closed
form, so no approximate values are needed: Horn's absolute orientation by the SVD
(Arun, Huang & Blostein 1987; Umeyama 1991 for the scale) of the points with all three
coordinates used when there are at least three not on one line; otherwise a plane
Helmert transformation of the points with X, Y used (omega = phi = 0) and t_z from the
points with Z used.  Statistics (global test, redundancy numbers, Baarda's w or Pope's
tau, MDB) come from ``roorient.stats.stack_stats`` on the design matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.errors import ModelError
from roorient.rotation import angles_from_matrix, rotation_derivatives, rotation_matrix
from roorient.stats import GlobalTest, Levels, ObservationStats, split, stack_stats

#: the parameters, in this order
PARAMS: tuple[str, ...] = ("scale", "omega", "phi", "kappa", "tx", "ty", "tz")
ROLE_USE = {"control": (True, True, True), "horizontal": (True, True, False),
            "vertical": (False, False, True), "check": (False, False, False)}
TOL = 1e-12
MAX_ITER = 30


def transform(params: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    """r_o = lambda R r_m + t for rows of model points."""
    lam, om, ph, ka, tx, ty, tz = (float(v) for v in params)
    r = rotation_matrix(om, ph, ka)
    return lam * (np.asarray(xyz, float) @ r.T) + np.array([tx, ty, tz])


def design_matrix(params: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    """d r_o / d params, shape (N, 3, 7)."""
    lam, om, ph, ka = (float(v) for v in params[:4])
    r = rotation_matrix(om, ph, ka)
    d_om, d_ph, d_ka = rotation_derivatives(om, ph, ka)
    n = len(xyz)
    a = np.zeros((n, 3, 7))
    a[:, :, 0] = xyz @ r.T
    a[:, :, 1] = lam * (xyz @ d_om.T)
    a[:, :, 2] = lam * (xyz @ d_ph.T)
    a[:, :, 3] = lam * (xyz @ d_ka.T)
    a[:, :, 4:] = np.eye(3)
    return a


def _procrustes(m: np.ndarray, o: np.ndarray) -> np.ndarray:
    """Closed form (SVD): o ~ lambda R m + t for points with all coordinates."""
    mc, oc = m.mean(axis=0), o.mean(axis=0)
    dm, do = m - mc, o - oc
    u, s, vt = np.linalg.svd(do.T @ dm)
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt)) or 1.0])
    r = u @ d @ vt
    lam = float(np.trace(np.diag(s) @ d) / np.sum(dm * dm))
    t = oc - lam * (r @ mc)
    return np.array([lam, *angles_from_matrix(r), *t])


def _plane_helmert(m: np.ndarray, o: np.ndarray, mz: np.ndarray, oz: np.ndarray
                   ) -> np.ndarray:
    """Closed form with omega = phi = 0: X, Y by a plane Helmert, t_z from the heights."""
    mc, oc = m.mean(axis=0), o.mean(axis=0)
    zm = (m[:, 0] - mc[0]) + 1j * (m[:, 1] - mc[1])
    zo = (o[:, 0] - oc[0]) + 1j * (o[:, 1] - oc[1])
    c = np.sum(zo * np.conj(zm)) / np.sum(np.abs(zm) ** 2)  # lambda exp(i theta)
    lam, theta = float(abs(c)), float(np.angle(c))
    # R = R3(kappa) with M_kappa = [[cos, sin], [-sin, cos]] turns by -kappa
    kappa = -theta
    r = rotation_matrix(0.0, 0.0, kappa)
    t_xy = oc[:2] - lam * (r[:2, :2] @ mc[:2])
    tz = float(np.mean(oz - lam * mz)) if len(oz) else 0.0
    return np.array([lam, 0.0, 0.0, kappa, t_xy[0], t_xy[1], tz])


def _on_one_line(xyz: np.ndarray) -> bool:
    if len(xyz) < 2:
        return True
    s = np.linalg.svd(xyz - xyz.mean(axis=0), compute_uv=False)
    return bool(s[1] <= 1e-9 * max(s[0], 1e-300))


@dataclass(frozen=True)
class Similarity:
    """A solved absolute orientation (angles in radians)."""

    params: np.ndarray  # (7,) lambda, omega, phi, kappa, tx, ty, tz
    cofactor: np.ndarray  # (7, 7) Q = (A^T P A)^-1
    sigma0: float | None  # the a priori sigma0, None: m0 scales the std
    m0: float | None
    dof: int
    start: str  # which closed form started the iteration
    start_params: np.ndarray
    iterations: int
    points: tuple[str, ...]  # control points (the rows of ``used``)
    used: np.ndarray  # (N, 3) bool: the coordinates in the fit
    v: np.ndarray  # (N, 3) transformed - known (every coordinate, used or not)
    weights: np.ndarray  # (N, 3)
    obs_stats: ObservationStats  # over the used coordinates, in row-major order
    global_test: GlobalTest | None
    levels: Levels
    weight_matrix: np.ndarray | None = None  # (n_used, n_used) P when not diagonal

    @property
    def p_used(self) -> np.ndarray:
        """P of the used coordinates (row-major order): diagonal unless ``weight_matrix``."""
        if self.weight_matrix is not None:
            return self.weight_matrix
        return np.diag(self.weights.ravel()[self.used.ravel()])

    @property
    def rotation(self) -> np.ndarray:
        return rotation_matrix(*(float(a) for a in self.params[1:4]))

    @property
    def std(self) -> np.ndarray:
        s = self.sigma0 if self.sigma0 is not None else (self.m0 or float("nan"))
        return np.sqrt(np.diag(self.cofactor)) * s

    @property
    def covariance(self) -> np.ndarray:
        s = self.sigma0 if self.sigma0 is not None else (self.m0 or float("nan"))
        return self.cofactor * s * s

    def apply(self, xyz: np.ndarray) -> np.ndarray:
        return transform(self.params, xyz)


def solve_similarity(points: tuple[str, ...], model_xyz: np.ndarray, known_xyz: np.ndarray,
                     used: np.ndarray, sigma: np.ndarray | None = None, *,
                     sigma0: float | None = None, levels: Levels | None = None,
                     tol: float = TOL, max_iter: int = MAX_ITER,
                     cofactor: np.ndarray | None = None) -> Similarity:
    """Least-squares similarity from the used coordinates of matched points.

    ``used`` (N, 3) bool selects the known coordinates in the fit; ``sigma`` (N, 3)
    their std (None: unit weights).  ``cofactor`` (n_used, n_used), when given, is the
    full cofactor matrix of the used coordinates (row-major order; e.g. the control's
    s^2 plus a strip's point covariance at object scale): the weights are then its
    inverse, and the statistics are those of the decorrelated coordinates
    W (l - f), W = cofactor^(-1/2) (the symmetric root, so that each decorrelated
    coordinate stays nearest its own: its test names that coordinate).  Raises
    ModelError when the control cannot determine the seven parameters.
    """
    lv = levels or Levels()
    m = np.asarray(model_xyz, float).reshape(-1, 3)
    o = np.asarray(known_xyz, float).reshape(-1, 3)
    used = np.asarray(used, bool).reshape(-1, 3)
    n_obs = int(used.sum())
    if n_obs < 7:
        raise ModelError(f"the control gives {n_obs} coordinate{'s' if n_obs != 1 else ''}; "
                         "expected at least 7 (e.g. two full control points and one height) "
                         "to determine the scale, three rotations and three shifts")
    any_used = used.any(axis=1)
    if _on_one_line(m[any_used]):
        raise ModelError("the control points lie on one line; expected at least three "
                         "points not on one line: a rotation about that line is not "
                         "determined")
    h = used[:, 0] & used[:, 1]
    if int(h.sum()) < 2:
        raise ModelError(f"the control has {int(h.sum())} point(s) with X and Y; expected at "
                         "least 2 to determine the scale and kappa")
    if int(used[:, 2].sum()) < 3 or _on_one_line(m[used[:, 2]][:, :2]):
        raise ModelError("the control has fewer than three heights (Z) not on one line; "
                         "expected at least three to determine omega and phi")
    full = used.all(axis=1)
    if full.sum() >= 3 and not _on_one_line(m[full]):
        start, p = "closed form: SVD (Horn / Arun / Umeyama) of the full control points", \
            _procrustes(m[full], o[full])
    else:
        start, p = "closed form: plane Helmert of the X, Y points, t_z from the heights", \
            _plane_helmert(m[h], o[h], m[used[:, 2], 2], o[used[:, 2], 2])
    start_params = p.copy()
    sig = np.ones_like(m) if sigma is None else np.asarray(sigma, float).reshape(-1, 3)
    w = 1.0 / sig**2
    lv_obs = used.ravel()
    pw = w.ravel()[lv_obs]
    root = None  # W = cofactor^(-1/2), symmetric
    if cofactor is not None:
        ev, vec = np.linalg.eigh(np.asarray(cofactor, float))
        if not ev.min() > 0:
            raise ModelError("the cofactor matrix of the control coordinates is not "
                             "positive definite")
        root = (vec / np.sqrt(ev)[None, :]) @ vec.T
        pw = np.ones(n_obs)
    it = 0
    while it < max_iter:
        it += 1
        a = design_matrix(p, m).reshape(-1, 7)[lv_obs]
        resid = (transform(p, m) - o).ravel()[lv_obs]  # v at p
        if root is not None:
            a, resid = root @ a, root @ resid
        n_mat = a.T @ (a * pw[:, None])
        try:
            dp = -np.linalg.solve(n_mat, a.T @ (pw * resid))
        except np.linalg.LinAlgError:
            raise ModelError("the control does not determine the similarity (singular "
                             "normal equations); expected points spread in X, Y and Z") from None
        p = p + dp
        if np.max(np.abs(dp) / np.maximum(1.0, np.abs(p))) < tol:
            break
    a = design_matrix(p, m).reshape(-1, 7)[lv_obs]
    if root is not None:
        a = root @ a
    n_mat = a.T @ (a * pw[:, None])
    if np.linalg.cond(n_mat) > 1e14:
        raise ModelError("the control does not determine the similarity (normal equations "
                         "near-singular); expected points spread in X, Y and Z")
    q = np.linalg.inv(n_mat)
    v_all = transform(p, m) - o
    v = v_all.ravel()[lv_obs]
    if root is not None:
        v = root @ v
    vtpv = float(np.sum(pw * v * v))
    dof = n_obs - 7
    stats = stack_stats(a[None], pw[None], v[None], q[None], np.array([vtpv]), dof,
                        sigma0_prior=sigma0, levels=lv)
    obs, gt = split(stats, 0, lv, dof)
    m0 = float(np.sqrt(vtpv / dof)) if dof > 0 else None
    return Similarity(p, q, sigma0, m0, dof, start, start_params, it, tuple(points), used,
                      v_all, w, obs, gt, lv, None if root is None else root @ root)


def used_of_roles(roles: tuple[str, ...]) -> np.ndarray:
    """(N, 3) bool: the coordinates each role puts in the fit."""
    return np.array([ROLE_USE[r] for r in roles], bool).reshape(-1, 3)


def camera_in_object(sim: Similarity, centre_m: np.ndarray, m_model: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """A camera's object-space centre and rotation M_o = M_m R^T."""
    c = transform(sim.params, np.asarray(centre_m, float)[None])[0]
    return c, np.asarray(m_model, float) @ sim.rotation.T
