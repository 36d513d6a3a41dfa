"""Absolute orientation: the 7-parameter similarity from model to object space.

Convention (named here, in the record and in docs/strips.md):

* r_o = lambda R r_m + t: a model point r_m (model system of ``roorient orient``,
  Kraus: X along the base, Z up) goes to the object point r_o; lambda dimensionless
  (object unit per model unit), t in the object unit, angles in radians;
* the angles are those of one of two matrices (``ANGLES``), built from the elementary
  matrices of ``roorient.rotation`` (Wolf & Dewitt: R1 = M_omega, R2 = M_phi,
  R3 = M_kappa):

  - ``object-to-model`` (the default; Wolf & Dewitt, Kraus, B. A. Dewitt's 3DCONF):
    M = R3(kappa) R2(phi) R1(omega) = ``rotation_matrix(omega, phi, kappa)`` turns object
    into model axes, r_m ~ M (r_o - t), so R = M^T: X = s M^T x + T.  It is the
    object-to-image form that orient and strip use for the photos;
  - ``model-to-object`` (Lichti): R = R3(kappa) R2(phi) R1(omega) itself;

  ``Similarity.rotation`` is R (model to object) in either;
* a camera whose model rotation is M_m (u ~ M_m (P_m - C_m)) has the object-space
  rotation M_o = M_m R^T and centre C_o = lambda R C_m + t.

Estimation: Gauss-Markov least squares of the used control coordinates
(l = known X, Y and/or Z; v = transformed - known; weights 1/s^2 from sx, sy, sz, else 1,
or the inverse of a full cofactor matrix).  The model coordinates are held fixed.  The
problem is solved about the centroid of the control's model points (r_m - c, so that a
model far from its origin does not tie the rotations to the shifts) by QR of the weighted,
column-scaled design matrix; the geometry is judged by the condition number of the
column-scaled normal matrix with unit weights (``GEOMETRY_COND``), so that neither the
units, nor an offset, nor one very precise coordinate counts as a weak geometry.  The
iteration starts from a closed form, so no approximate values are needed: Horn's absolute
orientation by the SVD (Arun, Huang & Blostein 1987; Umeyama 1991 for the scale) of the
points with all three coordinates used when there are at least three not on one line;
otherwise a plane Helmert transformation of the points with X, Y used (omega = phi = 0)
and t_z from the points with Z used.  Statistics (global test, redundancy numbers,
Baarda's w or Pope's tau, MDB) come from ``roorient.stats.stack_stats``.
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
#: the two conventions of the angles (see the module docstring); the first is the default
ANGLES: tuple[str, ...] = ("object-to-model", "model-to-object")
DEFAULT_ANGLES = ANGLES[0]
TOL = 1e-12
MAX_ITER = 30
#: a column-scaled unit-weight normal matrix above this condition number: weak geometry
GEOMETRY_COND = 1e10
#: the largest ratio of the largest to the smallest std of the control coordinates
SIGMA_RANGE = 1e10


def _check_angles(angles: str) -> None:
    if angles not in ANGLES:
        raise ValueError(f"angles {angles!r}; expected one of {', '.join(ANGLES)}")


def rotation_of(angles3: np.ndarray, angles: str = DEFAULT_ANGLES) -> np.ndarray:
    """R (model to object) of the three angles in the convention ``angles``."""
    _check_angles(angles)
    m = rotation_matrix(*(float(a) for a in angles3))
    return m.T if angles == "object-to-model" else m


def angles_of(r: np.ndarray, angles: str = DEFAULT_ANGLES) -> tuple[float, float, float]:
    """The three angles of R (model to object) in the convention ``angles``."""
    _check_angles(angles)
    r = np.asarray(r, float)
    return angles_from_matrix(r.T if angles == "object-to-model" else r)


def _rotation_derivatives(angles3: np.ndarray, angles: str) -> tuple[np.ndarray, ...]:
    d = rotation_derivatives(*(float(a) for a in angles3))
    return tuple(x.T for x in d) if angles == "object-to-model" else d


def transform(params: np.ndarray, xyz: np.ndarray, angles: str = DEFAULT_ANGLES) -> np.ndarray:
    """r_o = lambda R r_m + t for rows of model points."""
    r = rotation_of(np.asarray(params[1:4], float), angles)
    return float(params[0]) * (np.asarray(xyz, float) @ r.T) + np.asarray(params[4:7], float)


def design_matrix(params: np.ndarray, xyz: np.ndarray, angles: str = DEFAULT_ANGLES
                  ) -> np.ndarray:
    """d r_o / d params, shape (N, 3, 7)."""
    lam = float(params[0])
    r = rotation_of(np.asarray(params[1:4], float), angles)
    d_om, d_ph, d_ka = _rotation_derivatives(np.asarray(params[1:4], float), angles)
    xyz = np.asarray(xyz, float).reshape(-1, 3)
    a = np.zeros((len(xyz), 3, 7))
    a[:, :, 0] = xyz @ r.T
    a[:, :, 1] = lam * (xyz @ d_om.T)
    a[:, :, 2] = lam * (xyz @ d_ph.T)
    a[:, :, 3] = lam * (xyz @ d_ka.T)
    a[:, :, 4:] = np.eye(3)
    return a


def _procrustes(m: np.ndarray, o: np.ndarray, angles: str) -> np.ndarray:
    """Closed form (SVD): o ~ lambda R m + t for points with all coordinates."""
    mc, oc = m.mean(axis=0), o.mean(axis=0)
    dm, do = m - mc, o - oc
    u, s, vt = np.linalg.svd(do.T @ dm)
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt)) or 1.0])
    r = u @ d @ vt
    lam = float(np.trace(np.diag(s) @ d) / np.sum(dm * dm))
    t = oc - lam * (r @ mc)
    return np.array([lam, *angles_of(r, angles), *t])


def _plane_helmert(m: np.ndarray, o: np.ndarray, mz: np.ndarray, oz: np.ndarray,
                   angles: str) -> np.ndarray:
    """Closed form with omega = phi = 0: X, Y by a plane Helmert, t_z from the heights."""
    mc, oc = m.mean(axis=0), o.mean(axis=0)
    zm = (m[:, 0] - mc[0]) + 1j * (m[:, 1] - mc[1])
    zo = (o[:, 0] - oc[0]) + 1j * (o[:, 1] - oc[1])
    c = np.sum(zo * np.conj(zm)) / np.sum(np.abs(zm) ** 2)  # lambda exp(i theta)
    lam, theta = float(abs(c)), float(np.angle(c))
    # R turns the model actively by +theta about Z: R = M_kappa(-theta) = M_kappa(theta)^T
    kappa = theta if angles == "object-to-model" else -theta
    r = rotation_of(np.array([0.0, 0.0, kappa]), angles)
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
    """A solved absolute orientation (angles in radians, in the convention ``angles``)."""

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
    angles: str = DEFAULT_ANGLES  # the convention of params[1:4]
    condition: float = float("nan")  # of the column-scaled unit-weight normal matrix

    @property
    def p_used(self) -> np.ndarray:
        """P of the used coordinates (row-major order): diagonal unless ``weight_matrix``."""
        if self.weight_matrix is not None:
            return self.weight_matrix
        return np.diag(self.weights.ravel()[self.used.ravel()])

    @property
    def rotation(self) -> np.ndarray:
        """R, model to object (r_o = lambda R r_m + t), whatever the angles' convention."""
        return rotation_of(self.params[1:4], self.angles)

    @property
    def std(self) -> np.ndarray:
        s = self.sigma0 if self.sigma0 is not None else (self.m0 or float("nan"))
        return np.sqrt(np.diag(self.cofactor)) * s

    @property
    def covariance(self) -> np.ndarray:
        s = self.sigma0 if self.sigma0 is not None else (self.m0 or float("nan"))
        return self.cofactor * s * s

    def apply(self, xyz: np.ndarray) -> np.ndarray:
        return transform(self.params, xyz, self.angles)

    def design(self, xyz: np.ndarray) -> np.ndarray:
        """d r_o / d params at the solution, (N, 3, 7)."""
        return design_matrix(self.params, xyz, self.angles)


def _check_control(m: np.ndarray, o: np.ndarray, used: np.ndarray,
                   sigma: np.ndarray | None) -> None:
    """Refuse, in words, control that cannot determine the seven parameters."""
    n_obs = int(used.sum())
    if n_obs < 7:
        raise ModelError(f"the control gives {n_obs} coordinate{'s' if n_obs != 1 else ''}; "
                         "expected at least 7 (e.g. two full control points and one height) "
                         "to determine the scale, three rotations and three shifts")
    for what, arr in (("model", m), ("control", o)):
        if not np.isfinite(arr[used]).all():
            raise ModelError(f"a used {what} coordinate is not a finite number; expected "
                             "finite coordinates")
    if sigma is not None:
        s = sigma[used]
        if not (np.isfinite(s).all() and (s > 0).all()):
            raise ModelError("a used std (sx, sy, sz) is not a positive finite number")
        if s.max() > SIGMA_RANGE * s.min():
            raise ModelError(f"the std of the control coordinates range from {s.min():.3g} "
                             f"to {s.max():.3g}; expected at most {SIGMA_RANGE:.0e} between "
                             "them (the weights 1/s^2 would overflow the arithmetic)")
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


def _scaled_solve(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Least squares a x ~ b by QR of the column-scaled a: x, (a^T a)^-1, cond of the
    scaled normal matrix."""
    col = np.sqrt(np.sum(a * a, axis=0))
    col = np.where(col > 0, col, 1.0)
    q, r = np.linalg.qr(a / col)
    sv = np.linalg.svd(r, compute_uv=False)
    cond = float((sv[0] / sv[-1]) ** 2) if sv[-1] > 0 else float("inf")
    if not np.isfinite(cond) or cond > 1e30:
        raise np.linalg.LinAlgError("singular")
    r_inv = np.linalg.inv(r)
    x = (r_inv @ (q.T @ b)) / col
    qs = (r_inv @ r_inv.T) / np.outer(col, col)
    return x, qs, cond


def _uncentre(p_c: np.ndarray, q_c: np.ndarray, c: np.ndarray, angles: str
              ) -> tuple[np.ndarray, np.ndarray]:
    """(p, Q) of r_o = lambda R r_m + t from those about the centroid c:
    t = t_c - lambda R c."""
    jac = np.eye(7)
    jac[4:, :4] = -design_matrix(p_c, c[None], angles)[0][:, :4]
    p = p_c.copy()
    p[4:] = p_c[4:] - float(p_c[0]) * (rotation_of(p_c[1:4], angles) @ c)
    return p, jac @ q_c @ jac.T


def solve_similarity(points: tuple[str, ...], model_xyz: np.ndarray, known_xyz: np.ndarray,
                     used: np.ndarray, sigma: np.ndarray | None = None, *,
                     sigma0: float | None = None, levels: Levels | None = None,
                     tol: float = TOL, max_iter: int = MAX_ITER,
                     cofactor: np.ndarray | None = None,
                     angles: str = DEFAULT_ANGLES) -> Similarity:
    """Least-squares similarity from the used coordinates of matched points.

    ``used`` (N, 3) bool selects the known coordinates in the fit; ``sigma`` (N, 3)
    their std (None: unit weights).  ``cofactor`` (n_used, n_used), when given, is the
    full cofactor matrix of the used coordinates (row-major order; e.g. the control's
    s^2 plus a model's point covariance at object scale): the weights are then its
    inverse, and the statistics are those of the decorrelated coordinates
    W (l - f), W = cofactor^(-1/2) (the symmetric root, so that each decorrelated
    coordinate stays nearest its own: its test names that coordinate).  ``angles``:
    the convention of the angles (``ANGLES``).  Raises ModelError when the control
    cannot determine the seven parameters.
    """
    _check_angles(angles)
    lv = levels or Levels()
    m = np.asarray(model_xyz, float).reshape(-1, 3)
    o = np.asarray(known_xyz, float).reshape(-1, 3)
    used = np.asarray(used, bool).reshape(-1, 3)
    sig = None if sigma is None else np.asarray(sigma, float).reshape(-1, 3)
    _check_control(m, o, used, sig)
    n_obs = int(used.sum())
    centre = m[used.any(axis=1)].mean(axis=0)
    mc = m - centre  # about the centroid: the rotations are not tied to the shifts
    h = used[:, 0] & used[:, 1]
    full = used.all(axis=1)
    if full.sum() >= 3 and not _on_one_line(mc[full]):
        start = "closed form: SVD (Horn / Arun / Umeyama) of the full control points"
        p = _procrustes(mc[full], o[full], angles)
    else:
        start = "closed form: plane Helmert of the X, Y points, t_z from the heights"
        p = _plane_helmert(mc[h], o[h], mc[used[:, 2], 2], o[used[:, 2], 2], angles)
    lv_obs = used.ravel()
    geo = design_matrix(p, mc, angles).reshape(-1, 7)[lv_obs]
    geometry = _scaled_solve(geo, np.zeros(len(geo)))[2] if np.isfinite(geo).all() else np.inf
    if not geometry <= GEOMETRY_COND:
        raise ModelError("the control does not determine the similarity (condition number "
                         f"{geometry:.3g} of the scaled normal equations); expected points "
                         "spread in X, Y and Z")
    w = 1.0 / (np.ones_like(m) if sig is None else sig) ** 2
    pw = w.ravel()[lv_obs]
    root = None  # W = cofactor^(-1/2), symmetric
    if cofactor is not None:
        ev, vec = np.linalg.eigh(np.asarray(cofactor, float))
        if not ev.min() > 0:
            raise ModelError("the cofactor matrix of the control coordinates is not "
                             "positive definite")
        root = (vec / np.sqrt(ev)[None, :]) @ vec.T
        pw = np.ones(n_obs)
    sw = np.sqrt(pw)

    def weighted(p_now: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a_now = design_matrix(p_now, mc, angles).reshape(-1, 7)[lv_obs]
        r_now = (transform(p_now, mc, angles) - o).ravel()[lv_obs]  # v at p
        if root is not None:
            a_now, r_now = root @ a_now, root @ r_now
        return a_now, r_now

    start_params = _uncentre(p, np.zeros((7, 7)), centre, angles)[0]
    it = 0
    with np.errstate(all="ignore"):
        while it < max_iter:
            it += 1
            a, resid = weighted(p)
            try:
                dp = -_scaled_solve(a * sw[:, None], resid * sw)[0]
            except np.linalg.LinAlgError:
                raise ModelError("the control does not determine the similarity (singular "
                                 "normal equations); expected points spread in X, Y and "
                                 "Z") from None
            if not np.isfinite(dp).all():
                raise ModelError("the similarity did not converge (a non-finite step); "
                                 "expected control that a similarity can fit")
            p = p + dp
            if np.max(np.abs(dp) / np.maximum(1.0, np.abs(p))) < tol:
                break
        a, v = weighted(p)
        q_c = _scaled_solve(a * sw[:, None], v * sw)[1]
    p_u, q = _uncentre(p, q_c, centre, angles)
    v_all = transform(p_u, m, angles) - o
    vtpv = float(np.sum(pw * v * v))
    dof = n_obs - 7
    stats = stack_stats(a[None], pw[None], v[None], q_c[None], np.array([vtpv]), dof,
                        sigma0_prior=sigma0, levels=lv)
    obs, gt = split(stats, 0, lv, dof)
    m0 = float(np.sqrt(vtpv / dof)) if dof > 0 else None
    return Similarity(p_u, q, sigma0, m0, dof, start, start_params, it, tuple(points), used,
                      v_all, w, obs, gt, lv, None if root is None else root @ root, angles,
                      geometry)


def used_of_roles(roles: tuple[str, ...]) -> np.ndarray:
    """(N, 3) bool: the coordinates each role puts in the fit."""
    return np.array([ROLE_USE[r] for r in roles], bool).reshape(-1, 3)


def camera_in_object(sim: Similarity, centre_m: np.ndarray, m_model: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """A camera's object-space centre and rotation M_o = M_m R^T."""
    c = sim.apply(np.asarray(centre_m, float)[None])[0]
    return c, np.asarray(m_model, float) @ sim.rotation.T
