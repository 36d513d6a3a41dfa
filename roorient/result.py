"""Frozen result objects.  ``to_dict()`` gives plain Python (JSON-ready: no
numpy scalars, no NaN) in the record layout of the JSON contract; rendering as
tables, CSV or JSON text lives in ``roorient.cli.output``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roorient.model import ANGLES, ELEMENTS
from roorient.stats import GlobalTest, ObservationStats
from roorient.units import angle_factor

#: the unit of m0 for weighted adjustments (unweighted: the length unit)
M0_UNIT = {"sigma": "1 (ratio to sigma)", "weight": "length per unit weight"}

#: schema identifier written into every adjust record
SCHEMA = "roorient/adjust/1"


def clean(value: Any) -> Any:
    """Plain Python for JSON: numpy scalars and arrays unwrapped, NaN/inf -> None."""
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return clean(value.tolist())
    if isinstance(value, (np.floating, float)):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


@dataclass(frozen=True)
class Element:
    """One element of orientation: its value and mean square error (std)."""

    value: float
    std: float | None


def _elements(x: np.ndarray, std: np.ndarray | None) -> dict[str, Element]:
    return {
        name: Element(float(x[i]), None if std is None else float(std[i]))
        for i, name in enumerate(ELEMENTS)
    }


def _elements_dict(x: np.ndarray, std: np.ndarray | None, angle_unit: str) -> dict[str, Any]:
    f = angle_factor(angle_unit)
    out = {}
    for i, name in enumerate(ELEMENTS):
        k = f if name in ANGLES else 1.0
        out[name] = {
            "value": clean(x[i] * k),
            "std": None if std is None else clean(std[i] * k),
        }
    return out


def correlation_of(q: np.ndarray) -> np.ndarray:
    d = np.sqrt(np.diag(q))
    with np.errstate(invalid="ignore", divide="ignore"):
        return q / np.outer(d, d)


def max_offdiagonal_correlation(q: np.ndarray) -> float:
    """Largest |q_ij| / sqrt(q_ii q_jj), i != j (0 for a diagonal matrix)."""
    c = np.abs(correlation_of(q))
    np.fill_diagonal(c, 0.0)
    return float(np.nanmax(c))


@dataclass(frozen=True)
class AdjustmentResult:
    """The adjustment of one model.  Angles in radians, lengths in the input unit.

    ``x``/``Q`` are the elements (db_y, db_z, dkappa, dphi, domega) about the
    rotation ``centre`` and their cofactor matrix (A^T P A)^-1; ``base_x`` /
    ``base_Q`` are the base-centred elements of the general eq. (2).
    ``std`` uses ``sigma0`` (a priori when given, else m0); it is None when
    neither exists (N = 5 without --sigma0).
    """

    model: str
    source: str | None
    n: int
    redundancy: int
    base: float
    centre: tuple[float, float, float]
    centre_mode: str
    x: np.ndarray
    Q: np.ndarray
    base_x: np.ndarray
    base_Q: np.ndarray
    m0: float | None
    sigma0: float | None
    sigma0_source: str | None
    points: tuple[str, ...]
    v: np.ndarray
    weights: np.ndarray
    weighting: str
    condition: float
    length_unit: str = "unspecified"
    warnings: tuple[str, ...] = ()
    lines: tuple[int, ...] | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    status: str = "ok"
    obs_stats: ObservationStats | None = None  # per-observation tests and reliability
    global_test: GlobalTest | None = None  # None: f = 0 or no a priori sigma0

    @property
    def std(self) -> np.ndarray | None:
        if self.sigma0 is None:
            return None
        return np.sqrt(np.diag(self.Q)) * self.sigma0

    @property
    def base_std(self) -> np.ndarray | None:
        if self.sigma0 is None:
            return None
        return np.sqrt(np.diag(self.base_Q)) * self.sigma0

    @property
    def elements(self) -> dict[str, Element]:
        return _elements(self.x, self.std)

    @property
    def base_elements(self) -> dict[str, Element]:
        return _elements(self.base_x, self.base_std)

    @property
    def correlation(self) -> np.ndarray:
        return correlation_of(self.Q)

    @property
    def base_correlation(self) -> np.ndarray:
        return correlation_of(self.base_Q)

    @property
    def max_correlation(self) -> float:
        """Largest |off-diagonal| correlation of the centred solution."""
        return max_offdiagonal_correlation(self.Q)

    def to_dict(self, angle_unit: str = "rad", residuals: bool = True) -> dict[str, Any]:
        """The JSON record (see the README's JSON contract)."""
        x_d, y_d, z_d = self.centre
        rec: dict[str, Any] = {
            "schema": SCHEMA,
            "model": self.model,
            "source": self.source,
            "n": self.n,
            "redundancy": self.redundancy,
            "status": self.status,
            "error": None,
            "units": {
                "length": self.length_unit,
                "angle": angle_unit,
                "cofactor": "lengths and radians (unit weight)",
                "m0": M0_UNIT.get(self.weighting, self.length_unit) if self.weighting != "unit"
                else self.length_unit,
            },
            "base": self.base,
            "centre": {"x_d": x_d, "y_d": y_d, "z_d": z_d, "mode": self.centre_mode},
            "m0": self.m0,
            "sigma0": {"value": self.sigma0, "source": self.sigma0_source},
            "weighting": self.weighting,
            "elements": _elements_dict(self.x, self.std, angle_unit),
            "base_elements": _elements_dict(self.base_x, self.base_std, angle_unit),
            "condition": self.condition,
            "max_correlation": self.max_correlation,
            "warnings": list(self.warnings),
        }
        rec["global_test"] = None if self.global_test is None else self.global_test.to_dict()
        st = self.obs_stats
        if st is not None:
            block = st.critical_values()
            block["largest"] = self.points[st.largest] if st.largest >= 0 else None
            block["largest_value"] = float(st.w[st.largest]) if st.largest >= 0 else None
            block["outliers"] = int(np.count_nonzero(st.outlier))
            block["locatable"] = st.locatable
            block["note"] = st.note(self.points)
            rec["statistics"] = block
        if residuals:
            rec["cofactor"] = self.Q
            rec["base_cofactor"] = self.base_Q
            rec["correlation"] = self.correlation
            rec["residuals"] = [
                {"point": p, "v": float(v), "weight": float(w)}
                for p, v, w in zip(self.points, self.v, self.weights)
            ]
        rec.update(self.extra)
        out: dict[str, Any] = clean(rec)
        if residuals and st is not None:
            fa = angle_factor(angle_unit)
            k = np.array([fa if e in ANGLES else 1.0 for e in ELEMENTS])
            for entry, more in zip(out["residuals"], st.residual_records(k)):
                entry.update(more)
        return out


@dataclass(frozen=True)
class FailedModel:
    """A model that could not be adjusted, with the reason."""

    model: str
    source: str | None
    n: int
    error: str
    line: int | None = None
    status: str = "failed"

    def to_dict(self, angle_unit: str = "rad", residuals: bool = True) -> dict[str, Any]:
        return clean(
            {
                "schema": SCHEMA,
                "model": self.model,
                "source": self.source,
                "n": self.n,
                "redundancy": max(self.n - 5, 0),
                "status": "failed",
                "error": self.error,
                "line": self.line,
                "units": {"angle": angle_unit},
            }
        )


def record_schema() -> dict[str, Any]:
    """The JSON Schema of an adjust record, shipped in the package."""
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/adjust-record.json").read_text("utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema
