"""The rays of a stereo pair: intersection, the checked input, synthetic projection.

Convention (``roorient.relative.iterate`` has the whole of it): image vector
u = (x, y, -c); left image fixed (M1 = I at the origin); right centre at
B = (bx, by, bz) with M2 = M_kappa M_phi M_omega; a ray in the model is r = M^T u;
model system Kraus (X along bx, Z up).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from roorient.errors import InputError, ModelError
from roorient.io.images import ImagePair
from roorient.rotation import rotation_matrix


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
    return intersect_rays(r1, r2, bx, theta[0], theta[1])


def intersect_rays(r1: np.ndarray, r2: np.ndarray, bx: float, by: float, bz: float
                   ) -> Intersection:
    """The intersection of model rays r1 from the origin and r2 from (bx, by, bz), (N, 3)
    each: X and Z of both rays agree, p_Y is the Y gap (right minus left)."""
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

    def subset(self, keep: np.ndarray) -> CheckedPair:
        """The pair with the points ``keep`` (bool mask or indices) only."""
        idx = np.flatnonzero(keep) if np.asarray(keep).dtype == bool else np.asarray(keep)
        return replace(
            self, points=tuple(self.points[i] for i in idx),
            lines=tuple(self.lines[i] for i in idx) if self.lines else (),
            x1=self.x1[idx], y1=self.y1[idx], x2=self.x2[idx], y2=self.y2[idx],
            sigma=None if self.sigma is None else self.sigma[idx])

    def where(self, i: int) -> str:
        src = self.source or self.name
        if self.lines:
            return f"{src}:{self.lines[i]}"
        return f"{src}: point {self.points[i]}"


def check_front(pair: CheckedPair, inter: Intersection, theta: np.ndarray) -> None:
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
        lines = tuple(pair.lines)
        span = f" (lines {lines[0]}-{lines[-1]})" if len(lines) == n and n else ""
        raise ModelError(f"pair '{pair.name}' has {n} point{'s' if n != 1 else ''}; expected "
                         f"at least 5 to determine by, bz, omega, phi, kappa{span}",
                         model=pair.name, source=pair.source,
                         line=lines[0] if span else None)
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
            f"point{'s' if far.size > 1 else ''} {names}{more} of {len(p.points)} "
            f"{'have' if far.size > 1 else 'has'} no parallax (x1 = x2 and y1 = y2: at "
            "infinity, or the same image twice); expected points at a finite distance, "
            "seen from two camera positions: remove them",
            model=p.name, source=p.where(int(far[0])))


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
