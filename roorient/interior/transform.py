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
ratio to those sigmas.  The covariance of the parameters is σ0² (Aᵀ P A)⁻¹ with the a
priori σ0 (``sigma0``: a ratio to the sigmas when weighted, mm when not) when one is
given, s0 tested against it by the global test; without one it is s0² (Aᵀ P A)⁻¹
(``std_from`` says which).  The statistics (global test, redundancy numbers, Baarda's
w / Pope's tau, MDB, outliers) are ``roorient.stats.stack_stats`` on that design matrix,
as ``adjust`` has them.

Derived from the linear part J (for ``projective``, J at the centroid of the measured
marks): the scale of the u axis sqrt(a² + c²) (``scale_x``) and of the v axis
sqrt(b² + d²) (``scale_y``); the rotation atan2(c, a) of the u axis, counter-clockwise
from x; the non-orthogonality arcsin((a b + c d)/(scale_x scale_y)), 0 for perpendicular
axes; ``mirrored`` when det J < 0 (pixel rows counted downwards, for example).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roorient.errors import ModelError
from roorient.interior.geometry import name_points, spread_problem, surely_spread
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


def _columns(p: np.ndarray) -> Any:
    """The parameters one by one: k scalars of (k,), or k columns (M, 1) of a stack (M, k)."""
    return p if p.ndim == 1 else p.T[..., None]


def apply(transform: str, params: Any, u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of measured (u, v) under the transform with ``params`` (in TRANSFORMS order;
    a stack: params (M, k) with u, v (M, n))."""
    p = np.asarray(params, float)
    u, v = np.asarray(u, float), np.asarray(v, float)
    c = _columns(p)
    if transform == "similarity":
        a, b, tx, ty = c
        return a * u - b * v + tx, b * u + a * v + ty
    a, b, cc, d, tx, ty = c[:6]
    den = 1.0 if transform == "affine" else c[6] * u + c[7] * v + 1.0
    return (a * u + b * v + tx) / den, (cc * u + d * v + ty) / den


def _design(transform: str, p: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """∂(x1, y1, x2, y2, ...)/∂params at p: (2n, k), or (M, 2n, k) for a stack."""
    one, zero = np.ones_like(u), np.zeros_like(u)
    if transform == "similarity":
        rx = np.stack([u, -v, one, zero], axis=-1)
        ry = np.stack([v, u, zero, one], axis=-1)
    elif transform == "affine":
        rx = np.stack([u, v, zero, zero, one, zero], axis=-1)
        ry = np.stack([zero, zero, u, v, zero, one], axis=-1)
    else:
        x, y = apply(transform, p, u, v)
        c = _columns(p)
        den = (c[6] * u + c[7] * v + 1.0)[..., None]
        rx = np.stack([u, v, zero, zero, one, zero, -x * u, -x * v], axis=-1) / den
        ry = np.stack([zero, zero, u, v, zero, one, -y * u, -y * v], axis=-1) / den
    a = np.empty(u.shape[:-1] + (2 * u.shape[-1], rx.shape[-1]))
    a[..., 0::2, :], a[..., 1::2, :] = rx, ry
    return a


def design_matrix(transform: str, p: Any, u: Any, v: Any) -> np.ndarray:
    """∂(x1, y1, x2, y2, ...)/∂params at ``p`` for the marks or points (u, v): (2n, k)."""
    return _design(transform, np.asarray(p, float), np.asarray(u, float).ravel(),
                   np.asarray(v, float).ravel())


def _jacobians(transform: str, p: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """J = ∂(x, y)/∂(u, v) at every (u, v): (..., 2, 2) (a stack: p (M, k), u, v (M, n))."""
    c = _columns(p)
    out = np.empty(np.broadcast(u, v).shape + (2, 2))
    if transform == "similarity":
        out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c[0], -c[1], c[1], c[0]
        return out
    if transform == "affine":
        out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c[0], c[1], c[2], c[3]
        return out
    x, y = apply(transform, p, u, v)
    den = c[6] * u + c[7] * v + 1.0
    out[..., 0, 0], out[..., 0, 1] = (c[0] - x * c[6]) / den, (c[1] - x * c[7]) / den
    out[..., 1, 0], out[..., 1, 1] = (c[2] - y * c[6]) / den, (c[3] - y * c[7]) / den
    return out


def linear_part(transform: str, p: np.ndarray, u: float, v: float) -> np.ndarray:
    """J = ∂(x, y)/∂(u, v) at (u, v)."""
    return _jacobians(transform, np.asarray(p, float), np.asarray(u, float),
                      np.asarray(v, float))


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
    cov: np.ndarray | None  # σ0² (Aᵀ P A)⁻¹ a priori, else s0² (Aᵀ P A)⁻¹ (None: f = 0)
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
    def std_from(self) -> str | None:
        """Where the std come from: ``"sigma0"`` (a priori), ``"s0"`` or None (none)."""
        if self.cov is None:
            return None
        return "sigma0" if self.sigma0 is not None else "s0"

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


@dataclass(frozen=True)
class PhotoMarks:
    """One photo's problem: measured (u, v) and calibrated (x, y) of its fiducials."""

    photo: str
    fiducials: tuple[str, ...]
    u: np.ndarray
    v: np.ndarray
    x: np.ndarray
    y: np.ndarray
    source: str | None = None
    lines: tuple[int, ...] = ()


def photo_marks(u: Any, v: Any, x: Any, y: Any, *, fiducials: Any = None,
                photo: str = "photo", source: str | None = None,
                lines: tuple[int, ...] = ()) -> PhotoMarks:
    """The ``PhotoMarks`` of arrays (fiducials named 1, 2, ... when not given)."""
    uu, vv, xx, yy = (np.asarray(t, float).ravel() for t in (u, v, x, y))
    ids = tuple(str(f) for f in fiducials) if fiducials is not None else tuple(
        str(i + 1) for i in range(len(uu)))
    return PhotoMarks(photo, ids, uu, vv, xx, yy, source, tuple(lines))


def fit_interior(
    u: Any, v: Any, x: Any, y: Any, *, transform: str = DEFAULT_TRANSFORM,
    fiducials: Any = None, photo: str = "photo", sigma_fiducial: float | None = None,
    sigma_measured: float | None = None, sigma0: float | None = None,
    levels: Levels | None = None, source: str | None = None, lines: tuple[int, ...] = (),
) -> InteriorResult:
    """Fit the transform from measured (u, v) to calibrated (x, y); raises ModelError.
    A stack of one photo (``fit_stack``)."""
    res = fit_stack([photo_marks(u, v, x, y, fiducials=fiducials, photo=photo, source=source,
                                 lines=lines)], transform=transform,
                    sigma_fiducial=sigma_fiducial, sigma_measured=sigma_measured,
                    sigma0=sigma0, levels=levels)[0]
    if isinstance(res, ModelError):
        raise res
    return res


def _refuse(m: PhotoMarks, text: str) -> ModelError:
    return ModelError(text, model=m.photo, source=m.source, line=(m.lines or (None,))[0])


def fit_stack(marks: list[PhotoMarks], *, transform: str = DEFAULT_TRANSFORM,
              sigma_fiducial: float | None = None, sigma_measured: float | None = None,
              sigma0: float | None = None, levels: Levels | None = None,
              ) -> list[InteriorResult | ModelError]:
    """Fit the transform of every photo at once: the photos of one number of fiducials are
    one stack (leading axis M, as ``roorient.solve``), with no Python loop over them in the
    solution or the statistics.  One result per photo, in order: its ``InteriorResult``, or
    the ``ModelError`` that says why it cannot be fitted."""
    if transform not in TRANSFORMS:
        raise ValueError(f"unknown transform {transform!r}; expected {', '.join(TRANSFORMS)}")
    k = len(TRANSFORMS[transform])
    out: list[InteriorResult | ModelError | None] = [None] * len(marks)
    sizes: dict[int, list[int]] = {}
    for i, m in enumerate(marks):
        n = len(m.u)
        if n < needed(transform):
            out[i] = _refuse(m, f"photo '{m.photo}' has {n} fiducial{'s' if n != 1 else ''}; "
                                f"the {transform} transform ({k} parameters) needs at least "
                                f"{needed(transform)}")
        else:
            sizes.setdefault(n, []).append(i)
    groups: dict[int, list[int]] = {}
    for n, idx in sizes.items():
        ms = [marks[i] for i in idx]
        sure = surely_spread([m.u for m in ms], [m.v for m in ms], transform) & surely_spread(
            [m.x for m in ms], [m.y for m in ms], transform)
        for i, fine in zip(idx, sure):
            m = marks[i]
            for what, (px, py), ln in (("measured marks of", (m.u, m.v), m.lines),
                                       ("calibrated coordinates of", (m.x, m.y), ())):
                why = None if fine else spread_problem(px, py, transform)
                if why is not None:
                    out[i] = _refuse(m, f"photo '{m.photo}': the {what} "
                                        f"{name_points(m.fiducials, ln)} {why}")
                    break
            else:
                groups.setdefault(n, []).append(i)
    lv = levels or Levels()
    for idx in groups.values():
        for i, res in zip(idx, _fit_group(transform, [marks[i] for i in idx], sigma_fiducial,
                                          sigma_measured, sigma0, lv)):
            out[i] = res
    return [r for r in out if r is not None]


def _interleave(x: np.ndarray, y: np.ndarray) -> np.ndarray:  # (M, n) -> (M, 2n): x1, y1, ...
    out = np.empty(x.shape[:-1] + (2 * x.shape[-1],))
    out[..., 0::2], out[..., 1::2] = x, y
    return out


def _fit_group(transform: str, ms: list[PhotoMarks], s_fid: float | None,
               s_meas: float | None, sigma0: float | None,
               lv: Levels) -> list[InteriorResult | ModelError]:
    """Gauss-Newton on a stack of photos of one number of fiducials; a photo leaves the
    iteration when it has converged (its count of iterations is its own)."""
    uu, vv, xx, yy = (np.array([getattr(m, c) for m in ms]) for c in "uvxy")
    mm, n = uu.shape
    k = len(TRANSFORMS[transform])
    weighted = s_fid is not None or s_meas is not None
    p = _start(transform, uu, vv, xx, yy)
    whiten = np.tile(np.eye(2), (mm, n, 1, 1))
    iterations = np.zeros(mm, int)
    active = np.ones(mm, bool)
    for it in range(1, MAX_ITER + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        iterations[idx] = it
        pa, ua, va = p[idx], uu[idx], vv[idx]
        if weighted and it > 1:  # the first step is unweighted: J needs a solution
            whiten[idx] = _whitening(transform, pa, ua, va, s_fid, s_meas)
        a = _white(whiten[idx], _design(transform, pa, ua, va))
        fx, fy = apply(transform, pa, ua, va)
        mis = _white(whiten[idx], _interleave(xx[idx] - fx, yy[idx] - fy)[..., None])[..., 0]
        scale = np.linalg.norm(a, axis=1)
        scale[scale == 0] = 1.0
        dp = _lstsq(a / scale[:, None, :], mis) / scale
        p[idx] = pa = pa + dp
        done = np.all(np.abs(dp) <= 1e-13 * np.maximum(np.abs(pa), 1e-300), axis=1) & (
            it > 1) | (transform != "projective" and not weighted)
        active[idx[done]] = False
    if weighted:
        whiten = _whitening(transform, p, uu, vv, s_fid, s_meas)
    a = _white(whiten, _design(transform, p, uu, vv))
    fx, fy = apply(transform, p, uu, vv)
    vx, vy = fx - xx, fy - yy
    vw = _white(whiten, _interleave(vx, vy)[..., None])[..., 0]
    f = 2 * n - k
    scale = np.linalg.norm(a, axis=1)
    scale[scale == 0] = 1.0
    asc = a / scale[:, None, :]
    nm = np.array([ai.T @ ai for ai in asc])  # BLAS per photo: the roundoff of one alone
    cond = np.full(mm, np.inf)
    finite = np.all(np.isfinite(nm), axis=(1, 2))
    if finite.any():
        cond[finite] = np.linalg.cond(nm[finite])
    ok = np.flatnonzero((cond < 1e12) & np.all(np.isfinite(p), axis=1))
    q = np.linalg.inv(nm[ok]) / (scale[ok, :, None] * scale[ok, None, :])
    vtpv = np.array([vw[i] @ vw[i] for i in ok])
    st = stack_stats(a[ok], np.ones((ok.size, 2 * n)), vw[ok], q, vtpv, f,
                     sigma0_prior=sigma0, levels=lv)
    out: list[InteriorResult | ModelError] = [_refuse(m, (
        f"photo '{m.photo}': the marks of {name_points(m.fiducials, m.lines)} do not "
        f"determine the {transform} transform (its normal matrix is singular, condition "
        f"number {cond[i]:.3g}); expected marks in general position (for a projective "
        "transform four of them with no three on one line)")) for i, m in enumerate(ms)]
    for j, i in enumerate(ok):
        m = ms[i]
        e = float(vtpv[j])
        s0 = math.sqrt(e / f) if f > 0 else None
        if sigma0 is not None:  # a priori: the std from it, s0 tested by the global test
            cov: np.ndarray | None = q[j] * float(sigma0) ** 2
        else:
            cov = q[j] * e / f if f > 0 else None
        ostats, gt = split(st, j, lv, f)
        out[i] = InteriorResult(
            photo=m.photo, transform=transform, fiducials=m.fiducials, u=m.u, v=m.v, x=m.x,
            y=m.y, params=p[i], cov=cov, vx=vx[i], vy=vy[i], s0=s0, redundancy=f,
            weighted=weighted, sigma_fiducial=s_fid, sigma_measured=s_meas, sigma0=sigma0,
            levels=lv, stats=ostats, global_test=gt, source=m.source, lines=m.lines,
            iterations=int(iterations[i]))
    return out


def _lstsq(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least-squares solutions of a stack a (M, N, k) x = b (M, N): LAPACK's gelsd
    (``np.linalg.lstsq``, rcond=None) matrix by matrix, the one call numpy does not
    stack; its minimum-norm answer and its roundoff are those of one photo fitted alone."""
    return np.array([np.linalg.lstsq(ai, bi, rcond=None)[0] for ai, bi in zip(a, b)]
                    ).reshape(a.shape[0], a.shape[2])


def _start(transform: str, u: np.ndarray, v: np.ndarray, x: np.ndarray,
           y: np.ndarray) -> np.ndarray:
    """Linear start (M, k): zero for the linear transforms (one step from zero is the
    solution); projective from its DLT linearisation."""
    if transform != "projective":
        return np.zeros((u.shape[0], len(TRANSFORMS[transform])))
    one, zero = np.ones_like(u), np.zeros_like(u)
    # x (g u + h v + 1) = a u + b v + tx  ->  a u + b v + tx - g x u - h x v = x
    rx = np.stack([u, v, zero, zero, one, zero, -x * u, -x * v], axis=-1)
    ry = np.stack([zero, zero, u, v, zero, one, -y * u, -y * v], axis=-1)
    a = np.concatenate([rx, ry], axis=1)
    scale = np.linalg.norm(a, axis=1)
    return _lstsq(a / scale[:, None, :], np.concatenate([x, y], axis=1)) / scale


def _whitening(transform: str, p: np.ndarray, u: np.ndarray, v: np.ndarray,
               s_fid: float | None, s_meas: float | None) -> np.ndarray:
    """Per fiducial L⁻¹ with L Lᵀ = s_fid² I + s_meas² J Jᵀ: (M, n, 2, 2)."""
    j = _jacobians(transform, p, u, v)
    c = (s_fid or 0.0) ** 2 * np.eye(2) + (s_meas or 0.0) ** 2 * (j @ np.swapaxes(j, -1, -2))
    return np.asarray(np.linalg.inv(np.linalg.cholesky(c)))


def _white(w: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Apply each fiducial's 2×2 whitening to its two rows (x, y) of ``rows`` (M, 2n, m)."""
    mm, n = w.shape[:2]  # einsum over one flat axis of fiducials: the sums of one photo
    r = rows.reshape(mm * n, 2, -1)
    return np.asarray(np.einsum("nij,njk->nik", w.reshape(mm * n, 2, 2), r).reshape(
        mm, 2 * n, -1))
