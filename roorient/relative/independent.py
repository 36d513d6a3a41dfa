"""Independent relative orientation of a pair from image coordinates (issue 25).

The dependent orientation of ``roorient.relative.iterate`` fixes the left image
(M1 = I at the origin) and gives the right centre (bx, by, bz) and M2(omega, phi,
kappa).  The independent orientation fixes the base along X, B = (b, 0, 0), and turns
both images: M1 = M_kappa(kappa1) M_phi(phi1) (no omega1: a turn about the base line
is the model's, not the pair's) and M2 = M(omega2, phi2, kappa2).  The conventions
are those of ``roorient.rotation`` (M = M_kappa M_phi M_omega, object to image;
Kraus model system, X along the base, Z up).  Angles in radians; lengths in the image
unit at model scale.

The two are the same relative orientation in two model systems.  Turning the model
by G (P' = G P) turns every image's M into M G^T; the independent system is the one
with G B = |B| e_X and M1 G^T free of omega, so with H = G^T = M_kappa(kappa1)
M_phi(phi1):

    H e_X = (cos kappa1 cos phi1, -sin kappa1 cos phi1, sin phi1) = B / |B|
    kappa1 = atan2(-by, bx),  phi1 = asin(bz / |B|),  M2' = M2 H,  b = |B|

and back: B = H (b, 0, 0), rescaled to the dependent bx, and M2 = M2' H^T.  Both
directions are exact (no linearisation), so a converged orientation converts and
converts back to its own digits.  To first order, with the paper's signs
(``roorient.relative.iterate``: its dkappa = -d kappa, ...) these are eq. (2i) of
``roorient.elements``: kappa1 = -by/bx, i.e. the paper's dkappa1 = -db_y/b.

The criteria's estimates do not depend on the model system where their residuals do
not: coplanarity (det[B; r_L; r_R] is unchanged by a turn of the model) and
collinearity (image residuals) give the same m0 and the same model, turned.  The
parallax criterion's p_y is a distance along the model's Y, which is a different
direction in the two systems; measured in one frame for both (the dependent model
system, the left image's axes), both sets minimise the same function, and
``orient_parallax_independent`` iterates eq. (1i) on the parallaxes of that frame to
the dependent solution's m0 and model (docs/conventions.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.result import AdjustmentResult
from roorient.rotation import angles_from_matrix, rotation_matrix

if TYPE_CHECKING:
    from roorient.relative.rays import CheckedPair, Intersection
    from roorient.relative.result import OrientResult

#: the independent totals, in this order (radians): the left image's kappa, phi and the
#: right image's kappa, phi, omega
NAMES: tuple[str, ...] = ("kappa1", "phi1", "kappa2", "phi2", "omega2")


def independent_totals(bx: float, totals: Any) -> tuple[float, np.ndarray]:
    """(b, (kappa1, phi1, kappa2, phi2, omega2)) of a dependent orientation
    (bx; by, bz, omega, phi, kappa), exactly (module docstring)."""
    t = np.asarray(totals, float)
    base = np.array([bx, t[0], t[1]])
    b = float(np.linalg.norm(base))
    kappa1 = math.atan2(-base[1], base[0])
    phi1 = math.asin(max(-1.0, min(1.0, base[2] / b)))
    h = rotation_matrix(0.0, phi1, kappa1)
    omega2, phi2, kappa2 = angles_from_matrix(rotation_matrix(t[2], t[3], t[4]) @ h)
    return b, np.array([kappa1, phi1, kappa2, phi2, omega2])


def dependent_totals(b: float, independent: Any, bx: float) -> np.ndarray:
    """(by, bz, omega, phi, kappa) at the dependent ``bx`` of an independent orientation
    (b; kappa1, phi1, kappa2, phi2, omega2), exactly."""
    kappa1, phi1, kappa2, phi2, omega2 = (float(v) for v in independent)
    h = rotation_matrix(0.0, phi1, kappa1)
    base = h @ np.array([b, 0.0, 0.0])
    scale = bx / base[0]
    omega, phi, kappa = angles_from_matrix(rotation_matrix(omega2, phi2, kappa2) @ h.T)
    return np.array([base[1] * scale, base[2] * scale, omega, phi, kappa])


def model_turn(bx: float, totals: Any) -> np.ndarray:
    """G: the dependent model's points P become the independent model's G P."""
    t = np.asarray(totals, float)
    _, ind = independent_totals(bx, t)
    return rotation_matrix(0.0, ind[1], ind[0]).T


def independent_jacobian(bx: float, totals: Any, step: float = 1e-7) -> np.ndarray:
    """d (kappa1 .. omega2) / d (by, bz, omega, phi, kappa), central differences (5, 5)."""
    t = np.asarray(totals, float)
    steps = np.array([step * bx, step * bx, step, step, step])
    jac = np.empty((5, 5))
    for j in range(5):
        up, dn = t.copy(), t.copy()
        up[j] += steps[j]
        dn[j] -= steps[j]
        jac[:, j] = (independent_totals(bx, up)[1] - independent_totals(bx, dn)[1]) / (
            2 * steps[j])
    return jac


def independent_block(res: OrientResult, angle_unit: str = "rad") -> dict[str, Any]:
    """The record's ``independent`` block of a converged orientation: b, the five totals
    with their std (the totals' covariance through ``independent_jacobian``) and their
    correlation, in ``angle_unit``."""
    from roorient.result import correlation_of
    from roorient.units import angle_factor

    f = angle_factor(angle_unit)
    b, ind = independent_totals(res.bx, res.totals)
    cov = None
    if res.cov_cofactor is not None:
        jac = independent_jacobian(res.bx, res.totals)
        cov = jac @ res.cov_cofactor @ jac.T
    s0 = res.sigma0
    std = None if cov is None or s0 is None else np.sqrt(np.diag(cov)) * s0
    return {
        "b": b,
        "convention": "base along X, B = (b, 0, 0) with b = |(bx, by, bz)|; left image "
                      "M1 = M_kappa(kappa1) M_phi(phi1), right M2 = M(omega2, phi2, "
                      "kappa2); the dependent model turned, not scaled "
                      "(roorient.relative.independent)",
        "elements": {name: {"value": float(ind[i]) * f,
                            "std": None if std is None else float(std[i]) * f}
                     for i, name in enumerate(NAMES)},
        "correlation": None if cov is None else correlation_of(cov),
    }


# ------------------------------------------------- the parallax criterion in (1i)


@dataclass(frozen=True)
class IndependentParallax:
    """Eq. (1i) iterated on the y-parallaxes of the common frame
    (``orient_parallax_independent``): ``totals`` (kappa1, phi1, kappa2, phi2, omega2) at
    base ``b``, their cofactor (unit weight), the model points turned into the
    independent system (``X``, (N, 3)) and the final adjustment of eq. (1i) (its
    dkappa1 .. domega2, m0, residuals and tests)."""

    b: float
    totals: np.ndarray
    cov_cofactor: np.ndarray | None
    X: np.ndarray
    adjustment: AdjustmentResult
    converged: bool
    iterations: int
    history: tuple[dict[str, Any], ...]
    error: str | None

    def block(self, angle_unit: str = "rad") -> dict[str, Any]:
        from roorient.result import correlation_of
        from roorient.units import angle_factor

        f = angle_factor(angle_unit)
        s0 = self.adjustment.sigma0
        cov = self.cov_cofactor
        std = None if cov is None or s0 is None else np.sqrt(np.diag(cov)) * s0
        return {
            "b": self.b,
            "estimator": "eq. (1i) iterated on the y-parallaxes of the dependent model "
                         "system, the criterion's common frame (roorient.relative."
                         "independent, docs/conventions.md)",
            "elements": {name: {"value": float(self.totals[i]) * f,
                                "std": None if std is None else float(std[i]) * f}
                         for i, name in enumerate(NAMES)},
            "correlation": None if cov is None else correlation_of(cov),
            "m0": self.adjustment.m0,
            "iterations": self.iterations,
            "converged": self.converged,
            "error": self.error,
            "adjustment": self.adjustment.to_dict(angle_unit=angle_unit, residuals=False),
        }


def _step(p: CheckedPair, theta: np.ndarray, options: AdjustOptions,
          sigma_py: np.ndarray | None = None
          ) -> tuple[AdjustmentResult, Intersection, np.ndarray, np.ndarray | None]:
    """Eq. (1i) adjusted on the y-parallaxes of the common frame at the dependent totals
    ``theta``, and its correction in the base-centred dependent elements: (2i),
    x_base = J x (exact for the adjustments, A_independent = A_base J); the y-parallaxes'
    sigmas used (from the image sigma at ``theta`` unless ``sigma_py``)."""
    from roorient.elements import independent_to_base
    from roorient.relative.parallax_step import differential

    res, inter, sig = differential(p, theta, options, sigma_py)
    return res, inter, independent_to_base(p.bx) @ res.x, sig


def orient_parallax_independent(p: CheckedPair, start: Any, *, sigma0: float | None = None,
                                tol: float = 1e-10, max_iter: int = 50, std: bool = True
                                ) -> IndependentParallax:
    """The parallax criterion in the independent elements (eq. (1i)).

    The y-parallax is measured in one frame for both element sets, the dependent model
    system of ``roorient.relative.iterate`` (the left image's axes): then both sets
    minimise the same function of the same relative orientation, and they give the
    same m0 and the same model (docs/conventions.md, "The parallax criterion in a
    common frame").  From the dependent totals ``start`` (by, bz, omega, phi, kappa at
    ``p.bx``, e.g. zero): intersect, adjust eq. (1i) (``adjust --elements
    independent``), remove the correction (its base-centred form by (2i), the rigid
    motion of ``parallax_step.apply_correction``), until every element of (1i) is below
    ``tol`` (rad); then convert the totals exactly (``independent_totals``).  The
    totals' cofactor is K Q K^T with K = (d x / d totals)^-1 of eq. (1i) (central
    differences, the weights held fixed) taken through the exact conversion (not
    computed with ``std=False``).
    """
    from roorient.relative.parallax_step import apply_correction

    options = AdjustOptions(base=p.bx, sigma0=sigma0, elements="independent")
    theta = np.asarray(start, float).copy()
    history: list[dict[str, Any]] = []
    res, inter, x_base, sig = _step(p, theta, options)
    converged, error = False, None
    for k in range(1, max_iter + 1):
        corr = float(np.max(np.abs(res.x)))
        theta = apply_correction(theta, p.bx, x_base)
        history.append({"iteration": k, "corrections": dict(zip(res.element_set.names,
                                                                 res.x.tolist())),
                        "max_correction": corr, "m0": res.m0,
                        "totals": dict(zip(NAMES, independent_totals(p.bx, theta)[1]
                                           .tolist()))})
        res, inter, x_base, sig = _step(p, theta, options)
        if corr < tol:
            converged = True
            break
    if not converged:
        error = (f"eq. (1i) did not converge in {max_iter} iterations (largest correction "
                 f"{history[-1]['max_correction']:.3g} > {tol:g})")
    b, totals = independent_totals(p.bx, theta)
    cof = None
    if converged and std:
        steps = np.array([1e-6 * p.bx, 1e-6 * p.bx, 1e-6, 1e-6, 1e-6])
        dxdt = np.empty((5, 5))
        for j in range(5):
            up, dn = theta.copy(), theta.copy()
            up[j] += steps[j]
            dn[j] -= steps[j]
            dxdt[:, j] = (_step(p, up, options, sig)[0].x
                          - _step(p, dn, options, sig)[0].x) / (2 * steps[j])
        k_mat = independent_jacobian(p.bx, theta) @ np.linalg.inv(dxdt)
        cof = k_mat @ res.Q @ k_mat.T
    points = np.column_stack([inter.X, inter.Y, inter.Z]) @ model_turn(p.bx, theta).T
    return IndependentParallax(b, totals, cof, points, res, converged, len(history),
                               tuple(history), error)


def independent_record(p: CheckedPair, res: OrientResult, angle_unit: str = "rad", *,
                       sigma0: float | None = None, tol: float = 1e-10, max_iter: int = 50
                       ) -> dict[str, Any]:
    """The orient record's ``independent`` block of a converged orientation ``res`` of
    the pair ``p`` (``orient --elements independent``).

    Coplanarity and collinearity: the criterion's estimate converted exactly
    (``independent_block``; the same m0 and model, turned).  Parallax: eq. (1i) iterated
    on the parallaxes of the common frame (``orient_parallax_independent``, on the
    accepted points of a robust run) from zero (``start``: ``zero``), or from the
    dependent solution where that fails (``dependent``), with the exact conversion of
    the dependent estimate beside it (``from_dependent``: the same to the tolerance).
    """
    from roorient.record import clean

    conv = independent_block(res, angle_unit)
    if res.criterion != "parallax":
        out = {**conv, "estimator": f"the {res.criterion} estimate, converted exactly (the "
               "criterion does not depend on the model system)", "m0": res.m0}
    else:
        from roorient.errors import ModelError

        sub = p if res.accepted is None else p.subset(res.accepted)
        fit, error, start = None, None, "zero"
        for name, theta in (("zero", np.zeros(5)), ("dependent", res.totals)):
            start = name
            try:
                fit = orient_parallax_independent(sub, theta, sigma0=sigma0, tol=tol,
                                                  max_iter=max_iter)
            except ModelError as exc:
                fit, error = None, exc.message
            if fit is not None and fit.converged:
                break
        if fit is not None:
            out = {**fit.block(angle_unit), "start": start,
                   "convention": conv["convention"], "from_dependent": conv["elements"]}
        else:  # the dependent solution stands; say why (1i) failed
            out = {**conv, "m0": None, "converged": False, "error": error,
                   "from_dependent": conv["elements"]}
    cleaned: dict[str, Any] = clean(out)
    return cleaned
