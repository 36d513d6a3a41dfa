"""Choosing N points from candidates: greedy forward selection + exchange.

Algorithm (a Fedorov-type exchange; the result is a *local* optimum, not a
proven global one):

1. forward selection: starting from a tiny ridge (1e-9 I in the scaled
   normal matrix), add the candidate that lowers the objective most, until
   N points are chosen;
2. exchange: for every chosen point i and every unchosen candidate j,
   evaluate the objective after replacing i by j (rank-one down- and update of
   the 5 x 5 cofactor matrix, vectorised over j); make the best improving swap;
   repeat until no swap improves by more than a relative 1e-12.

Points are chosen without replacement: every point is a distinct candidate
(repeated readings of one point do not average out image errors there).

Columns are scaled as in eq. (20), D = diag(1, k/z, b, kb/z, k^2/z), so that
the scaled Q_ii of the angles are the squared coefficients a_kappa^2,
a_phi^2, a_omega^2 on flat terrain.  The centre is fixed at (b/2, 0, mean z)
during the search: Q of the angles and det Q do not depend on the rotation
centre (eq. 2 changes only db_y and db_z, with unit determinant).  The final
layout is re-evaluated about its own diagonalising centre.

Objectives: ``dkappa``, ``dphi`` (default), ``domega``: the std (weight
number) of that element; ``trace``: a_kappa^2 + a_phi^2 + a_omega^2 (the
scaled trace of the angular block, dimensionless); ``det``: log det Q.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.design.layouts import PAPER_COUNTS, Layout, paper_layout, subset
from roorient.design.weights import DesignResult, weight_numbers
from roorient.model import design_matrix
from roorient.result import clean

OBJECTIVES = ("dphi", "dkappa", "domega", "trace", "det")
_INDEX = {"dkappa": 2, "dphi": 3, "domega": 4}
RIDGE = 1e-9


def _objective(q: np.ndarray, name: str) -> np.ndarray:
    """Objective of cofactor matrices q (..., 5, 5) (scaled)."""
    if name in _INDEX:
        i = _INDEX[name]
        return q[..., i, i]
    if name == "trace":
        return q[..., 2, 2] + q[..., 3, 3] + q[..., 4, 4]
    if name == "det":
        sign, logdet = np.linalg.slogdet(q)
        return np.where(sign > 0, logdet, np.inf)
    raise ValueError(f"objective {name!r}; expected one of {', '.join(OBJECTIVES)}")


def _after_add(q: np.ndarray, a: np.ndarray, name: str) -> np.ndarray:
    """Objective after adding each row of a (C, 5) to the system with cofactor q."""
    qa = a @ q  # (C, 5)  (q symmetric)
    den = 1.0 + np.einsum("ci,ci->c", qa, a)
    if name in _INDEX:
        i = _INDEX[name]
        return q[i, i] - qa[:, i] ** 2 / den
    if name == "trace":
        return sum(q[i, i] - qa[:, i] ** 2 / den for i in (2, 3, 4))
    sign, logdet = np.linalg.slogdet(q)
    return logdet - np.log(den)


@dataclass(frozen=True)
class OptimizeResult:
    objective: str
    value: float  # objective of the chosen layout (scaled units, see module docstring)
    chosen: tuple[int, ...]
    candidates: int
    design: DesignResult
    comparisons: tuple[dict[str, Any], ...]
    swaps: int
    algorithm: str = "greedy forward selection + Fedorov-type exchange (local optimum)"

    def to_dict(self, angle_unit: str = "rad") -> dict[str, Any]:
        lay = self.design.layout
        return clean({
            "schema": "roorient/optimize/1",
            "objective": self.objective,
            "value": self.value,
            "algorithm": self.algorithm,
            "candidates": self.candidates,
            "swaps": self.swaps,
            "n": lay.n,
            "chosen": [{"point": p, "x": float(x), "y": float(y), "z": float(z)}
                       for p, x, y, z in zip(lay.points, lay.x, lay.y, lay.z)],
            "design": self.design.to_dict(angle_unit),
            "comparisons": list(self.comparisons),
        })


def objective_of(result: DesignResult, name: str) -> float:
    """The objective of an evaluated layout (same scaling as the search)."""
    c = result.coefficients
    if name in ("dkappa", "dphi", "domega"):
        key = {"dkappa": "a_kappa", "dphi": "a_phi", "domega": "a_omega"}[name]
        return c[key] ** 2
    if name == "trace":
        return c["a_kappa"] ** 2 + c["a_phi"] ** 2 + c["a_omega"] ** 2
    b, k, z = result.reference
    d = np.array([1.0, k / z, b, k * b / z, k * k / z])
    scaled = result.Q * np.outer(d, d)
    sign, logdet = np.linalg.slogdet(scaled)
    return float(logdet) if sign > 0 else math.inf


def optimize(
    candidates: Layout,
    n_points: int,
    objective: str = "dphi",
    *,
    sigma0: float | None = None,
    max_swaps: int = 5_000,
) -> OptimizeResult:
    """Choose ``n_points`` of ``candidates`` minimising ``objective``."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective {objective!r}; expected one of {', '.join(OBJECTIVES)}")
    c = candidates.n
    if n_points < 5:
        raise ValueError(f"N = {n_points}; expected at least 5 points")
    if n_points > c:
        raise ValueError(f"N = {n_points} but only {c} candidates; expected N <= candidates")
    b = candidates.base
    k = float(candidates.params.get("k", np.max(np.abs(candidates.y))))
    z = float(np.mean(candidates.z))
    centre = np.array([b / 2, 0.0, z])
    a = design_matrix(candidates.x, candidates.y, candidates.z, centre)
    a = a / np.array([1.0, k / z, b, k * b / z, k * k / z])
    chosen: list[int] = []
    free = np.ones(c, dtype=bool)
    normal = RIDGE * np.eye(5)
    for _ in range(n_points):
        # forward steps use det (D-optimality) so that the start is regular for
        # every element; the exchange then works on the chosen objective
        q = np.linalg.inv(normal)
        vals = _after_add(q, a, "det")
        vals = np.where(free, vals, np.inf)
        j = int(np.argmin(vals))
        chosen.append(j)
        free[j] = False
        normal = normal + np.outer(a[j], a[j])
    normal = normal - RIDGE * np.eye(5)
    current = float(_objective(np.linalg.inv(normal), objective))
    floor = float(np.linalg.slogdet(normal)[1]) - 15.0
    swaps = 0
    while swaps < max_swaps:
        best = (current, -1, -1)
        for pos, i in enumerate(chosen):
            reduced = normal - np.outer(a[i], a[i])
            try:
                qr = np.linalg.inv(reduced + RIDGE * np.eye(5))
            except np.linalg.LinAlgError:
                continue
            vals = _after_add(qr, a, objective)
            # refuse swaps that make the system (nearly) singular
            logdet_new = np.linalg.slogdet(reduced + RIDGE * np.eye(5))[1] - _after_add(
                qr, a, "det") + np.linalg.slogdet(qr)[1]
            vals = np.where(free & (logdet_new > floor), vals, np.inf)
            j = int(np.argmin(vals))
            if vals[j] < best[0]:
                best = (float(vals[j]), pos, j)
        val, pos, j = best
        if pos < 0 or not val < current - 1e-12 * max(abs(current), 1.0):
            break
        i = chosen[pos]
        trial = normal - np.outer(a[i], a[i]) + np.outer(a[j], a[j])
        exact = float(_objective(np.linalg.inv(trial), objective))
        if not exact < current - 1e-10 * max(abs(current), 1.0):
            break  # the ridge-based prediction did not hold exactly: stop here
        normal = trial
        free[i], free[j] = True, False
        chosen[pos] = j
        current = exact
        swaps += 1
    chosen_sorted = tuple(sorted(chosen))
    lay = subset(candidates, list(chosen_sorted),
                 name=f"optimized N={n_points} ({objective})")
    res = weight_numbers(lay, sigma0=sigma0, reference=(b, k, z))
    comparisons = []
    if n_points in PAPER_COUNTS:
        for case in ("A", "M"):
            pl = paper_layout(n_points, case, b, k, z, unit=candidates.unit)
            pres = weight_numbers(pl, reference=(b, k, z), reliability=False)
            comparisons.append({"layout": pl.name, "objective": objective_of(pres, objective),
                                "coefficients": pres.coefficients,
                                "distinct_points": int(len(set(zip(pl.x, pl.y))))})
    return OptimizeResult(objective, objective_of(res, objective), chosen_sorted, c, res,
                          tuple(comparisons), swaps)
