"""Interior orientation: measured fiducial marks (u, v) -> the fiducial system (x, y) in mm.

Transforms (u, v measured, in comparator or pixel units; x, y calibrated, mm):

* ``similarity`` (4): x = a u − b v + tx,  y = b u + a v + ty;
* ``affine`` (6, the default): x = a u + b v + tx,  y = c u + d v + ty;
* ``projective`` (8): x = (a u + b v + tx)/(g u + h v + 1),
  y = (c u + d v + ty)/(g u + h v + 1).

Least squares on the calibrated coordinates of every fiducial, observations ordered
x1, y1, x2, y2, ...; residual v = fitted − calibrated (as ``roorient.stats``: v = A x − l).
Unweighted (P = I, s0 in mm) unless a standard deviation is given: ``sigma_fiducial`` of
each calibrated coordinate (mm) and/or ``sigma_measured`` of each measured one (u, v
units); then each fiducial's (x, y) has the covariance
C = sigma_fiducial² I + sigma_measured² J Jᵀ (J = ∂(x, y)/∂(u, v), iterated with the
solution), the observations are decorrelated with the Cholesky factor of C, and s0 is a
ratio to those sigmas.  The covariance of the parameters is s0² (Aᵀ P A)⁻¹.  The
statistics (global test, redundancy numbers, Baarda's w / Pope's tau, MDB, outliers) are
``roorient.stats.stack_stats`` on that design matrix, as ``adjust`` has them.

Derived from the linear part J (for ``projective``, J at the centroid of the measured
marks): the scale of the u axis sqrt(a² + c²) (``scale_x``) and of the v axis
sqrt(b² + d²) (``scale_y``); the rotation atan2(c, a) of the u axis, counter-clockwise
from x; the non-orthogonality arcsin((a b + c d)/(scale_x scale_y)), 0 for perpendicular
axes; ``mirrored`` when det J < 0 (pixel rows counted downwards, for example).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from roorient.errors import ModelError
from roorient.interior.geometry import name_points, spread_problem
from roorient.stats import Levels, split, stack_stats

SCHEMA = "roorient/interior/1"
TRANSFORMS: dict[str, tuple[str, ...]] = {
    "similarity": ("a", "b", "tx", "ty"),
    "affine": ("a", "b", "c", "d", "tx", "ty"),
    "projective": ("a", "b", "c", "d", "tx", "ty", "g", "h"),
}
DEFAULT_TRANSFORM = "affine"
MAX_ITER = 30


def needed(transform: str) -> int:
    """The fewest fiducials that determine the transform (two equations each)."""
    return (len(TRANSFORMS[transform]) + 1) // 2


def apply(transform: str, params: Any, u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of measured (u, v) under the transform with ``params`` (in TRANSFORMS order)."""
    p = np.asarray(params, float)
    u, v = np.asarray(u, float), np.asarray(v, float)
    if transform == "similarity":
        a, b, tx, ty = p
        return a * u - b * v + tx, b * u + a * v + ty
    a, b, c, d, tx, ty = p[:6]
    den = 1.0 if transform == "affine" else p[6] * u + p[7] * v + 1.0
    return (a * u + b * v + tx) / den, (c * u + d * v + ty) / den


def _design(transform: str, p: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """∂(x1, y1, x2, y2, ...)/∂params at p: (2n, k)."""
    n = len(u)
    one, zero = np.ones(n), np.zeros(n)
    if transform == "similarity":
        rx = np.column_stack([u, -v, one, zero])
        ry = np.column_stack([v, u, zero, one])
    elif transform == "affine":
        rx = np.column_stack([u, v, zero, zero, one, zero])
        ry = np.column_stack([zero, zero, u, v, zero, one])
    else:
        x, y = apply(transform, p, u, v)
        den = p[6] * u + p[7] * v + 1.0
        rx = np.column_stack([u, v, zero, zero, one, zero, -x * u, -x * v]) / den[:, None]
        ry = np.column_stack([zero, zero, u, v, zero, one, -y * u, -y * v]) / den[:, None]
    a = np.empty((2 * n, rx.shape[1]))
    a[0::2], a[1::2] = rx, ry
    return a


def linear_part(transform: str, p: np.ndarray, u: float, v: float) -> np.ndarray:
    """J = ∂(x, y)/∂(u, v) at (u, v)."""
    if transform == "similarity":
        return np.array([[p[0], -p[1]], [p[1], p[0]]])
    if transform == "affine":
        return np.array([[p[0], p[1]], [p[2], p[3]]])
    x, y = apply(transform, p, u, v)
    den = p[6] * u + p[7] * v + 1.0
    return np.array([[p[0] - x * p[6], p[1] - x * p[7]],
                     [p[2] - y * p[6], p[3] - y * p[7]]]) / den


@dataclass(frozen=True)
class InteriorResult:
    """The interior orientation of one photo."""

    photo: str
    transform: str
    fiducials: tuple[str, ...]
    u: np.ndarray
    v: np.ndarray
    x: np.ndarray
    y: np.ndarray
    params: np.ndarray
    cov: np.ndarray | None  # s0² (Aᵀ P A)⁻¹ (None when f = 0)
    vx: np.ndarray  # residuals, mm (fitted − calibrated)
    vy: np.ndarray
    s0: float | None  # mm unweighted; a ratio to the sigmas when weighted
    redundancy: int
    weighted: bool
    sigma_fiducial: float | None
    sigma_measured: float | None
    sigma0: float | None
    levels: Levels
    stats: Any  # roorient.stats.ObservationStats over the 2n observations
    global_test: Any  # roorient.stats.GlobalTest or None
    source: str | None = None
    lines: tuple[int, ...] = ()
    iterations: int = 1
    rejected: tuple[dict[str, Any], ...] = ()  # fiducials removed by snooping, in order
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def std(self) -> np.ndarray:
        if self.cov is None:
            return np.full(len(self.params), np.nan)
        return np.sqrt(np.diag(self.cov))

    def to_fiducial(self, u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
        """Measured (u, v) of any point of this photo -> the fiducial system (mm)."""
        return apply(self.transform, self.params, u, v)

    def derived(self) -> dict[str, Any]:
        j = linear_part(self.transform, self.params, float(np.mean(self.u)),
                        float(np.mean(self.v)))
        sx, sy = math.hypot(j[0, 0], j[1, 0]), math.hypot(j[0, 1], j[1, 1])
        return {"scale_x": sx, "scale_y": sy, "rotation": math.atan2(j[1, 0], j[0, 0]),
                "non_orthogonality": math.asin(max(-1.0, min(1.0, float(
                    j[0, 0] * j[0, 1] + j[1, 0] * j[1, 1]) / (sx * sy)))),
                "mirrored": bool(np.linalg.det(j) < 0)}

    @property
    def largest(self) -> str | None:
        """The fiducial of the largest |w| (or |tau|), None when nothing is testable."""
        return self.fiducials[self.stats.largest // 2] if self.stats.largest >= 0 else None

    @property
    def outliers(self) -> list[str]:
        """The fiducials with an observation (x or y) over the critical value."""
        out = self.stats.outlier.reshape(-1, 2).any(axis=1)
        return [self.fiducials[i] for i in np.flatnonzero(out)]


def fit_interior(
    u: Any, v: Any, x: Any, y: Any, *, transform: str = DEFAULT_TRANSFORM,
    fiducials: Any = None, photo: str = "photo", sigma_fiducial: float | None = None,
    sigma_measured: float | None = None, sigma0: float | None = None,
    levels: Levels | None = None, source: str | None = None, lines: tuple[int, ...] = (),
) -> InteriorResult:
    """Fit the transform from measured (u, v) to calibrated (x, y); raises ModelError."""
    if transform not in TRANSFORMS:
        raise ValueError(f"unknown transform {transform!r}; expected {', '.join(TRANSFORMS)}")
    uu, vv, xx, yy = (np.asarray(t, float).ravel() for t in (u, v, x, y))
    n, k = len(uu), len(TRANSFORMS[transform])
    ids = tuple(str(f) for f in fiducials) if fiducials is not None else tuple(
        str(i + 1) for i in range(n))
    if n < needed(transform):
        raise ModelError(
            f"photo '{photo}' has {n} fiducial{'s' if n != 1 else ''}; the {transform} "
            f"transform ({k} parameters) needs at least {needed(transform)}",
            model=photo, source=source, line=lines[0] if lines else None)
    for what, (px, py), ln in (("measured marks of", (uu, vv), lines),
                               ("calibrated coordinates of", (xx, yy), ())):
        why = spread_problem(px, py, transform)
        if why is not None:
            raise ModelError(f"photo '{photo}': the {what} {name_points(ids, ln)} {why}",
                             model=photo, source=source, line=lines[0] if lines else None)
    lv = levels or Levels()
    weighted = sigma_fiducial is not None or sigma_measured is not None
    obs = np.empty(2 * n)
    obs[0::2], obs[1::2] = xx, yy
    p = _start(transform, uu, vv, xx, yy)
    whiten = np.broadcast_to(np.eye(2), (n, 2, 2))
    iterations = 0
    for _ in range(MAX_ITER):
        iterations += 1
        if weighted and iterations > 1:  # the first step is unweighted: J needs a solution
            whiten = _whitening(transform, p, uu, vv, sigma_fiducial, sigma_measured)
        a = _white(whiten, _design(transform, p, uu, vv))
        fx, fy = apply(transform, p, uu, vv)
        mis = np.empty(2 * n)
        mis[0::2], mis[1::2] = xx - fx, yy - fy
        scale = np.linalg.norm(a, axis=0)
        scale[scale == 0] = 1.0
        dp = np.linalg.lstsq(a / scale, _white(whiten, mis[:, None])[:, 0], rcond=None)[0] / scale
        p = p + dp
        if iterations > 1 and np.all(np.abs(dp) <= 1e-13 * np.maximum(np.abs(p), 1e-300)) \
                or (transform != "projective" and not weighted):
            break
    if weighted:
        whiten = _whitening(transform, p, uu, vv, sigma_fiducial, sigma_measured)
    a = _white(whiten, _design(transform, p, uu, vv))
    fx, fy = apply(transform, p, uu, vv)
    vx, vy = fx - xx, fy - yy
    res = np.empty(2 * n)
    res[0::2], res[1::2] = vx, vy
    vw = _white(whiten, res[:, None])[:, 0]
    f = 2 * n - k
    scale = np.linalg.norm(a, axis=0)
    scale[scale == 0] = 1.0
    nm = (a / scale).T @ (a / scale)
    cond = np.linalg.cond(nm) if np.all(np.isfinite(nm)) else np.inf
    if not cond < 1e12 or not np.all(np.isfinite(p)):
        raise ModelError(
            f"photo '{photo}': the marks of {name_points(ids, lines)} do not determine the "
            f"{transform} transform (its normal matrix is singular, condition number "
            f"{cond:.3g}); expected marks in general position (for a projective transform "
            "four of them with no three on one line)",
            model=photo, source=source, line=lines[0] if lines else None)
    qs = np.linalg.inv(nm)
    q = qs / np.outer(scale, scale)
    vtpv = float(vw @ vw)
    s0 = math.sqrt(vtpv / f) if f > 0 else None
    cov = q * vtpv / f if f > 0 else None
    st = stack_stats(a[None], np.ones((1, 2 * n)), vw[None], q[None], np.array([vtpv]), f,
                     sigma0_prior=sigma0, levels=lv)
    ostats, gt = split(st, 0, lv, f)
    return InteriorResult(
        photo=photo, transform=transform, fiducials=ids, u=uu, v=vv, x=xx, y=yy, params=p,
        cov=cov, vx=vx, vy=vy, s0=s0, redundancy=f, weighted=weighted,
        sigma_fiducial=sigma_fiducial, sigma_measured=sigma_measured, sigma0=sigma0,
        levels=lv, stats=ostats, global_test=gt, source=source, lines=tuple(lines),
        iterations=iterations)


def snoop_interior(u: Any, v: Any, x: Any, y: Any, *, fiducials: Any = None,
                   lines: tuple[int, ...] = (), **kw: Any) -> InteriorResult:
    """Iterative data snooping: remove the fiducial of the largest test value over the
    critical one (both its coordinates), fit again, until none is; the redundancy is
    kept >= 2.  The removed fiducials, with their test values, are ``rejected``."""
    uu, vv, xx, yy = (np.asarray(t, float).ravel() for t in (u, v, x, y))
    ids = [str(f) for f in fiducials] if fiducials is not None else [
        str(i + 1) for i in range(len(uu))]
    keep = np.ones(len(uu), bool)
    ln = list(lines) if lines else []
    rejected: list[dict[str, Any]] = []
    while True:
        sel = np.flatnonzero(keep)
        res = fit_interior(uu[sel], vv[sel], xx[sel], yy[sel], fiducials=[ids[i] for i in sel],
                           lines=tuple(ln[i] for i in sel) if ln else (), **kw)
        k = res.stats.largest
        if k < 0 or not res.stats.outlier[k] or res.redundancy - 2 < 2:
            break
        i = int(sel[k // 2])
        rejected.append({"fiducial": ids[i], "line": ln[i] if ln else None,
                         "axis": "xy"[k % 2], "test": res.stats.test,
                         "value": float(res.stats.w[k]), "critical": res.stats.critical})
        keep[i] = False
    return replace(res, rejected=tuple(rejected))


def _start(transform: str, u: np.ndarray, v: np.ndarray, x: np.ndarray,
           y: np.ndarray) -> np.ndarray:
    """Linear start: the affine (or similarity) fit; projective from its DLT linearisation."""
    n = len(u)
    if transform == "similarity":
        return np.zeros(4)  # linear: one step from zero is the solution
    if transform == "affine":
        return np.zeros(6)
    one, zero = np.ones(n), np.zeros(n)
    # x (g u + h v + 1) = a u + b v + tx  ->  a u + b v + tx - g x u - h x v = x
    rx = np.column_stack([u, v, zero, zero, one, zero, -x * u, -x * v])
    ry = np.column_stack([zero, zero, u, v, zero, one, -y * u, -y * v])
    a = np.vstack([rx, ry])
    scale = np.linalg.norm(a, axis=0)
    return np.asarray(np.linalg.lstsq(a / scale, np.concatenate([x, y]), rcond=None)[0] / scale)


def _whitening(transform: str, p: np.ndarray, u: np.ndarray, v: np.ndarray,
               s_fid: float | None, s_meas: float | None) -> np.ndarray:
    """Per fiducial L⁻¹ with L Lᵀ = s_fid² I + s_meas² J Jᵀ: (n, 2, 2)."""
    out = np.empty((len(u), 2, 2))
    for i in range(len(u)):
        j = linear_part(transform, p, float(u[i]), float(v[i]))
        c = (s_fid or 0.0) ** 2 * np.eye(2) + (s_meas or 0.0) ** 2 * (j @ j.T)
        out[i] = np.linalg.inv(np.linalg.cholesky(c))
    return out


def _white(w: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Apply each fiducial's 2×2 whitening to its two rows (x, y) of ``rows`` (2n, m)."""
    n = w.shape[0]
    r = rows.reshape(n, 2, -1)
    return np.asarray(np.einsum("nij,njk->nik", w, r).reshape(2 * n, -1))
