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
parallax criterion measures p_y along the model's Y, which differs between the two
systems; ``orient_parallax_independent`` iterates eq. (1i) in the independent system
itself (its own estimator, docs/orient.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.errors import GeometryError
from roorient.result import AdjustmentResult
from roorient.rotation import angles_from_matrix, m_omega, rotation_matrix, small_rotation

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


def correct(m1: np.ndarray, m2: np.ndarray, x: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Remove the independent departure x = (dkappa1, dphi1, dkappa2, dphi2, domega2), in
    the paper's signs, from the images' rotations: each bundle turns back about its own
    projection centre (the rule of ``iterate.apply_correction``: the paper's turn
    (dkappa, dphi, domega) is the Kraus turn (-domega, -dphi, -dkappa)); then the model
    is turned about the base line so that the left image has no omega."""
    dkappa1, dphi1, dkappa2, dphi2, domega2 = (float(v) for v in x)
    m1 = m1 @ small_rotation(np.array([0.0, -dphi1, -dkappa1]))
    m2 = m2 @ small_rotation(np.array([-domega2, -dphi2, -dkappa2]))
    omega1, _, _ = angles_from_matrix(m1)
    turn = m_omega(omega1)  # M1 M_omega(omega1)^T has omega = 0; the base stays on X
    return m1 @ turn.T, m2 @ turn.T


# ------------------------------------------------- the parallax criterion in (1i)


@dataclass(frozen=True)
class IndependentParallax:
    """Eq. (1i) iterated in the independent model system (``orient_parallax_independent``):
    ``totals`` (kappa1, phi1, kappa2, phi2, omega2), their cofactor (unit weight) and the
    final adjustment of eq. (1i) (its m0, residuals and tests)."""

    b: float
    totals: np.ndarray
    cov_cofactor: np.ndarray | None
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
            "estimator": "eq. (1i) iterated on the y-parallaxes of the independent model "
                         "system (roorient.relative.independent)",
            "elements": {name: {"value": float(self.totals[i]) * f,
                                "std": None if std is None else float(std[i]) * f}
                         for i, name in enumerate(NAMES)},
            "correlation": None if cov is None else correlation_of(cov),
            "m0": self.adjustment.m0,
            "iterations": self.iterations,
            "converged": self.converged,
            "error": self.error,
        }


def _matrices(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return rotation_matrix(0.0, t[1], t[0]), rotation_matrix(t[4], t[3], t[2])


def _totals(m1: np.ndarray, m2: np.ndarray) -> np.ndarray:
    _, phi1, kappa1 = angles_from_matrix(m1)
    omega2, phi2, kappa2 = angles_from_matrix(m2)
    return np.array([kappa1, phi1, kappa2, phi2, omega2])


def _intersection(p: CheckedPair, b: float, m1: np.ndarray, m2: np.ndarray,
                  dx: tuple[np.ndarray, ...] | None = None) -> Intersection:
    from roorient.relative.rays import intersect_rays

    x1, y1, x2, y2 = (p.x1, p.y1, p.x2, p.y2) if dx is None else dx
    u1 = np.column_stack([x1, y1, np.full_like(x1, -p.c)])
    u2 = np.column_stack([x2, y2, np.full_like(x2, -p.c)])
    return intersect_rays(u1 @ m1, u2 @ m2, b, 0.0, 0.0)


def _sigma_py(p: CheckedPair, b: float, m1: np.ndarray, m2: np.ndarray) -> np.ndarray:
    """Std of p_Y from the image sigma: sigma * |d p_Y / d(x1, y1, x2, y2)| (central
    differences)."""
    assert p.sigma is not None
    h = 1e-6 * p.c
    base = [p.x1, p.y1, p.x2, p.y2]
    g2 = np.zeros(len(p.x1))
    for k in range(4):
        up = [a + h if j == k else a for j, a in enumerate(base)]
        dn = [a - h if j == k else a for j, a in enumerate(base)]
        d = (_intersection(p, b, m1, m2, tuple(up)).pY
             - _intersection(p, b, m1, m2, tuple(dn)).pY) / (2 * h)
        g2 += d * d
    out: np.ndarray = p.sigma * np.sqrt(g2)
    return out


def _differential(p: CheckedPair, b: float, m1: np.ndarray, m2: np.ndarray,
                  options: AdjustOptions, sigma_py: np.ndarray | None
                  ) -> AdjustmentResult:
    """Eq. (1i) adjusted on the model y-parallaxes at (m1, m2), in the paper's system."""
    from roorient.adjustment.stream import adjust
    from roorient.io.parallax import ParsedModel

    inter = _intersection(p, b, m1, m2)
    if not (np.all(inter.lam1 > 0) and np.all(inter.lam2 > 0)):
        raise GeometryError("a point's rays do not meet in front of both cameras in the "
                            "independent model system", model=p.name, source=p.source)
    model = ParsedModel(name=p.name, source=p.source, points=p.points, x=inter.X,
                        y=-inter.Y, z=-inter.Z, py=-inter.pY, sigma=sigma_py, base=b,
                        unit=p.unit, lines=p.lines)
    return adjust(model, options=options)


def orient_parallax_independent(p: CheckedPair, start: Any, *, sigma0: float | None = None,
                                tol: float = 1e-10, max_iter: int = 50
                                ) -> IndependentParallax:
    """The parallax criterion in the independent elements: from the dependent totals
    ``start`` (by, bz, omega, phi, kappa at ``p.bx``, e.g. zero or a converged
    orientation), intersect the rays in the independent system, adjust eq. (1i)
    (``--elements independent`` of adjust), turn each bundle back about its projection
    centre (``correct``), until every correction is below ``tol`` (rad)."""
    options = AdjustOptions(base=None, sigma0=sigma0, elements="independent")
    b, t = independent_totals(p.bx, start)
    m1, m2 = _matrices(t)
    sig = None if p.sigma is None else _sigma_py(p, b, m1, m2)
    history: list[dict[str, Any]] = []
    res = _differential(p, b, m1, m2, options, sig)
    converged, error = False, None
    for k in range(1, max_iter + 1):
        corr = float(np.max(np.abs(res.x)))
        m1, m2 = correct(m1, m2, res.x)
        history.append({"iteration": k, "corrections": dict(zip(res.element_set.names,
                                                                 res.x.tolist())),
                        "max_correction": corr, "m0": res.m0,
                        "totals": dict(zip(NAMES, _totals(m1, m2).tolist()))})
        if p.sigma is not None:
            sig = _sigma_py(p, b, m1, m2)
        res = _differential(p, b, m1, m2, options, sig)
        if corr < tol:
            converged = True
            break
    if not converged:
        error = (f"eq. (1i) did not converge in {max_iter} iterations (largest correction "
                 f"{history[-1]['max_correction']:.3g} > {tol:g})")
    totals = _totals(m1, m2)
    cof = None
    if converged:
        # K = (d x / d totals)^-1 at the solution, the weights held fixed
        dxdt = np.empty((5, 5))
        for j in range(5):
            up, dn = totals.copy(), totals.copy()
            up[j] += 1e-6
            dn[j] -= 1e-6
            xu = _differential(p, b, *_matrices(up), options, sig).x
            xd = _differential(p, b, *_matrices(dn), options, sig).x
            dxdt[:, j] = (xu - xd) / 2e-6
        k_mat = np.linalg.inv(dxdt)
        cof = k_mat @ res.Q @ k_mat.T
    return IndependentParallax(b, totals, cof, res, converged, len(history), tuple(history),
                               error)


def independent_record(p: CheckedPair, res: OrientResult, angle_unit: str = "rad", *,
                       sigma0: float | None = None, tol: float = 1e-10, max_iter: int = 50
                       ) -> dict[str, Any]:
    """The orient record's ``independent`` block of a converged orientation ``res`` of
    the pair ``p`` (``orient --elements independent``).

    Coplanarity and collinearity: the criterion's estimate converted exactly
    (``independent_block``; the same m0 and model, turned).  Parallax: eq. (1i) iterated
    in the independent system from the dependent solution (``orient_parallax_independent``,
    on the accepted points of a robust run), with the exact conversion of the
    dependent estimate beside it (``from_dependent``).
    """
    from roorient.record import clean

    conv = independent_block(res, angle_unit)
    if res.criterion != "parallax":
        out = {**conv, "estimator": f"the {res.criterion} estimate, converted exactly (the "
               "criterion does not depend on the model system)", "m0": res.m0}
    else:
        from roorient.errors import ModelError

        sub = p if res.accepted is None else p.subset(res.accepted)
        try:
            fit = orient_parallax_independent(sub, res.totals, sigma0=sigma0, tol=tol,
                                              max_iter=max_iter)
            out = {**fit.block(angle_unit), "convention": conv["convention"],
                   "from_dependent": conv["elements"]}
        except ModelError as exc:  # the dependent solution stands; say why (1i) failed
            out = {**conv, "m0": None, "converged": False, "error": exc.message,
                   "from_dependent": conv["elements"]}
    cleaned: dict[str, Any] = clean(out)
    return cleaned
