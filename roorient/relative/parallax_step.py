"""One step of eq. (1) for a pair and its derivatives (``roorient.relative.iterate``
iterates it).

Steps 1-2 (``differential``): intersect the rays at the current totals and adjust the
y-parallaxes by eq. (1) in the paper's system (x = X, y = -Y, z = -Z, p_y = -pY) with the
adjust code.  Step 3 (``apply_correction``): remove the departure from the totals.
``total_jacobian`` (K = (d x_base / d theta)^-1, central differences) and
``parallax_solver`` (the implicit derivative of the fixed point x_base = 0, which
``relative.interior_part`` uses) are its derivatives.
"""

from __future__ import annotations

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.adjustment.stream import adjust
from roorient.errors import GeometryError
from roorient.io.parallax import ParsedModel
from roorient.relative.interior_part import Solver
from roorient.relative.rays import (
    CheckedPair,
    Intersection,
    check_front,
    intersect,
    parallax_sigma,
)
from roorient.relative.result import OrientResult
from roorient.result import AdjustmentResult
from roorient.rotation import angles_from_matrix, rotation_matrix, small_rotation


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
    if options.snoop or options.robust:  # robust: a mismatch may not even intersect
        front = (inter.lam1 > 0) & (inter.lam2 > 0)
        if not front.all() and np.count_nonzero(front) >= 6:
            sub = None if sigma_py is None else sigma_py[front]
            return differential(pair.subset(front), theta, options, sub)
    check_front(pair, inter, theta)
    if pair.sigma is not None and sigma_py is None:
        sigma_py = parallax_sigma(pair, theta)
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


def parallax_solver(p: CheckedPair, res: OrientResult, sigma0: float | None) -> Solver | None:
    """theta(obs') = theta - K x_base(theta, obs'), weights fixed as in K (None without K):
    the implicit derivative of the fixed point x_base = 0 (``relative.interior_part``)."""
    theta, k_mat = res.totals, res.jacobian
    opt = AdjustOptions(base=p.bx, centre="diagonal", sigma0=sigma0)
    sig = parallax_sigma(p, theta) if p.sigma is not None else None
    return None if k_mat is None else (
        lambda q: np.asarray(theta - k_mat @ differential(q, theta, opt, sig)[0].base_x))


def max_correction(x_base: np.ndarray, bx: float) -> float:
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
