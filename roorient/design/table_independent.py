"""Table 1i: the weight numbers of the independent elements on the paper's layouts.

The paper prints weight numbers for the dependent elements only (Table 1).  This
table gives, in the same form (rows N = 6 ... 110, cases A and M), the coefficients
of eq. (20) for κ′, φ′, κ″, φ″, ω″ (``roorient.design.weights.COEFFICIENT_FORMS``):

    sqrt(Q_κ′κ′) = a_kappa1 / b       sqrt(Q_φ′φ′) = a_phi1 z / (k b)
    sqrt(Q_κ″κ″) = a_kappa2 / b       sqrt(Q_φ″φ″) = a_phi2 z / (k b)
    sqrt(Q_ω″ω″) = a_omega2 z / k^2

Two witnesses per entry: ``computed`` from eq. (1i) on the layout, and
``from_dependent``: the dependent cofactor about the diagonalising centre carried
through eq. (2) and the first-order relation (2i), Q_i = J^-1 T Q T^T J^-T
(``roorient.elements``).  They agree to rounding (``largest_difference``).

Unlike Table 1 these are not all pure numbers: ω″'s column z + y^2/z holds the
depth itself, so a_kappa1, a_kappa2 depend on k/z (a_phi1, a_phi2 and a_omega2 do
not; a_omega2 is Table 1's a_omega, since dω = ω″ and the angles' cofactors do
not depend on the centre).  The table is for the given b, k, z (default the
paper's 90, 80, 152 mm).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.design.table1 import paper_rows
from roorient.design.weights import COEFFICIENT_FORMS, coefficients_of, weight_numbers
from roorient.elements import INDEPENDENT, base_to_independent
from roorient.record import clean

SCHEMA = "roorient/table1i/1"
#: the coefficients of the independent elements, in the order of the table's columns
COEFFICIENTS = tuple(name for name, _, _ in COEFFICIENT_FORMS["independent"])


@dataclass(frozen=True)
class Table1iRow:
    n: int
    case: str
    computed: dict[str, float]
    from_dependent: dict[str, float]


@dataclass(frozen=True)
class Table1i:
    rows: tuple[Table1iRow, ...]
    reference: tuple[float, float, float]

    @property
    def largest_difference(self) -> float:
        """max |computed - from_dependent| / computed over every entry."""
        return max(abs(r.computed[c] - r.from_dependent[c]) / r.computed[c]
                   for r in self.rows for c in COEFFICIENTS)

    def to_dict(self) -> dict[str, Any]:
        b, k, z = self.reference
        return clean({
            "schema": SCHEMA,
            "element_set": "independent",
            "reference": {"b": b, "k": k, "z": z,
                          "note": "a_kappa1, a_kappa2 depend on k/z; a_phi1, a_phi2 and "
                                  "a_omega2 are pure numbers (a_omega2 = Table 1's a_omega)"},
            "forms": {"a_kappa1": "sqrt(Q) b", "a_phi1": "sqrt(Q) k b / z",
                      "a_kappa2": "sqrt(Q) b", "a_phi2": "sqrt(Q) k b / z",
                      "a_omega2": "sqrt(Q) k^2 / z"},
            "rows": [{"n": r.n, "case": r.case, "computed": r.computed,
                      "from_dependent": r.from_dependent} for r in self.rows],
            "largest_difference": self.largest_difference,
        })


def from_dependent(q_base: np.ndarray, b: float, k: float, z: float) -> dict[str, float]:
    """Eq. (20)'s independent coefficients from a base-centred dependent cofactor matrix,
    through the first-order relation (2i)."""
    ji = base_to_independent(b)
    return coefficients_of(ji @ q_base @ ji.T, (b, k, z), INDEPENDENT)


def table1_independent(b: float = 90.0, k: float = 80.0, z: float = 152.0) -> Table1i:
    """Table 1i: the rows of Table 1 (``table1.paper_rows``) in the independent
    elements, at the reference b, k, z."""
    rows = []
    for n_points, case, lay, ind in paper_rows(b, k, z, INDEPENDENT):
        dep = weight_numbers(lay, reliability=False)
        rows.append(Table1iRow(n_points, case, ind.coefficients,
                               from_dependent(np.asarray(dep.base_Q), *ind.reference)))
    return Table1i(tuple(rows), (b, k, z))
