"""The interior orientation's part of the covariance of the refined coordinates.

A photo's transform parameters p (``roorient.interior.transform``, k of them) have the
covariance C_p = L Lᵀ.  A point measured at (u, v) has the fiducial-system coordinates
(x, y) = T(p; u, v) and the refined ones x' = R(x, y) (``roorient.interior.refine``), so
to first order its refined coordinates move with the parameters as

    d x'_i = R'_i A_i d p,   A_i = ∂T/∂p at (u_i, v_i),  R'_i = ∂R/∂(x, y) at (x_i, y_i),

and the interior part of the covariance of two points i, j of the same photo is

    Cov_interior(x'_i, x'_j) = F_i F_jᵀ,   F_i = R'_i A_i L   (2 × k, the *factor* of i).

Every point of a photo shares the same k columns: their errors from the interior
orientation are fully correlated through the one transform (rank k), which a per-point
std cannot say.  Two photos have independent fiducial fits: their factors have columns
of their own.  The part of the points' own measurements (the image sigma) is not in F.

R'_i is a central difference of the refinement (step ``STEP`` mm; the corrections are
smooth, and a radial table piecewise linear, where the central difference averages the
two segments at a knot).  L is a Cholesky factor of C_p (scaled to unit diagonal first,
so that parameters of very different size, a ≈ 0.02 mm/px and tx ≈ 100 mm, do not spoil
it).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.interior.refine import refine
from roorient.interior.transform import InteriorResult, design_matrix
from roorient.io.camera import Camera

#: the central-difference step of the refinement's derivative, mm
STEP = 1e-4


def cov_root(cov: np.ndarray) -> np.ndarray:
    """L with L Lᵀ = cov (k × k, positive semi-definite): Cholesky of the unit-diagonal
    form, or the symmetric square root when that fails (a singular covariance)."""
    d = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    safe = np.where(d > 0, d, 1.0)
    unit = cov / np.outer(safe, safe)
    try:
        root = np.linalg.cholesky(unit)
    except np.linalg.LinAlgError:
        w, v = np.linalg.eigh(unit)
        root = v * np.sqrt(np.clip(w, 0.0, None))
    return np.asarray(root * safe[:, None])


def refine_jacobian(camera: Camera, x: Any, y: Any) -> np.ndarray:
    """∂(x', y')/∂(x, y) of the refinement at fiducial-system (x, y): (n, 2, 2)."""
    xf, yf = np.asarray(x, float), np.asarray(y, float)
    out = np.empty((len(xf), 2, 2))
    for j, (dx, dy) in enumerate(((STEP, 0.0), (0.0, STEP))):
        up = refine(camera, xf + dx, yf + dy)
        dn = refine(camera, xf - dx, yf - dy)
        out[:, 0, j] = (up.x - dn.x) / (2 * STEP)
        out[:, 1, j] = (up.y - dn.y) / (2 * STEP)
    return out


def interior_factor(camera: Camera, io: InteriorResult, u: Any, v: Any) -> np.ndarray | None:
    """F (n, 2, k) of the points measured at (u, v) in the photo of ``io`` (see the module
    docstring); None when the interior orientation has no covariance (redundancy 0
    without an a priori sigma0)."""
    if io.cov is None or not np.all(np.isfinite(io.cov)):
        return None
    uu, vv = np.asarray(u, float).ravel(), np.asarray(v, float).ravel()
    a = design_matrix(io.transform, io.params, uu, vv).reshape(len(uu), 2, -1)
    x, y = io.to_fiducial(uu, vv)
    return np.asarray(refine_jacobian(camera, x, y) @ a @ cov_root(io.cov))


def factor_std(factor: np.ndarray) -> np.ndarray:
    """The std (n, 2) of x', y' of every point from its factor (n, 2, k)."""
    return np.asarray(np.sqrt(np.sum(factor ** 2, axis=-1)))
