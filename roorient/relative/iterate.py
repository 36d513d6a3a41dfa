"""Rigorous dependent relative orientation from image coordinates (Jochmann's method).

``orient_pair`` is the entry for every criterion (``roorient.relative.result.CRITERIA``):
``parallax`` is this module's iteration of eq. (1); ``coplanarity`` and
``collinearity`` live in their own modules; ``--snoop`` / ``--robust`` run this
iteration through the adjust code's snooping / IRLS (``orient_robust``).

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

from dataclasses import replace
from typing import Any

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.errors import InputError, ModelError
from roorient.io.images import ImagePair
from roorient.model import ELEMENTS
from roorient.relative.collinearity import fit_collinearity
from roorient.relative.coplanarity import fit_coplanarity, image_gradient
from roorient.relative.degenerate import base_warnings, check_lines, image_warnings
from roorient.relative.interior_part import with_interior
from roorient.relative.parallax_step import (
    apply_correction,
    differential,
    max_correction,
    parallax_solver,
    total_jacobian,
)
from roorient.relative.precision import image_sigma, with_precision
from roorient.relative.ransac import ROUNDS, SEED, lmeds_step
from roorient.relative.rays import (
    CheckedPair,
    Intersection,
    check_pair,
    intersect,
    parallax_gradient,
    project_pair,
    rays,
)
from roorient.relative.result import CRITERIA, OrientResult
from roorient.relative.weighting import sigma0_for, with_sigma_image
from roorient.result import AdjustmentResult
from roorient.rotation import rotation_matrix

__all__ = ["CheckedPair", "Intersection", "check_pair", "differential", "intersect",
           "orient", "orient_pair", "parallax_gradient", "project_pair", "rays"]

#: the totals, in this order: lengths (unit of c, model scale) and radians
TOTALS: tuple[str, ...] = ("by", "bz", "omega", "phi", "kappa")
TOL = 1e-10
MAX_ITER = 50


def _iterate(p: CheckedPair, theta: np.ndarray, options: AdjustOptions, tol: float,
             max_iter: int) -> tuple[np.ndarray, AdjustmentResult, Intersection,
                                     np.ndarray | None, list[dict[str, Any]], bool,
                                     str | None]:
    """Steps 1-4 from ``theta``: (totals, last adjustment, intersection, sigmas, history,
    converged, error)."""
    history: list[dict[str, Any]] = []
    error: str | None = None
    converged = False
    res, inter, sig = differential(p, theta, options)
    for k in range(1, max_iter + 1):
        x_base = res.base_x
        corr = max_correction(x_base, p.bx)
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
    return theta, res, inter, sig, history, converged, error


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
    criterion: str = "parallax",
    snoop: bool = False,
    robust: str | None = None,
    sigma_image: float | None = None,
) -> OrientResult:
    """Orient one pair by ``criterion`` (parallax, coplanarity, collinearity; see
    ``roorient.relative.result.CRITERIA``).  Raises InputError/ModelError for unusable
    input; a run that does not converge returns a result with ``converged=False``,
    ``status='failed'`` and the iteration history.

    ``sigma_image``: the std of every image coordinate (as a sigma column); each
    criterion derives its observations' std from it and sigma0 defaults to 1
    (``roorient.relative.weighting``).

    ``snoop``/``robust`` reject blunders through the adjust code
    (``roorient.adjustment.robust``) on every iteration of eq. (1); see
    ``_iterate`` below.  With another criterion the points are rejected so, and
    the criterion is then fitted on the accepted points.
    """
    if criterion not in CRITERIA:
        raise InputError(f"criterion {criterion!r}; expected one of {', '.join(CRITERIA)}")
    pair = with_sigma_image(pair, sigma_image)
    sigma0 = sigma0_for(sigma0, sigma_image)
    p = check_pair(pair, focal, bx)
    check_lines(p)
    warnings = image_warnings(p)
    if snoop or robust:
        out = orient_robust(p, sigma0=sigma0, tol=tol, max_iter=max_iter, start=start,
                           std=std, criterion=criterion, snoop=snoop, robust=robust)
    elif criterion == "coplanarity":
        out = fit_coplanarity(p, sigma0=sigma0, tol=tol, max_iter=max_iter, start=start)
    elif criterion == "collinearity":
        out = fit_collinearity(p, sigma0=sigma0, tol=tol, max_iter=max_iter, start=start)
    else:
        out = orient_parallax(p, sigma0=sigma0, tol=tol, max_iter=max_iter, start=start,
                              std=std)
    if std and p.cov_factor is not None:  # the interior orientation's part of the std
        out = with_interior(out, p, sigma0, parallax_solver)
    if out.converged:
        warnings += base_warnings(p, out.totals, out.Z)
    if out.converged and out.adjustment is not None and out.fit is None:
        # the final eq. (1) adjustment's own checks (roorient.adjustment.checks: e.g. a
        # sigma0 of mm with a sigma column, which makes the global test fail by 300x)
        warnings += tuple(w for w in out.adjustment.warnings if w not in warnings)
    return replace(out, warnings=warnings) if warnings else out


def orient_parallax(p: CheckedPair, *, sigma0: float | None = None, tol: float = TOL,
                    max_iter: int = MAX_ITER, start: np.ndarray | None = None,
                    std: bool = True) -> OrientResult:
    """The parallax criterion: eq. (1) iterated (steps 1-4 of the module docstring)."""
    options = AdjustOptions(base=p.bx, centre="diagonal", sigma0=sigma0)
    theta = np.zeros(5) if start is None else np.asarray(start, float).copy()
    theta, res, inter, sig, history, converged, error = _iterate(p, theta, options, tol,
                                                                 max_iter)
    k_mat = None
    if converged and std:
        k_mat = total_jacobian(p, theta, options, sig)
    out = OrientResult.build(p, theta, res, inter, k_mat, converged, len(history), tol,
                             max_iter, tuple(history), error)
    if not converged:
        return out
    return with_precision(out, p, image_sigma(p, out.sigma0, parallax_gradient(p, theta)))


def _fit(p: CheckedPair, criterion: str, start: np.ndarray, **kw: Any) -> OrientResult:
    if criterion == "coplanarity":
        return fit_coplanarity(p, start=start, **kw)
    if criterion == "collinearity":
        return fit_collinearity(p, start=start, **kw)
    return orient_parallax(p, start=start, **kw)


def _ransac(p: CheckedPair) -> dict[str, Any]:
    """``ROUNDS`` least-median steps from zero (``roorient.relative.ransac``)."""
    rng = np.random.default_rng(SEED)
    theta = np.zeros(5)
    rounds = []
    for _ in range(ROUNDS):
        x_base, log = lmeds_step(p, theta, rng)
        theta = apply_correction(theta, p.bx, x_base)
        rounds.append(log)
    return {"totals": theta, "rounds": rounds}


def orient_robust(p: CheckedPair, *, sigma0: float | None, tol: float, max_iter: int,
                  start: np.ndarray | None, std: bool, criterion: str, snoop: bool,
                  robust: str | None) -> OrientResult:
    """Robust orientation: eq. (1) iterated with snooping / IRLS on every step.

    Every differential adjustment goes through the adjust code with ``snoop`` /
    ``robust`` (``roorient.adjustment.robust``: the same weight functions, tests and
    rejection rule as ``roorient adjust``); points whose rays do not meet in front of
    both cameras at the current totals are left out of that step.  From the
    converged totals, the criterion is fitted again on the accepted points alone
    (an ordinary solution: its statistics are those of the accepted points), and
    the model coordinates and sigmas are given for every input point.  When the
    iteration from zero does not converge, it restarts from a RANSAC start
    (``roorient.relative.ransac``).
    """
    options = AdjustOptions(base=p.bx, centre="diagonal", sigma0=sigma0, snoop=snoop,
                            robust=robust)
    theta0 = np.zeros(5) if start is None else np.asarray(start, float).copy()
    ransac = None
    theta, converged, error = theta0, False, None
    try:
        theta, res, _, _, history, converged, error = _iterate(p, theta0, options, tol,
                                                               max_iter)
    except ModelError as exc:  # e.g. no 6 points in front of both cameras at the start
        error = exc.message
    if not converged and start is None:
        ransac = _ransac(p)
        theta, res, _, _, history, converged, error = _iterate(p, ransac["totals"],
                                                               options, tol, max_iter)
    if not converged:
        out = orient_parallax(p, sigma0=sigma0, tol=tol, max_iter=max_iter, start=theta,
                              std=False)
        return replace(out, error=error)
    kept = set(res.points)
    accepted = np.array([q in kept for q in p.points])
    extra = dict(res.extra)
    rejected = list(extra.pop("rejected", []))
    if "robust" in extra:
        extra["irls"] = extra.pop("robust")
    named = {e["point"] for e in rejected}
    for i in np.flatnonzero(~accepted):
        if p.points[i] not in named:
            rejected.append({"point": p.points[i], "line": p.lines[i] if p.lines else None,
                             "v": None, "w": None,
                             "reason": "its rays do not meet in front of both cameras"})
    sub = p.subset(accepted)
    out = _fit(sub, criterion, theta, sigma0=sigma0, tol=tol, max_iter=max_iter,
               **({"std": std} if criterion == "parallax" else {}))
    inter = intersect(p.x1, p.y1, p.x2, p.y2, p.c, p.bx, out.totals)
    X, Y, Z = inter.X.copy(), inter.Y.copy(), inter.Z.copy()
    if criterion == "collinearity":  # the bundle's own points where it has them
        idx = np.flatnonzero(accepted)
        X[idx], Y[idx], Z[idx] = out.X, out.Y, out.Z
    full = replace(out, points=p.points, lines=p.lines, X=X, Y=Y, Z=Z, py=-inter.pY,
                   accepted=accepted, rejected=tuple(rejected),
                   robust={**extra, "start": "LMedS" if ransac else "zero",
                           "lmeds": ransac and ransac["rounds"], "history": history},
                   point_std=None)
    s0 = full.sigma0
    if criterion == "parallax":
        grad = parallax_gradient(p, full.totals)
    else:
        r1, r2 = rays(p.x1, p.y1, p.x2, p.y2, p.c, full.totals)
        t = full.totals
        grad = image_gradient(r1, r2, rotation_matrix(t[2], t[3], t[4]),
                              np.array([p.bx, t[0], t[1]]))
    full = with_precision(full, p, image_sigma(p, s0, grad))
    if criterion == "collinearity" and out.point_std is not None and full.point_std is not None:
        point_std = full.point_std.copy()  # the bundle's own where it has the points
        point_std[np.flatnonzero(accepted)] = out.point_std
        full = replace(full, point_std=point_std)
    return full


def orient(
    x1: Any, y1: Any, x2: Any, y2: Any, *, focal: float, bx: float | None = None,
    sigma: Any = None, points: Any = None, name: str = "pair", sigma0: float | None = None,
    tol: float = TOL, max_iter: int = MAX_ITER, std: bool = True,
    criterion: str = "parallax", snoop: bool = False, robust: str | None = None,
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
    return orient_pair(pair, bx=bx, sigma0=sigma0, tol=tol, max_iter=max_iter, std=std,
                       criterion=criterion, snoop=snoop, robust=robust)
