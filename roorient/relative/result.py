"""The frozen result of ``roorient.relative.iterate``; ``to_dict()`` gives the JSON record.

Record layout (schema ``roorient/orient/1``)::

    {"schema", "model", "source", "status", "error", "n", "redundancy",
     "units", "convention",
     "elements": {"by"|"bz"|"omega"|"phi"|"kappa": {"value", "std", "std_image",
                                                    "std_interior"}},
     "precision": {"std", "std_image", "std_interior", "interior"},  # what the std hold
     "bx", "focal", "iterations", "converged", "tolerance", "max_iter",
     "m0", "sigma0": {"value", "source"}, "weighting", "correlation",
     "history": [...],  # per iteration: the corrections solved from the parallaxes
                        # left by the previous one, their rms and m0, the new totals
     "points": [{"point", "X", "Y", "Z", "py", "v", ...}],
     "residuals": [...], "adjustment": {... the final roorient/adjust/1 record}}

Lengths (by, bz, bx, X, Y, Z, py, v) are in the unit of the image
coordinates at model scale; angles in ``angle_unit``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from roorient.model import ANGLES
from roorient.result import AdjustmentResult, clean, correlation_of
from roorient.units import angle_factor

if TYPE_CHECKING:
    from roorient.relative.rays import CheckedPair, Intersection

SCHEMA = "roorient/orient/1"
#: the estimation criteria of ``roorient orient --criterion``
CRITERIA: dict[str, str] = {
    "parallax": "Jochmann's eq. (1) on the model y-parallaxes, iterated (least squares of "
                "p_y)",
    "coplanarity": "least squares on the coplanarity condition det[B; r_L; M_R^T r_R] = 0 "
                   "(unweighted, or each condition over its sigma from the image sigmas)",
    "collinearity": "bundle: the model points are unknowns, least squares of the four "
                    "image coordinates of every point (B. A. Dewitt's relor)",
}
TOTALS: tuple[str, ...] = ("by", "bz", "omega", "phi", "kappa")
ANGLE_TOTALS = frozenset({"omega", "phi", "kappa"})
CONVENTION = {
    "image": "right-handed, reduced to the principal point, image plane at z = -c",
    "rotation": "M = M_kappa M_phi M_omega (object to image; omega about x, phi about y, "
                "kappa about z), Wolf & Dewitt / Kraus",
    "orientation": "dependent: left image fixed (M1 = I at the origin), right centre at "
                   "(bx, by, bz) with M2(omega, phi, kappa); bx fixed",
    "model": "Kraus model system: X along bx, Z up, Y right-handed (points below the "
             "cameras have Z < 0)",
    "py": "the paper's y-parallax p_y = -(Y_right - Y_left) (paper system x=X, y=-Y, z=-Z)",
}


def record_schema() -> dict[str, Any]:
    """The JSON Schema of an orient record, shipped in the package."""
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/orient-record.json").read_text("utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


@dataclass(frozen=True)
class Fit:
    """The criterion's own least squares, when it is not eq. (1) (coplanarity, collinearity)."""

    m0: float | None
    sigma0: float | None
    sigma0_source: str | None
    weighting: str  # "unit" | "sigma"
    m0_unit: str
    residuals: tuple[dict[str, Any], ...]  # per point (input order), JSON-ready fields
    extra: dict[str, Any]  # criterion-specific summary fields (e.g. image rms)


@dataclass(frozen=True)
class OrientResult:
    """A relative orientation.  Angles in radians; lengths in the image unit (model scale)."""

    model: str
    source: str | None
    n: int
    focal: float
    bx: float
    unit: str
    totals: np.ndarray  # (by, bz, omega, phi, kappa)
    cov_cofactor: np.ndarray | None  # K Q_base K^T (unit weight)
    jacobian: np.ndarray | None  # K: paper differential elements -> totals
    converged: bool
    iterations: int
    tolerance: float
    max_iter: int
    history: tuple[dict[str, Any], ...]
    error: str | None
    points: tuple[str, ...]
    lines: tuple[int, ...]
    X: np.ndarray
    Y: np.ndarray
    Z: np.ndarray
    py: np.ndarray  # the paper's p_y at the final orientation
    adjustment: AdjustmentResult | None  # the final differential adjustment (eq. 1)
    criterion: str = "parallax"
    fit: Fit | None = None  # the criterion's own statistics (None: parallax, see adjustment)
    point_std: np.ndarray | None = None  # (N, 3) sigma of X, Y, Z (roorient.relative.precision)
    accepted: np.ndarray | None = None  # (N,) bool: used in the final solution (robust)
    rejected: tuple[dict[str, Any], ...] = ()  # rejected points with their test values
    robust: dict[str, Any] | None = None  # how points were rejected (snooping / IRLS logs)
    warnings: tuple[str, ...] = ()  # the geometry in words (roorient.relative.degenerate)
    #: (5, 5) the interior orientation's part of the covariance of the totals, propagated
    #: (roorient.relative.interior_part); None when the input has no interior orientation
    cov_interior: np.ndarray | None = None
    point_std_interior: np.ndarray | None = None  # (N, 3) its part of point_std

    @classmethod
    def build(cls, pair: CheckedPair, theta: np.ndarray, res: AdjustmentResult,
              inter: Intersection, k_mat: np.ndarray | None, converged: bool,
              iterations: int, tol: float, max_iter: int,
              history: tuple[dict[str, Any], ...], error: str | None) -> OrientResult:
        cof = None if k_mat is None else k_mat @ res.base_Q @ k_mat.T
        return cls(pair.name, pair.source, len(pair.points), pair.c, pair.bx, pair.unit,
                   np.asarray(theta, float), cof, k_mat, converged, iterations, tol, max_iter,
                   history, error, pair.points, pair.lines, inter.X, inter.Y, inter.Z,
                   -inter.pY, res)

    @property
    def status(self) -> str:
        return "ok" if self.converged and self.error is None else "failed"

    @property
    def m0(self) -> float | None:
        if self.fit is not None:
            return self.fit.m0
        return None if self.adjustment is None else self.adjustment.m0

    @property
    def sigma0(self) -> float | None:
        if self.fit is not None:
            return self.fit.sigma0
        return None if self.adjustment is None else self.adjustment.sigma0

    @property
    def cov_image(self) -> np.ndarray | None:
        """sigma0² Q of the totals: the part of the image measurements."""
        if self.cov_cofactor is None or self.sigma0 is None:
            return None
        return np.asarray(self.cov_cofactor * self.sigma0 ** 2)

    @property
    def cov(self) -> np.ndarray | None:
        """The covariance of the totals: the image part plus the interior part."""
        c = self.cov_image
        if c is None or self.cov_interior is None:
            return c
        return np.asarray(c + self.cov_interior)

    @property
    def std_image(self) -> np.ndarray | None:
        if self.cov_cofactor is None or self.sigma0 is None:
            return None
        return np.sqrt(np.diag(self.cov_cofactor)) * self.sigma0

    @property
    def std_interior(self) -> np.ndarray | None:
        if self.cov_interior is None:
            return None
        return np.sqrt(np.clip(np.diag(self.cov_interior), 0.0, None))

    @property
    def std(self) -> np.ndarray | None:
        """The std of the totals: sqrt(std_image² + std_interior²)."""
        img, inner = self.std_image, self.std_interior
        if img is None or inner is None:
            return img
        return np.asarray(np.sqrt(img ** 2 + inner ** 2))

    def precision(self) -> dict[str, Any]:
        """What the std of the record hold, in words (the record's ``precision``)."""
        has = self.cov_interior is not None
        return {
            "std": ("total: sqrt(std_image^2 + std_interior^2)" if has
                    else "the image measurements only (std_image)"),
            "std_image": "the image coordinates: sigma0^2 Q of the criterion's own least "
                         "squares",
            "std_interior": ("the interior orientation of both photos: each photo's "
                             "transform covariance propagated to first order by the "
                             "sensitivity of the solution to the refined coordinates "
                             "(their correlation within a photo kept)" if has
                             else None),
            "interior": has,
            "points": ("sX, sY, sZ hold both parts" if has
                       else "sX, sY, sZ: the image measurements only"),
        }

    @property
    def elements(self) -> dict[str, tuple[float, float | None]]:
        s = self.std
        return {name: (float(self.totals[i]), None if s is None else float(s[i]))
                for i, name in enumerate(TOTALS)}

    def _m0_unit(self) -> str:
        if self.fit is not None:
            return self.fit.m0_unit
        assert self.adjustment is not None
        return (f"{self.unit} (y-parallax at model scale)"
                if self.adjustment.weighting == "unit"
                else "1 (ratio to the image-coordinate sigma)")

    def _point_rows(self, per_point: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """One row per input point: model coordinates, p_y, sigmas, the residual fields."""
        if self.fit is not None:
            per_point = list(self.fit.residuals)
        by_id: dict[str, dict[str, Any]] = {}
        if len(per_point) != len(self.points):  # robust: the adjustment holds the accepted points
            by_id = {str(r.get("point")): r for r in per_point}
        pts = []
        for i, p in enumerate(self.points):
            row: dict[str, Any] = {"point": p, "X": self.X[i], "Y": self.Y[i],
                                   "Z": self.Z[i], "py": self.py[i]}
            if self.point_std is not None:
                row.update({"sX": self.point_std[i, 0], "sY": self.point_std[i, 1],
                            "sZ": self.point_std[i, 2]})
            if self.point_std_interior is not None:  # its part of sX, sY, sZ
                row.update({f"s{a}_interior": self.point_std_interior[i, j]
                            for j, a in enumerate("XYZ")})
            if self.accepted is not None:
                row["accepted"] = bool(self.accepted[i])
            extra = by_id.get(p) if by_id else (per_point[i] if i < len(per_point) else None)
            if extra:
                row.update({k: v for k, v in extra.items() if k not in ("point", "line")})
            if self.lines:
                row["line"] = self.lines[i]
            pts.append(row)
        return pts

    def to_dict(self, angle_unit: str = "rad", residuals: bool = True) -> dict[str, Any]:
        f = angle_factor(angle_unit)
        adj = self.adjustment
        std, std_image, std_interior = self.std, self.std_image, self.std_interior
        elements = {}
        for i, name in enumerate(TOTALS):
            k = f if name in ANGLE_TOTALS else 1.0
            elements[name] = {"value": self.totals[i] * k,
                              "std": None if std is None else std[i] * k,
                              "std_image": None if std_image is None else std_image[i] * k,
                              "std_interior": (None if std_interior is None
                                               else std_interior[i] * k)}
        history = []
        for h in self.history:
            corr = {n: (v * f if n in ANGLES else v) for n, v in h["corrections"].items()}
            tot = {n: (v * f if n in ANGLE_TOTALS else v) for n, v in h["totals"].items()}
            history.append({**h, "corrections": corr, "totals": tot})
        adj_rec = None if adj is None else adj.to_dict(angle_unit=angle_unit,
                                                       residuals=residuals)
        fit = self.fit
        rec: dict[str, Any] = {
            "schema": SCHEMA,
            "model": self.model,
            "source": self.source,
            "status": self.status,
            "error": self.error,
            "criterion": self.criterion,
            "n": self.n,
            "redundancy": self.n - 5,
            "units": {
                "image": self.unit,
                "length": f"{self.unit} (image unit at model scale)",
                "angle": angle_unit,
                "m0": self._m0_unit(),
                "tolerance": "dimensionless: max(|db_y|/bx, |db_z|/bx, |dkappa|, |dphi|, "
                             "|domega| in rad)",
            },
            "convention": CONVENTION,
            "elements": elements,
            "bx": self.bx,
            "focal": self.focal,
            "iterations": self.iterations,
            "converged": self.converged,
            "tolerance": self.tolerance,
            "max_iter": self.max_iter,
            "m0": self.m0,
            "sigma0": ({"value": fit.sigma0, "source": fit.sigma0_source} if fit is not None
                       else {"value": adj.sigma0 if adj else None,
                             "source": adj.sigma0_source if adj else None}),
            "weighting": fit.weighting if fit is not None else (adj.weighting if adj else None),
            "correlation": (None if self.cov_cofactor is None else correlation_of(
                self.cov if self.cov is not None else self.cov_cofactor)),
            "precision": self.precision(),
            "history": history,
        }
        if fit is not None:
            rec.update(fit.extra)
        rec["warnings"] = list(self.warnings)  # always there, as in adjust records
        if self.accepted is not None:
            rec["n_accepted"] = int(np.count_nonzero(self.accepted))
            rec["rejected"] = list(self.rejected)
            rec["robust"] = self.robust
        if residuals:
            per_point = (adj_rec.get("residuals") or []) if adj_rec else []
            rec["points"] = self._point_rows(per_point)
            rec["residuals"] = (per_point if fit is None else list(fit.residuals))
        if adj_rec is not None:
            rec["adjustment"] = adj_rec
        return clean(rec)
