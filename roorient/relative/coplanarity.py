"""The coplanarity criterion: Gauss-Newton on the coplanarity condition (``--criterion
coplanarity``), also an independent check of ``roorient.relative.iterate``.

Same convention and parametrisation as ``roorient.relative.iterate`` (see there and
``roorient.rotation``): left ray r1 = (x1, y1, -c), right ray
r2 = M2^T (x2, y2, -c) with M2 = M_kappa M_phi M_omega, base
B = (bx, by, bz), bx fixed.  For each point the condition is

    f = det[B, r1, r2] = B . (r1 x r2) = 0.

Nothing of the paper's eq. (1), of the intersection or of the adjust code is
used: the Jacobian is analytic (d f / d by = (r1 x r2)_Y, d f / d bz =
(r1 x r2)_Z, d f / d angle = B . (r1 x dr2)), and the normal equations are
solved by numpy's least squares.

Each condition is divided by a normaliser n, evaluated at the current
iterate (iteratively reweighted, as in the Gauss-Helmert model):

* ``sigma`` None: n = (r1 x r2)_Y, so f/n is exactly the Y gap between the
  two rays where they meet in X and Z, i.e. the y-parallax with unit weight;
* ``sigma`` None and ``raw``: n = 1, the unweighted least squares of the
  determinant itself: the textbook method (Lichti's ENGO 431 notes; it
  reproduces their printed Calgary example, tests/test_orient_criteria.py);
* ``sigma`` given (the std of each image coordinate): n = sigma |grad_u f|,
  the rigorous weight of a condition on four measured image coordinates.

``fit_coplanarity`` is the criterion: the raw (or sigma-weighted) solution with
its own statistics: the cofactor (J^T J)^-1 of its normal equations, m0 =
sqrt(sum v^2 / (N - 5)) with v = f / n at the solution, and the redundancy
numbers and w/tau of every condition from ``roorient.stats.stack_stats``.
Unweighted, v and m0 are in (image unit)^3 (the determinant at model scale).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.relative.precision import image_sigma, with_precision
from roorient.relative.rays import CheckedPair, intersect, rays
from roorient.relative.result import Fit, OrientResult
from roorient.rotation import rotation_derivatives, rotation_matrix
from roorient.stats import Levels, stack_stats


@dataclass(frozen=True)
class CoplanaritySolution:
    totals: np.ndarray  # (by, bz, omega, phi, kappa)
    Q: np.ndarray  # cofactor of the totals (unit weight)
    m0: float | None
    iterations: int
    converged: bool
    residuals: np.ndarray  # f / n at the solution
    design: np.ndarray  # (N, 5) d(f / n) / d totals at the solution
    condition: np.ndarray  # f at the solution

    @property
    def std(self) -> np.ndarray | None:
        if self.m0 is None:
            return None
        return np.sqrt(np.diag(self.Q)) * self.m0


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of 3-vectors along the last axis: np.cross's formula without its per-call
    cost (a tenth of a millisecond, which the bundle's approximations pay thousands of
    times)."""
    a, b = np.broadcast_arrays(a, b)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def condition_terms(x1: np.ndarray, y1: np.ndarray, x2: np.ndarray, y2: np.ndarray, c: float,
           bx: float, t: np.ndarray, sigma: np.ndarray | None, raw: bool = False
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u1 = np.column_stack([x1, y1, np.full_like(x1, -c)])
    u2 = np.column_stack([x2, y2, np.full_like(x2, -c)])
    m2 = rotation_matrix(t[2], t[3], t[4])
    r1 = u1
    r2 = u2 @ m2  # rows are (M2^T u2)^T
    b = np.array([bx, t[0], t[1]])
    cross = cross3(r1, r2)
    f = cross @ b
    jac = np.empty((len(f), 5))
    jac[:, 0] = cross[:, 1]
    jac[:, 1] = cross[:, 2]
    for j, dm in enumerate(rotation_derivatives(t[2], t[3], t[4])):
        jac[:, 2 + j] = cross3(r1, u2 @ dm) @ b
    if sigma is None:
        norm = np.ones_like(f) if raw else cross[:, 1]
    else:
        g = image_gradient(r1, r2, m2, b)
        norm = sigma * np.sqrt((g ** 2).sum(axis=1))
    return f, jac, norm


def image_gradient(r1: np.ndarray, r2: np.ndarray, m2: np.ndarray, b: np.ndarray
                   ) -> np.ndarray:
    """d f / d (x1, y1, x2, y2), shape (N, 4): d f / d u1 = r2 x B, d f / d u2 = M2 (B x r1)."""
    g1 = cross3(r2, b)[:, :2]
    g2 = (cross3(b, r1) @ m2.T)[:, :2]
    return np.column_stack([g1, g2])


def solve_coplanarity(
    x1: Any, y1: Any, x2: Any, y2: Any, *, focal: float, bx: float,
    sigma: Any = None, start: Any = None, tol: float = 1e-12, max_iter: int = 50,
    raw: bool = False,
) -> CoplanaritySolution:
    """Least squares for (by, bz, omega, phi, kappa) from the coplanarity condition."""
    a = [np.asarray(v, float).ravel() for v in (x1, y1, x2, y2)]
    n = len(a[0])
    sig = None if sigma is None else np.broadcast_to(np.asarray(sigma, float), (n,))
    t = np.zeros(5) if start is None else np.asarray(start, float).copy()
    converged = False
    k = 0
    for k in range(1, max_iter + 1):  # noqa: B007
        f, jac, norm = condition_terms(a[0], a[1], a[2], a[3], focal, bx, t, sig, raw)
        step = np.linalg.lstsq(jac / norm[:, None], -f / norm, rcond=None)[0]
        t = t + step
        scaled = max(abs(step[0]) / bx, abs(step[1]) / bx, *np.abs(step[2:]))
        if scaled < tol:
            converged = True
            break
    f, jac, norm = condition_terms(a[0], a[1], a[2], a[3], focal, bx, t, sig, raw)
    jn = jac / norm[:, None]
    q = np.linalg.inv(jn.T @ jn)
    r = f / norm
    m0 = float(np.sqrt(r @ r / (n - 5))) if n > 5 else None
    return CoplanaritySolution(t, q, m0, k, converged, r, jn, f)


def fit_coplanarity(p: CheckedPair, *, sigma0: float | None = None, tol: float = 1e-10,
                    max_iter: int = 50, start: Any = None, levels: Levels | None = None,
                    warnings: tuple[str, ...] = ()) -> OrientResult:
    """The coplanarity criterion on a checked pair, as an ``OrientResult``."""
    sol = solve_coplanarity(p.x1, p.y1, p.x2, p.y2, focal=p.c, bx=p.bx, sigma=p.sigma,
                            start=start, tol=tol, max_iter=max_iter, raw=True)
    t = sol.totals
    n = len(p.x1)
    inter = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, t)
    error = None
    if not sol.converged:
        error = (f"did not converge in {max_iter} iterations (coplanarity criterion); "
                 "check the point identifications and the focal length, or raise --max-iter")
    elif not np.all((inter.lam1 > 0) & (inter.lam2 > 0)):
        error = "a point lies behind a camera at the coplanarity solution"
    f_dof = n - 5
    v = sol.residuals
    st = stack_stats(sol.design[None], np.ones((1, n)), v[None], sol.Q[None],
                     np.array([float(v @ v)]), f_dof, sigma0_prior=sigma0, levels=levels)
    s0 = float(st.sigma0[0]) if np.isfinite(st.sigma0[0]) else None
    rows = []
    for i in range(n):
        rows.append({"point": p.points[i], "f": float(sol.condition[i]), "v": float(v[i]),
                     "r": float(st.r[0, i]),
                     "w": float(st.w[0, i]) if np.isfinite(st.w[0, i]) else None,
                     "test": st.test, "outlier": bool(st.outlier[0, i])})
    weighted = p.sigma is not None
    fit = Fit(m0=sol.m0, sigma0=s0, sigma0_source=None if s0 is None else (
        "a priori" if sigma0 is not None else "a posteriori"),
        weighting="sigma" if weighted else "unit",
        m0_unit=("1 (ratio to the image-coordinate sigma)" if weighted else
                 f"{p.unit}^3 (the coplanarity determinant B . (r_L x r_R) at model scale)"),
        residuals=tuple(rows), extra={"critical_value": float(st.critical[0])})
    out = OrientResult(p.name, p.source, n, p.c, p.bx, p.unit, t, sol.Q, None,
                       sol.converged and error is None, sol.iterations, tol, max_iter, (),
                       error, p.points, p.lines, inter.X, inter.Y, inter.Z, -inter.pY, None,
                       criterion="coplanarity", fit=fit, warnings=warnings)
    r1, r2 = rays(p.x1, p.y1, p.x2, p.y2, p.c, t)
    grad = image_gradient(r1, r2, rotation_matrix(t[2], t[3], t[4]), np.array([p.bx, t[0], t[1]]))
    return with_precision(out, p, image_sigma(p, s0, grad))
