"""Planning a layout: weight numbers before anyone measures (paper, sections 1-2).

Every number here comes from the one implementation of eq. (1):
``roorient.model.design_matrix`` about ``diagonal_centre`` (or eq. (1i) of the
independent elements, ``roorient.elements``), the weighted
normal matrix A^T P A, Q = its inverse (the adjust pipeline's solve,
``roorient.adjustment.pipeline``, with zero observations, column-scaled), and
``to_base_matrix`` (general eq. 2) for the base-centred elements.  The closed
forms of the paper are a separate
witness in ``roorient.design.closed_forms``.

Eq. (20) defines dimensionless coefficients

    sqrt(Q_bzbz) = a_bz z / k      sqrt(Q_kk) = a_kappa / b
    sqrt(Q_pp)   = a_phi z / (k b) sqrt(Q_ww) = a_omega z / k^2

On flat terrain they are pure numbers for *any* layout whose points sit at
fixed fractions x/b, y/k: with x = b xi, y = k eta the columns of A are
1, -(k/z) eta, b (xi - xi_d), (k b / z) eta (xi - xi_d) and
(k^2 / z)(eta^2 - mean eta^2), so A = A' D with D = diag(1, k/z, b, kb/z,
k^2/z) and sqrt(Q_ii) = sqrt(Q'_ii) / D_ii.  Terrain relief (z varying from
point to point) breaks this: then a_i depend on b, k and z, and we evaluate
them with the layout's own b, k = max |y| and z = mean z (reported as
``reference``).  For the paper's layouts we use b = 90, k = 80, z = 152 (mm,
wide-angle model at image scale); the tests check the a_i do not move with
b, k, z.

Units: lengths in the layout's unit, angles in radians; Q_ii of db_y, db_z in
length^2, of the angles in rad^2 (unit weight p = 1 per point unless weights
are given).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.adjustment.pipeline import solve_prepared
from roorient.adjustment.stacks import PreparedStack
from roorient.design.layouts import Layout
from roorient.elements import DEPENDENT, ElementSet, element_set
from roorient.record import clean
from roorient.result import max_offdiagonal_correlation

SCHEMA = "roorient/design/1"
COEFFICIENTS = ("a_bz", "a_kappa", "a_phi", "a_omega")


def _over_k_z(b: float, k: float, z: float) -> float:
    return k / z


def _times_b(b: float, k: float, z: float) -> float:
    return b


def _k_b_over_z(b: float, k: float, z: float) -> float:
    return k * b / z


def _k2_over_z(b: float, k: float, z: float) -> float:
    return k * k / z


#: eq. (20)'s coefficients per element set: (name, element, the factor s of
#: a = sqrt(Q) * s).  The independent ones take the normalisation of the dependent
#: element of the same kind: a_kappa1 = sqrt(Q) b, a_phi1 = sqrt(Q) k b / z,
#: a_omega2 = sqrt(Q) k^2 / z (docs/design.md, "independent elements")
COEFFICIENT_FORMS: dict[str, tuple[tuple[str, str, Any], ...]] = {
    "dependent": (("a_bz", "db_z", _over_k_z), ("a_kappa", "dkappa", _times_b),
                  ("a_phi", "dphi", _k_b_over_z), ("a_omega", "domega", _k2_over_z)),
    "independent": (("a_kappa1", "dkappa1", _times_b), ("a_phi1", "dphi1", _k_b_over_z),
                    ("a_kappa2", "dkappa2", _times_b), ("a_phi2", "dphi2", _k_b_over_z),
                    ("a_omega2", "domega2", _k2_over_z)),
}


def coefficients_of(q: np.ndarray, reference: tuple[float, float, float],
                    elements: ElementSet = DEPENDENT) -> dict[str, float]:
    """Eq. (20)'s coefficients a = sqrt(Q_ii) s(b, k, z) of a cofactor matrix ``q`` of
    ``elements`` (``COEFFICIENT_FORMS``), at the reference (b, k, z)."""
    b, k, z = reference
    index = {name: i for i, name in enumerate(elements.names)}
    return {name: math.sqrt(float(q[index[element], index[element]])) * factor(b, k, z)
            for name, element, factor in COEFFICIENT_FORMS[elements.name]}


@dataclass(frozen=True)
class DesignResult:
    """Weight numbers of one layout (no observations needed)."""

    layout: Layout
    centre: tuple[float, float, float]
    normal: np.ndarray  # A^T P A about the centre
    Q: np.ndarray  # its inverse: centred elements
    base_Q: np.ndarray  # base-centred elements, T Q T^T
    reference: tuple[float, float, float]  # (b, k, z) used for eq. (20)
    sigma0: float | None = None
    closed_centre: float | None = None  # z_d of eq. (11), symmetric layouts only
    singular: bool = False
    condition: float = math.nan
    r: np.ndarray | None = None  # redundancy numbers (roorient.stats)
    mdb: np.ndarray | None = None  # MDB per point with sigma0 (roorient.stats)
    locatable: bool | None = None  # could a blunder at any point be located
    elements: ElementSet = DEPENDENT  # the element set of Q (roorient.elements)

    @property
    def redundancy(self) -> int:
        return max(self.layout.n - 5, 0)

    @property
    def n(self) -> int:
        return self.layout.n

    @property
    def q(self) -> dict[str, float]:
        return {name: float(self.Q[i, i]) for i, name in enumerate(self.elements.names)}

    @property
    def base_q(self) -> dict[str, float]:
        return {name: float(self.base_Q[i, i]) for i, name in enumerate(self.elements.names)}

    @property
    def coefficients(self) -> dict[str, float]:
        """Eq. (20)'s coefficients of the element set (``COEFFICIENT_FORMS``)."""
        return coefficients_of(self.Q, self.reference, self.elements)

    @property
    def normal_max_correlation(self) -> float:
        """Largest |N_ij| / sqrt(N_ii N_jj), i != j: 0 when A^T P A is diagonal."""
        return max_offdiagonal_correlation(self.normal)

    @property
    def max_correlation(self) -> float:
        """Largest |off-diagonal| correlation of Q (centred elements)."""
        return max_offdiagonal_correlation(self.Q)

    def std(self, base: bool = False) -> dict[str, float] | None:
        if self.sigma0 is None:
            return None
        q = self.base_q if base else self.q
        return {k: math.sqrt(v) * self.sigma0 for k, v in q.items()}

    def to_dict(self, angle_unit: str = "rad") -> dict[str, Any]:
        from roorient.units import angle_factor

        angles = self.elements.angles

        f = angle_factor(angle_unit)
        lay = self.layout

        def std_block(base: bool) -> dict[str, float] | None:
            s = self.std(base)
            if s is None:
                return None
            return {k: v * (f if k in angles else 1.0) for k, v in s.items()}

        x_d, y_d, z_d = self.centre
        rec: dict[str, Any] = {
            "schema": SCHEMA,
            "layout": lay.name,
            "source": lay.source,
            "n": self.n,
            "base": lay.base,
            "params": {k: v for k, v in lay.params.items()},
            "units": {"length": lay.unit, "angle": angle_unit,
                      "Q": ("length^2 for db_y, db_z; rad^2 for the angles (unit weight)"
                            if self.elements.name == "dependent"
                            else "rad^2 (unit weight)")},
            "element_set": self.elements.name,
            "centre": {"x_d": x_d, "y_d": y_d, "z_d": z_d, "z_d_eq11": self.closed_centre},
            "singular": self.singular,
            "condition": self.condition,
            "normal_max_correlation": self.normal_max_correlation,
            "max_correlation": self.max_correlation,
            "Q": self.q,
            "base_Q": self.base_q,
            "reference": dict(zip(("b", "k", "z"), self.reference)),
            "coefficients": self.coefficients,
            "sigma0": self.sigma0,
            "std": std_block(False),
            "base_std": std_block(True),
            "redundancy": self.redundancy,
            "locatable": self.locatable,
            "points": [
                {"point": pid, "x": float(lay.x[i]), "y": float(lay.y[i]),
                 "z": float(lay.z[i]),
                 "r": None if self.r is None else float(self.r[i]),
                 "mdb": None if self.mdb is None else float(self.mdb[i])}
                for i, pid in enumerate(lay.points)],
        }
        return clean(rec)


def weight_numbers(
    layout: Layout,
    *,
    p: np.ndarray | None = None,
    sigma0: float | None = None,
    reference: tuple[float, float, float] | None = None,
    reliability: bool = True,
    elements: str = "dependent",
) -> DesignResult:
    """Weight numbers of ``layout`` about its diagonalising centre (eq. 1, 8, 13), or
    of the independent elements about the projection centres (``elements``, eq. 1i).

    ``p`` are observation weights (default 1).  ``reference`` = (b, k, z) for
    eq. (20); default (base, max |y|, mean z).  ``reliability=False`` skips the
    test of whether a blunder could be located (``locatable`` is None): it costs
    N stacked adjustments, and Table 1, the sweep and the optimiser's internal
    layouts (up to 16 641 points) report only weight numbers.
    """
    x, y, z = layout.x, layout.y, layout.z
    w = np.ones(layout.n) if p is None else np.asarray(p, dtype=float)
    # the adjust pipeline's solve on the layout as a stack of one, with no parallaxes
    prep = PreparedStack(
        names=(layout.name,), sources=(layout.source,), units=(layout.unit,),
        weightings=("unit" if p is None else "weight",), x=np.asarray(x, float)[None],
        y=np.asarray(y, float)[None], z=np.asarray(z, float)[None],
        py=np.zeros((1, layout.n)), p=w[None].copy(), base=np.array([float(layout.base)]),
        points=np.array(list(layout.points) + [None], dtype=object)[None, :-1],
        lines=np.full((1, layout.n), -1, dtype=np.int64),
    )
    es = element_set(elements)
    solved, failures = solve_prepared(prep, AdjustOptions(sigma0=sigma0, elements=es.name))
    centre = solved.centre[0]
    a = es.design(x, y, z, centre, float(layout.base))
    normal = np.einsum("n,ni,nj->ij", w, a, a)
    q = solved.Q[0].copy()
    base_q = solved.base_Q[0].copy()
    if reference is None:
        k_ref = float(np.max(np.abs(y))) if layout.n else math.nan
        if "k" in layout.params:
            k_ref = float(layout.params["k"])
        reference = (layout.base, k_ref, float(np.mean(z)))
    closed = None
    pr = layout.params
    if pr.get("kind") == "section2" and p is None and es.centred:
        from roorient.design.closed_forms import general

        closed = general(pr["b"], pr["k"], pr["d"], pr["e"], pr["d_prime"], pr["e_prime"],
                         pr["z"], pr["rows"], pr["cols"]).z_d
    r = solved.stats.r[0].copy()
    mdb = solved.stats.mdb[0].copy() if sigma0 is not None else None
    locatable = (_locatable(a, w, q, sigma0) if reliability and failures[0] is None
                 else None)
    for arr in (normal, q, base_q, r) + (() if mdb is None else (mdb,)):
        arr.setflags(write=False)
    return DesignResult(
        layout=layout,
        centre=(float(centre[0]), float(centre[1]), float(centre[2])),
        normal=normal,
        Q=q,
        base_Q=base_q,
        reference=(float(reference[0]), float(reference[1]), float(reference[2])),
        sigma0=sigma0,
        closed_centre=closed,
        singular=failures[0] is not None,
        condition=float(solved.condition[0]),
        r=r, mdb=mdb, locatable=locatable, elements=es,
    )


def _locatable(a: np.ndarray, w: np.ndarray, q: np.ndarray, sigma0: float | None) -> bool:
    """Could a blunder at any one point be located?  ``roorient.stats`` on a stack of N
    members, member i with a unit residual at point i only (so point i has the
    largest test value): it is located unless another residual is perfectly
    correlated with it (``locatable``).  f = 0: nothing is tested, False."""
    from roorient.stats import stack_stats

    n = a.shape[0]
    if n <= 5:
        return False
    step = max(1, min(256, 200_000 // n))  # members lo..hi: about 50 MB at a time
    for lo in range(0, n, step):
        rows = np.arange(lo, min(lo + step, n))
        m = len(rows)
        v = np.zeros((m, n))
        v[np.arange(m), rows] = 1.0
        ss = stack_stats(np.broadcast_to(a, (m, n, 5)), np.broadcast_to(w, (m, n)), v,
                         np.broadcast_to(q, (m, 5, 5)), w[rows].copy(), n - 5,
                         sigma0_prior=1.0 if sigma0 is None else sigma0)
        controlled = ~ss.uncontrolled[np.arange(m), rows]
        if not np.all(ss.locatable[controlled]):
            return False
    return True


# ------------------------------------------------------------------ Figure 2


@dataclass(frozen=True)
class SweepStep:
    t: float
    d: float
    e: float
    coefficients: dict[str, float]
    q: dict[str, float]


@dataclass(frozen=True)
class SweepResult:
    """Weight numbers of the 20-point layout as its areas grow from case A to M."""

    n: int
    b: float
    k: float
    z: float
    steps: tuple[SweepStep, ...]
    extremes: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return clean({
            "schema": "roorient/sweep/1",
            "n": self.n,
            "b": self.b,
            "k": self.k,
            "z": self.z,
            "parametrisation": "d = t * d_M, e = t * e_M (d_M = k/2, e_M = b/3), "
                               "d' = d, e' = e; t = 0 is case A, t = 1 case M",
            "steps": [
                {"t": s.t, "d": s.d, "e": s.e, **s.coefficients,
                 "Q": {k: s.q[k] for k in ("db_z", "dkappa", "dphi", "domega")}}
                for s in self.steps
            ],
            "extremes": self.extremes,
        })


def _classify(t: np.ndarray, v: np.ndarray) -> str:
    """'decreasing', 'increasing', or 'interior minimum/maximum at t=...'."""
    dv = np.diff(v)
    scale = max(float(np.max(np.abs(v))), 1e-300)
    tol = 1e-12 * scale
    if np.all(dv <= tol):
        return "decreasing" if np.any(dv < -tol) else "constant"
    if np.all(dv >= -tol):
        return "increasing"
    i_min, i_max = int(np.argmin(v)), int(np.argmax(v))
    kind, i = ("minimum", i_min) if 0 < i_min < len(v) - 1 else ("maximum", i_max)
    if not 0 < i < len(v) - 1:
        return "not monotone"
    # parabola through the three samples around the extreme
    t0, t1, t2 = t[i - 1], t[i], t[i + 1]
    v0, v1, v2 = v[i - 1], v[i], v[i + 1]
    den = (t0 - t1) * (t0 - t2) * (t1 - t2)
    a = (t2 * (v1 - v0) + t1 * (v0 - v2) + t0 * (v2 - v1)) / den
    bq = (t2 * t2 * (v0 - v1) + t1 * t1 * (v2 - v0) + t0 * t0 * (v1 - v2)) / den
    tx = -bq / (2 * a) if a != 0 else t1
    return f"interior {kind} at t={tx:.3f}"


def sweep(
    steps: int = 11,
    *,
    b: float = 90.0,
    k: float = 80.0,
    z: float = 152.0,
    n_points: int = 20,
    resolution: int = 401,
) -> SweepResult:
    """Figure 2: N = 20, d = t k/2, e = t b/3 (d' = d, e' = e), t from 0 (A) to 1 (M).

    ``steps`` equally spaced t are reported; the kind of extreme of each
    coefficient is decided on a finer grid of ``resolution`` values of t.
    """
    from roorient.design.layouts import CASE_M, PAPER_COUNTS, section2

    rows, cols = PAPER_COUNTS[n_points]
    fd, fe = (float(v) for v in CASE_M[n_points])

    def at(t: float) -> SweepStep:
        d, e = t * fd * k, t * fe * b
        res = weight_numbers(section2(b, k, d, e, rows, cols, z), reliability=False)
        return SweepStep(float(t), d, e, res.coefficients, res.q)

    if steps < 2:
        raise ValueError(f"steps={steps}; expected at least 2")
    out = tuple(at(t) for t in np.linspace(0.0, 1.0, steps))
    fine_t = np.linspace(0.0, 1.0, resolution)
    fine = [at(t) for t in fine_t]
    extremes = {}
    for name in COEFFICIENTS:
        extremes[name] = _classify(fine_t, np.array([s.coefficients[name] for s in fine]))
    return SweepResult(n_points, b, k, z, out, extremes)
