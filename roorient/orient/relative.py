"""Rigorous dependent relative orientation from image coordinates (Jochmann's method).

Convention (kept exactly; the README section "roorient orient" says the same):

* Image coordinates (x, y) are reduced to the principal point, right-handed,
  with the image plane at z = -c: the image vector is u = (x, y, -c), in the
  unit of c.
* omega about x, phi about y, kappa about z; the object-to-image rotation is
  M = M_kappa M_phi M_omega (Wolf & Dewitt, Kraus; see ``roorient.rotation``).
  A ray in the model is r = M^T u.
* Dependent relative orientation: the left image is fixed (M1 = I, projection
  centre at the origin); the right projection centre is at B = (bx, by, bz)
  with rotation M2(omega, phi, kappa).  bx is fixed (default: the mean
  x-parallax mean(x1 - x2), which puts the model at about image scale).
* Model system (Kraus): X along bx, Z up (points below the cameras have
  Z < 0), Y completing a right-handed system.  Model coordinates are reported
  in this system.
* The paper's model system has z towards the nadir: x_p = X, y_p = -Y,
  z_p = -Z (a 180 degree rotation about X, still right-handed), so the paper's
  y-parallax is p_y = -(Y_right - Y_left).

Sign relations (verified numerically in tests/test_orient_signs.py): the
paper's differential elements describe the right projector's departure from
the parallax-free orientation; at the normal case a departure of the totals
(d by, d bz, d kappa, d phi, d omega) is picked up as

    db_y = -d by,  db_z = -d bz,  dkappa = -d kappa,  dphi = -d phi,
    domega = -d omega.

In words: db_y, db_z are the right centre's shift along the paper's y and z
(= -Y, -Z); dkappa, dphi are right-handed rotations of the right bundle about
the paper's z and y (= -Z, -Y); domega is a rotation about X of the opposite
sense to omega (eq. (1) gives a right-handed rotation about x the coefficient
-((z - z_d) + y (y - y_d)/z), so the paper's domega is left-handed about x).
The correction applied is therefore the rigid motion that removes the
departure: a rotation by (-domega, -dphi, -dkappa) about (X, Y, Z) of the
right bundle about (bx, 0, 0) and a shift (0, -db_y, -db_z), undone.

Iteration: (1) intersect the rays (X and Z of both rays agree; the
y-parallax is the difference of their Y); (2) solve eq. (1) about the
diagonalising centre with the adjust code (``roorient.adjustment.stream.prepare`` and
``solve_group``); (3) take the base-centred elements of eq. (2) and apply
them; (4) repeat until the largest correction (db_y/bx, db_z/bx and the
angles, all dimensionless) is below ``tol``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.adjustment.stream import adjust
from roorient.errors import GeometryError, InputError, ModelError
from roorient.io.images import ImagePair
from roorient.io.parallax import ParsedModel
from roorient.model import ELEMENTS
from roorient.orient.result import OrientResult
from roorient.result import AdjustmentResult
from roorient.rotation import angles_from_matrix, rotation_matrix, small_rotation

#: the totals, in this order: lengths (unit of c, model scale) and radians
TOTALS: tuple[str, ...] = ("by", "bz", "omega", "phi", "kappa")
TOL = 1e-10
MAX_ITER = 50


@dataclass(frozen=True)
class Intersection:
    """The two rays of every point, intersected in X and Z (Kraus system)."""

    X: np.ndarray
    Y: np.ndarray  # mean of the two rays' Y
    Z: np.ndarray
    pY: np.ndarray  # Y_right - Y_left (Kraus); the paper's p_y is -pY
    lam1: np.ndarray
    lam2: np.ndarray


def rays(x1: np.ndarray, y1: np.ndarray, x2: np.ndarray, y2: np.ndarray, c: float,
         theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Model-space rays r1 = u1 (left, M1 = I) and r2 = M2^T u2, shape (N, 3)."""
    u1 = np.column_stack([x1, y1, np.full_like(x1, -c)])
    u2 = np.column_stack([x2, y2, np.full_like(x2, -c)])
    m2 = rotation_matrix(theta[2], theta[3], theta[4])
    return u1, u2 @ m2  # rows: (M2^T u)^T = u^T M2


def intersect(x1: np.ndarray, y1: np.ndarray, x2: np.ndarray, y2: np.ndarray, c: float,
              bx: float, theta: np.ndarray) -> Intersection:
    """Solve lam1 r1 - lam2 r2 = B in X and Z; p_Y is the Y gap between the rays."""
    r1, r2 = rays(x1, y1, x2, y2, c, theta)
    by, bz = theta[0], theta[1]
    d = r1[:, 2] * r2[:, 0] - r1[:, 0] * r2[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        lam1 = (r2[:, 0] * bz - r2[:, 2] * bx) / d
        lam2 = (r1[:, 0] * bz - r1[:, 2] * bx) / d
    y_left = lam1 * r1[:, 1]
    y_right = by + lam2 * r2[:, 1]
    return Intersection(lam1 * r1[:, 0], 0.5 * (y_left + y_right), lam1 * r1[:, 2],
                        y_right - y_left, lam1, lam2)


@dataclass(frozen=True)
class CheckedPair:
    """Checked input of one orientation."""

    name: str
    source: str | None
    points: tuple[str, ...]
    lines: tuple[int, ...]
    x1: np.ndarray
    y1: np.ndarray
    x2: np.ndarray
    y2: np.ndarray
    sigma: np.ndarray | None
    c: float
    bx: float
    unit: str

    @property
    def n_points(self) -> int:
        return len(self.points)

    def where(self, i: int) -> str:
        src = self.source or self.name
        if self.lines:
            return f"{src}:{self.lines[i]}"
        return f"{src}: point {self.points[i]}"


def _check_front(pair: CheckedPair, inter: Intersection, theta: np.ndarray) -> None:
    bad = np.flatnonzero(~((inter.lam1 > 0) & (inter.lam2 > 0)))
    parallel = np.flatnonzero(~(np.isfinite(inter.lam1) & np.isfinite(inter.lam2)))
    if parallel.size:  # rays parallel at these totals: the point is at infinity (F19)
        i = int(parallel[0])
        raise ModelError(
            f"the rays of point '{pair.points[i]}' are parallel (at infinity) at by="
            f"{theta[0]:.4g}, bz={theta[1]:.4g}, omega={theta[2]:.4g}, phi={theta[3]:.4g}, "
            f"kappa={theta[4]:.4g}; expected points at a finite distance: remove it",
            model=pair.name, source=pair.where(i))
    if bad.size:
        i = int(bad[0])
        raise ModelError(
            f"point '{pair.points[i]}' lies behind a camera or its rays do not meet "
            f"(scale factors {inter.lam1[i]:.3g}, {inter.lam2[i]:.3g} at by={theta[0]:.4g}, "
            f"bz={theta[1]:.4g}, omega={theta[2]:.4g}, phi={theta[3]:.4g}, "
            f"kappa={theta[4]:.4g}); expected rays meeting in front of both cameras: check "
            "the signs of the coordinates (image plane at z = -c), the focal length and "
            "that the left image comes first",
            model=pair.name, source=pair.where(i),
        )


def parallax_gradient(pair: CheckedPair, theta: np.ndarray) -> np.ndarray:
    """d p_Y / d(x1, y1, x2, y2) for every point, shape (N, 4) (analytic).

    p_Y = f / D with f = B . (r1 x r2) and D = (r1 x r2)_Y (the intersection in X
    and Z solved by Cramer's rule), so d p_Y = (d f - p_Y d D) / D with
    d f / d r1 = r2 x B, d D / d r1 = r2 x e_Y, d f / d r2 = B x r1,
    d D / d r2 = e_Y x r1, and d / d u2 = M2 d / d r2.
    """
    r1, r2 = rays(pair.x1, pair.y1, pair.x2, pair.y2, pair.c, theta)
    b = np.array([pair.bx, theta[0], theta[1]])
    e_y = np.array([0.0, 1.0, 0.0])
    cross = np.cross(r1, r2)
    d = cross[:, 1]
    py = (cross @ b) / d
    g1 = (np.cross(r2, b) - py[:, None] * np.cross(r2, e_y)) / d[:, None]
    g2 = (np.cross(b, r1) - py[:, None] * np.cross(e_y, r1)) / d[:, None]
    m2 = rotation_matrix(theta[2], theta[3], theta[4])
    g2 = g2 @ m2.T  # rows: (M2 g)^T
    return np.column_stack([g1[:, :2], g2[:, :2]])


def _sigma_py(pair: CheckedPair, theta: np.ndarray) -> np.ndarray:
    """Std of p_Y from the image sigma: sigma * |d p_Y / d(x1, y1, x2, y2)|."""
    assert pair.sigma is not None
    g = parallax_gradient(pair, theta)
    return pair.sigma * np.sqrt((g * g).sum(axis=1))


def differential(pair: CheckedPair, theta: np.ndarray, options: AdjustOptions,
                  sigma_py: np.ndarray | None = None
                  ) -> tuple[AdjustmentResult, Intersection, np.ndarray | None]:
    """Steps 1-2 at the totals ``theta``: intersect the rays, then adjust eq. (1) in the
    paper's system (x = X, y = -Y, z = -Z, p_y = -pY) with the adjust code.

    Returns the adjustment (its ``base_x`` are the base-centred differential
    elements: the departure of ``theta`` from the parallax-free orientation),
    the intersection and the y-parallax sigmas used (None: unit weights).
    """
    inter = intersect(pair.x1, pair.y1, pair.x2, pair.y2, pair.c, pair.bx, theta)
    _check_front(pair, inter, theta)
    if pair.sigma is not None and sigma_py is None:
        sigma_py = _sigma_py(pair, theta)
    model = ParsedModel(
        name=pair.name, source=pair.source, points=pair.points,
        x=inter.X, y=-inter.Y, z=-inter.Z, py=-inter.pY,  # the paper's system (z to nadir)
        sigma=sigma_py, base=pair.bx, unit=pair.unit, lines=pair.lines,
    )
    try:
        res = adjust(model, options=options)  # the adjust pipeline, a stack of one
    except GeometryError as exc:
        raise GeometryError(exc.message, model=pair.name, source=pair.source) from None
    return res, inter, sigma_py


def apply_correction(theta: np.ndarray, bx: float, x_base: np.ndarray) -> np.ndarray:
    """Step 3: remove the departure (db_y, db_z, dkappa, dphi, domega) from the totals.

    The departure is the rigid motion of the right bundle: a rotation by
    (-domega, -dphi, -dkappa) about the model axes (X, Y, Z) through (bx, 0, 0)
    followed by the shift (0, -db_y, -db_z) (the sign relations of the module
    docstring).  Undoing it moves the centre and turns the bundle; the centre is
    then rescaled along the base to keep bx (a scale change of the base does not
    change the orientation).
    """
    db_y, db_z, dkappa, dphi, domega = (float(v) for v in x_base)
    r_dep = small_rotation(np.array([-domega, -dphi, -dkappa]))
    p0 = np.array([bx, 0.0, 0.0])
    centre = np.array([bx, theta[0], theta[1]])
    shift = np.array([0.0, -db_y, -db_z])
    true_centre = r_dep.T @ (centre - p0 - shift) + p0
    scale = bx / true_centre[0]
    m_new = rotation_matrix(theta[2], theta[3], theta[4]) @ r_dep
    omega, phi, kappa = angles_from_matrix(m_new)
    return np.array([true_centre[1] * scale, true_centre[2] * scale, omega, phi, kappa])


def _max_correction(x_base: np.ndarray, bx: float) -> float:
    return float(max(abs(x_base[0]) / bx, abs(x_base[1]) / bx, *np.abs(x_base[2:])))


def total_jacobian(pair: CheckedPair, theta: np.ndarray, options: AdjustOptions,
                   sigma_py: np.ndarray | None) -> np.ndarray:
    """K = (d x_base / d theta)^-1: from the paper's differential elements to the totals.

    Central differences of the whole step 1-2 (intersection and the adjust
    code) at the solution, with the weights held fixed.  The estimate's error
    is theta_hat - theta = -K (x_base error), so Cov(theta) = K Q_base K^T s0^2.
    """
    steps = np.array([1e-6 * pair.bx, 1e-6 * pair.bx, 1e-6, 1e-6, 1e-6])
    dxdt = np.empty((5, 5))
    for j in range(5):
        up, dn = theta.copy(), theta.copy()
        up[j] += steps[j]
        dn[j] -= steps[j]
        xu = differential(pair, up, options, sigma_py)[0].base_x
        xd = differential(pair, dn, options, sigma_py)[0].base_x
        dxdt[:, j] = (xu - xd) / (2 * steps[j])
    return np.linalg.inv(dxdt)


def check_pair(pair: ImagePair, focal: float | None = None, bx: float | None = None) -> CheckedPair:
    """Validate an ``ImagePair`` and fix c and bx; raises InputError/ModelError."""
    if pair.error is not None:
        raise ModelError(pair.error, model=pair.name, source=pair.source, line=pair.error_line)
    c = focal if focal is not None else pair.focal
    if c is None:
        raise InputError(f"pair '{pair.name}' has no focal length; give --focal or a "
                         "'# focal: ...' line", source=pair.source)
    if not (np.isfinite(c) and c > 0):
        raise ModelError(f"focal length is {c:g}; expected a positive principal distance",
                         model=pair.name, source=pair.source)
    n = pair.n
    if n < 5:
        raise ModelError(f"pair '{pair.name}' has {n} point{'s' if n != 1 else ''}; expected "
                         "at least 5 to determine by, bz, omega, phi, kappa",
                         model=pair.name, source=pair.source)
    base = bx if bx is not None else (pair.bx if pair.bx is not None
                                      else float(np.mean(pair.x1 - pair.x2)))
    if not (np.isfinite(base) and base > 0):
        what = "--bx" if bx is not None or pair.bx is not None else "the mean x-parallax x1 - x2"
        raise ModelError(f"{what} is {base:g}; expected a positive base: the right image must "
                         "be the second (x2, y2), taken in +X from the left one",
                         model=pair.name, source=pair.source)
    checked = CheckedPair(pair.name, pair.source, pair.points, pair.lines,
                          np.asarray(pair.x1, float), np.asarray(pair.y1, float),
                          np.asarray(pair.x2, float), np.asarray(pair.y2, float),
                          None if pair.sigma is None else np.asarray(pair.sigma, float),
                          float(c), float(base), pair.unit)
    _check_parallax(checked)
    return checked


#: a point whose image coordinates differ by less than this fraction of c (x1 = x2 and
#: y1 = y2) has parallel rays at the start (no rotation): it is "at infinity"
MIN_PARALLAX = 1e-9


def _check_parallax(p: CheckedPair) -> None:
    """Points with (almost) no x-parallax have parallel rays: they lie at infinity, and the
    model coordinates of the intersection overflow.  Name them (issue 17, F19)."""
    far = np.flatnonzero(~(np.hypot(p.x1 - p.x2, p.y1 - p.y2) > MIN_PARALLAX * p.c))
    if far.size:
        names = ", ".join(f"'{p.points[i]}'" for i in far[:5].tolist())
        more = f" and {far.size - 5} more" if far.size > 5 else ""
        raise ModelError(
            f"point{'s' if far.size > 1 else ''} {names}{more} of {p.n_points} "
            f"{'have' if far.size > 1 else 'has'} no parallax (x1 = x2 and y1 = y2: at "
            "infinity, or the same image twice); expected points at a finite distance, "
            "seen from two camera positions: remove them",
            model=p.name, source=p.where(int(far[0])))


def orient_pair(
    pair: ImagePair,
    *,
    focal: float | None = None,
    bx: float | None = None,
    sigma0: float | None = None,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    start: np.ndarray | None = None,
    std: bool = True,
) -> OrientResult:
    """Orient one pair.  Raises InputError/ModelError for unusable input; a run
    that does not converge returns a result with ``converged=False``,
    ``status='failed'`` and the iteration history."""
    p = check_pair(pair, focal, bx)
    options = AdjustOptions(base=p.bx, centre="diagonal", sigma0=sigma0)
    theta = np.zeros(5) if start is None else np.asarray(start, float).copy()
    history: list[dict[str, Any]] = []
    error: str | None = None
    converged = False
    res, inter, sig = differential(p, theta, options)
    for k in range(1, max_iter + 1):
        x_base = res.base_x
        corr = _max_correction(x_base, p.bx)
        theta = apply_correction(theta, p.bx, x_base)
        history.append({"iteration": k, "corrections": dict(zip(ELEMENTS, x_base)),
                        "max_correction": corr, "m0": res.m0,
                        "rms_py": float(np.sqrt(np.mean(inter.pY ** 2))),
                        "totals": dict(zip(TOTALS, theta))})
        if not np.all(np.isfinite(theta)):
            error = f"the iteration diverged at iteration {k} (non-finite elements)"
            break
        try:
            res, inter, sig = differential(p, theta, options)
        except ModelError as exc:
            error = f"iteration {k} failed: {exc.message}"
            break
        if corr < tol:
            converged = True
            break
    if not converged and error is None:
        error = (f"did not converge in {max_iter} iterations: the largest correction was "
                 f"{history[-1]['max_correction']:.3g} > tolerance {tol:g} (see the iteration "
                 "history); check the point identifications and the focal length, or raise "
                 "--max-iter")
    k_mat = None
    if converged and std:
        k_mat = total_jacobian(p, theta, options, sig)
    return OrientResult.build(p, theta, res, inter, k_mat, converged, len(history), tol,
                              max_iter, tuple(history), error)


def orient(
    x1: Any, y1: Any, x2: Any, y2: Any, *, focal: float, bx: float | None = None,
    sigma: Any = None, points: Any = None, name: str = "pair", sigma0: float | None = None,
    tol: float = TOL, max_iter: int = MAX_ITER, std: bool = True,
) -> OrientResult:
    """Orient a pair given as arrays (image coordinates in the unit of ``focal``)."""
    a = [np.asarray(v, float).ravel() for v in (x1, y1, x2, y2)]
    n = len(a[0])
    pts = tuple(str(p) for p in points) if points is not None else tuple(
        str(i + 1) for i in range(n))
    sig = None
    if sigma is not None:
        sig = np.broadcast_to(np.asarray(sigma, float), (n,)).copy()
    pair = ImagePair(name=name, source=None, points=pts, x1=a[0], y1=a[1], x2=a[2], y2=a[3],
                     sigma=sig, focal=focal)
    return orient_pair(pair, bx=bx, sigma0=sigma0, tol=tol, max_iter=max_iter, std=std)


def project_pair(X: Any, Y: Any, Z: Any, *, focal: float, bx: float,
                 totals: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Image coordinates of model points (Kraus system) in both images: the inverse of
    the intersection, for synthetic data.  u ~ M (P - C), scaled to z = -c."""
    pts = np.column_stack([np.asarray(X, float), np.asarray(Y, float), np.asarray(Z, float)])
    t = np.asarray(totals, float)
    m2 = rotation_matrix(t[2], t[3], t[4])
    v1 = pts
    v2 = (pts - np.array([bx, t[0], t[1]])) @ m2.T
    if np.any(v1[:, 2] >= 0) or np.any(v2[:, 2] >= 0):
        raise ValueError("a point is not in front of both cameras (needs u_z < 0)")
    return (-focal * v1[:, 0] / v1[:, 2], -focal * v1[:, 1] / v1[:, 2],
            -focal * v2[:, 0] / v2[:, 2], -focal * v2[:, 1] / v2[:, 2])
