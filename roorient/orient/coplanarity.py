"""An independent check of ``roorient.orient.relative``: Gauss-Newton on the coplanarity condition.

Same convention and parametrisation as ``roorient.orient.relative`` (see there and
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
* ``sigma`` given (the std of each image coordinate): n = sigma |grad_u f|,
  the rigorous weight of a condition on four measured image coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.rotation import rotation_derivatives, rotation_matrix


@dataclass(frozen=True)
class CoplanaritySolution:
    totals: np.ndarray  # (by, bz, omega, phi, kappa)
    Q: np.ndarray  # cofactor of the totals (unit weight)
    m0: float | None
    iterations: int
    converged: bool
    residuals: np.ndarray  # f / n at the solution

    @property
    def std(self) -> np.ndarray | None:
        if self.m0 is None:
            return None
        return np.sqrt(np.diag(self.Q)) * self.m0


def _terms(x1: np.ndarray, y1: np.ndarray, x2: np.ndarray, y2: np.ndarray, c: float,
           bx: float, t: np.ndarray, sigma: np.ndarray | None
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u1 = np.column_stack([x1, y1, np.full_like(x1, -c)])
    u2 = np.column_stack([x2, y2, np.full_like(x2, -c)])
    m2 = rotation_matrix(t[2], t[3], t[4])
    r1 = u1
    r2 = u2 @ m2  # rows are (M2^T u2)^T
    b = np.array([bx, t[0], t[1]])
    cross = np.cross(r1, r2)
    f = cross @ b
    jac = np.empty((len(f), 5))
    jac[:, 0] = cross[:, 1]
    jac[:, 1] = cross[:, 2]
    for j, dm in enumerate(rotation_derivatives(t[2], t[3], t[4])):
        jac[:, 2 + j] = np.cross(r1, u2 @ dm) @ b
    if sigma is None:
        norm = cross[:, 1]
    else:
        g1 = np.cross(r2, b)[:, :2]  # d f / d (x1, y1)
        g2 = (np.cross(b, r1) @ m2.T)[:, :2]  # d f / d (x2, y2) = M2 (B x r1)
        norm = sigma * np.sqrt((g1 ** 2).sum(axis=1) + (g2 ** 2).sum(axis=1))
    return f, jac, norm


def solve_coplanarity(
    x1: Any, y1: Any, x2: Any, y2: Any, *, focal: float, bx: float,
    sigma: Any = None, start: Any = None, tol: float = 1e-12, max_iter: int = 50,
) -> CoplanaritySolution:
    """Least squares for (by, bz, omega, phi, kappa) from the coplanarity condition."""
    a = [np.asarray(v, float).ravel() for v in (x1, y1, x2, y2)]
    n = len(a[0])
    sig = None if sigma is None else np.broadcast_to(np.asarray(sigma, float), (n,))
    t = np.zeros(5) if start is None else np.asarray(start, float).copy()
    converged = False
    k = 0
    for k in range(1, max_iter + 1):  # noqa: B007
        f, jac, norm = _terms(a[0], a[1], a[2], a[3], focal, bx, t, sig)
        step = np.linalg.lstsq(jac / norm[:, None], -f / norm, rcond=None)[0]
        t = t + step
        scaled = max(abs(step[0]) / bx, abs(step[1]) / bx, *np.abs(step[2:]))
        if scaled < tol:
            converged = True
            break
    f, jac, norm = _terms(a[0], a[1], a[2], a[3], focal, bx, t, sig)
    jn = jac / norm[:, None]
    q = np.linalg.inv(jn.T @ jn)
    r = f / norm
    m0 = float(np.sqrt(r @ r / (n - 5))) if n > 5 else None
    return CoplanaritySolution(t, q, m0, k, converged, r)
