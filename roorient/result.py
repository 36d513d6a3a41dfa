"""Frozen result objects: a model's adjustment (a view of one member of a solved
stack), a failed model, an element with its std.  ``to_dict()`` gives the JSON
record of ``roorient.record`` as plain Python; rendering as tables or CSV lives in
``roorient.cli``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.adjustment.stacks import SolvedStack
from roorient.elements import ElementSet
from roorient.record import SCHEMA, clean, encode
from roorient.stats import GlobalTest, ObservationStats, split


@dataclass(frozen=True)
class Element:
    """One element of orientation: its value and mean square error (std)."""

    value: float
    std: float | None


def _elements(names: tuple[str, ...], x: np.ndarray, std: np.ndarray | None
              ) -> dict[str, Element]:
    return {
        name: Element(float(x[i]), None if std is None else float(std[i]))
        for i, name in enumerate(names)
    }


def correlation_of(q: np.ndarray) -> np.ndarray:
    d = np.sqrt(np.diag(q))
    with np.errstate(invalid="ignore", divide="ignore"):
        return q / np.outer(d, d)


def max_offdiagonal_correlation(q: np.ndarray) -> float:
    """Largest |q_ij| / sqrt(q_ii q_jj), i != j (0 for a diagonal matrix)."""
    c = np.abs(correlation_of(q))
    np.fill_diagonal(c, 0.0)
    return float(np.nanmax(c))


@dataclass(frozen=True, eq=False)
class AdjustmentResult:
    """The adjustment of one model: a view of member ``index`` of a solved stack.

    Angles in radians, lengths in the input unit.  ``x``/``Q`` are the elements
    (db_y, db_z, dkappa, dphi, domega) about the rotation ``centre`` and their
    cofactor matrix (A^T P A)^-1; ``base_x`` / ``base_Q`` are the base-centred
    elements of the general eq. (2).  ``std`` uses ``sigma0`` (a priori when
    given, else m0); it is None when neither exists (N = 5 without --sigma0).
    """

    stack: SolvedStack
    index: int
    status: str = "ok"

    @property
    def model(self) -> str:
        return self.stack.prepared.names[self.index]

    @property
    def source(self) -> str | None:
        return self.stack.prepared.sources[self.index]

    @property
    def n(self) -> int:
        return self.stack.n

    @property
    def redundancy(self) -> int:
        return self.stack.redundancy

    @property
    def base(self) -> float:
        return float(self.stack.prepared.base[self.index])

    @property
    def centre(self) -> tuple[float, float, float]:
        c = self.stack.centre[self.index]
        return (float(c[0]), float(c[1]), float(c[2]))

    @property
    def centre_mode(self) -> str:
        return self.stack.centre_mode

    @property
    def x(self) -> np.ndarray:
        return self.stack.x[self.index]

    @property
    def Q(self) -> np.ndarray:
        return self.stack.Q[self.index]

    @property
    def base_x(self) -> np.ndarray:
        return self.stack.base_x[self.index]

    @property
    def base_Q(self) -> np.ndarray:
        return self.stack.base_Q[self.index]

    @property
    def m0(self) -> float | None:
        return _finite(self.stack.m0[self.index])

    @property
    def sigma0(self) -> float | None:
        return _finite(self.stack.sigma0[self.index])

    @property
    def sigma0_source(self) -> str | None:
        return self.stack.sigma0_source

    @property
    def points(self) -> tuple[str, ...]:
        return self.stack.prepared.point_ids(self.index)

    @property
    def lines(self) -> tuple[int, ...]:
        return self.stack.prepared.line_numbers(self.index)

    @property
    def coordinates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x, y, z of the observations (z of flat terrain filled in from the height)."""
        p = self.stack.prepared
        return p.x[self.index], p.y[self.index], p.z[self.index]

    @property
    def py(self) -> np.ndarray:
        return self.stack.prepared.py[self.index]

    @property
    def v(self) -> np.ndarray:
        return self.stack.v[self.index]

    @property
    def weights(self) -> np.ndarray:
        return self.stack.prepared.p[self.index]

    @property
    def weighting(self) -> str:
        return self.stack.prepared.weightings[self.index]

    @property
    def condition(self) -> float:
        return float(self.stack.condition[self.index])

    @property
    def length_unit(self) -> str:
        return self.stack.prepared.units[self.index]

    @property
    def warnings(self) -> tuple[str, ...]:
        """The stack's warnings and this model's plausibility checks
        (``roorient.adjustment.checks``)."""
        from roorient.adjustment.checks import model_warnings

        return model_warnings(self.stack.take([self.index]))[0]

    @property
    def extra(self) -> dict[str, Any]:
        """Snooping / IRLS logs (empty for an ordinary adjustment)."""
        extras = self.stack.extras
        got = None if extras is None else extras[self.index]
        return got if got is not None else {}

    @property
    def obs_stats(self) -> ObservationStats:
        """Per-observation tests and reliability."""
        return split(self.stack.stats, self.index, self.stack.levels, self.redundancy)[0]

    @property
    def global_test(self) -> GlobalTest | None:
        """None: f = 0 or no a priori sigma0."""
        return split(self.stack.stats, self.index, self.stack.levels, self.redundancy)[1]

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
    def element_set(self) -> ElementSet:
        """The elements solved for (``roorient.elements``: dependent or independent)."""
        return self.stack.elements

    @property
    def elements(self) -> dict[str, Element]:
        return _elements(self.element_set.names, self.x, self.std)

    @property
    def base_elements(self) -> dict[str, Element]:
        return _elements(self.element_set.names, self.base_x, self.base_std)

    @property
    def corrections(self) -> np.ndarray:
        """The values to set on the projectors to clear the parallax: minus the
        base-centred elements (db_y, db_z, dkappa, dphi, domega on the right; the
        independent set's dkappa1, dphi1 on the left and dkappa2, dphi2, domega2 on
        the right; radians)."""
        out: np.ndarray = -self.base_x + 0.0  # + 0.0: no -0.0
        return out

    @property
    def verdict(self) -> dict[str, Any]:
        """{status, point, text} (``roorient.verdict``)."""
        from roorient.verdict import verdicts

        return verdicts(self.stack.take([self.index]))[0]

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

    def to_json(self, angle_unit: str = "rad", residuals: bool = True,
                effects: bool = False) -> str:
        """The JSON record (``roorient.record``), as text; ``effects`` adds each
        residual's MDB effects on the elements."""
        return encode(self.stack.take([self.index]), angle_unit, residuals, effects)[0]

    def to_dict(self, angle_unit: str = "rad", residuals: bool = True,
                effects: bool = False) -> dict[str, Any]:
        """The JSON record (see docs/records.md) as plain Python."""
        import json

        out: dict[str, Any] = json.loads(self.to_json(angle_unit, residuals, effects))
        return out


def _finite(value: float) -> float | None:
    f = float(value)
    return f if math.isfinite(f) else None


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
