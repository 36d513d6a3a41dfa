"""Table 1 of the paper, reproduced from the layouts of section 2.

Three witnesses per entry:

* ``computed``: eq. (1) on the point layout (``roorient.design.weights.weight_numbers``),
* ``printed``: the paper's Table 1 (``PRINTED``, transcribed once, here; it is
  only compared, never used as a result),
* ``closed_form``: the special cases (14)-(18) as corrected in
  ``roorient.design.closed_forms``.

An entry is flagged when the printed value differs from the computed one by
more than rounding to two decimals (|computed - printed| > 0.005).

The N -> infinity row is a limit: for case M (d = k, e = b/2) and case A
(d = e = 0) we build layouts with rows = cols = m + 1 per area
(d' = d/m, e' = e/m; n = (m+1)^2, N = 4n + 2(m+1)) for m = 8 ... 128, compute
a_bz sqrt(n), a_kappa sqrt(N), a_phi sqrt(n) from eq. (1), and extrapolate the
sequence to 1/m -> 0 by polynomial (Neville) extrapolation.  For a_omega the
paper's form is c / sqrt(n (1 - g n/N)); since the base-line points (y = 0)
enter sum a5a5 only through N, we evaluate each layout twice, with the
base-line points weighted 1 and 2, which gives the two numbers of
1/a_omega^2 = n / c^2 - g n^2 / (N c^2), and extrapolate c and g.
The closed form of that row is eq. (19) (``closed_forms.asymptotic_forms``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roorient.design.layouts import (
    CASE_M,
    CASE_M_LIMIT,
    PAPER_COUNTS,
    Layout,
    paper_layout,
    section2,
)
from roorient.design.weights import COEFFICIENTS, DesignResult, weight_numbers
from roorient.elements import DEPENDENT, ElementSet
from roorient.result import clean

#: The paper's Table 1 as printed: (N, case) -> (a_bz, a_kappa, a_phi, a_omega).
#: The scan lost the alignment of the N = 6 row: it reads "0.50 0.82 1.00
#: 0.87" (A and M coincide for six points).  The row labelled "10" is N = 110.
PRINTED: dict[tuple[int, str], tuple[float, float, float, float]] = {
    (6, "A"): (0.50, 0.82, 1.00, 0.87),
    (6, "M"): (0.50, 0.82, 1.00, 0.87),
    (12, "A"): (0.35, 0.58, 0.71, 0.61),
    (12, "M"): (0.35, 0.78, 0.95, 0.61),
    (20, "A"): (0.25, 0.44, 0.50, 0.56),
    (20, "M"): (0.32, 0.60, 1.12, 0.54),
    (42, "A"): (0.17, 0.31, 0.33, 0.45),
    (42, "M"): (0.23, 0.45, 0.68, 0.40),
    (110, "A"): (0.10, 0.19, 0.20, 0.33),
    (110, "M"): (0.15, 0.30, 0.46, 0.26),
}
#: The printed N -> infinity row: coefficient and denominator of each entry.
PRINTED_ASYMPTOTIC: dict[str, dict[str, tuple[float, str]]] = {
    "A": {"a_bz": (0.50, "sqrt(N)"), "a_kappa": (2.00, "sqrt(N)"),
          "a_phi": (1.41, "sqrt(n)"), "a_omega": (0.50, "sqrt(n(1-4n/N))")},
    "M": {"a_bz": (0.80, "sqrt(N)"), "a_kappa": (3.46, "sqrt(N)"),
          "a_phi": (3.00, "sqrt(n)"), "a_omega": (1.12, "sqrt(n(1-2.2n/N))")},
}
#: printed omega factors g of sqrt(n (1 - g n/N))
PRINTED_G = {"A": 4.0, "M": 2.2}

ROUNDING = 0.005

#: explanations of the flagged entries (README "Table 1 reproduced")
NOTES: dict[tuple[int | str, str, str], str] = {
    (12, "M", "a_kappa"): "last digit: 1/sqrt(5/3) = 0.7746 rounds to 0.77",
    (20, "A", "a_kappa"): "last digit: 1/sqrt(5) = 0.4472 rounds to 0.45",
    (20, "M", "a_phi"): "misprint: (16) gives 1/sqrt(8 * 5/8 * 5/18) = 0.849; the M column "
                        "falls 0.95, 0.85, 0.68, 0.46",
    (20, "M", "a_omega"): "last digit: 1/sqrt(3.5) = 0.5345 rounds to 0.53",
    (42, "A", "a_omega"): "last digit: 0.5/sqrt(9 (1 - 36/42)) = 0.441 rounds to 0.44",
    (110, "M", "a_omega"): "0.2746 from the layout and from (12); the printed 0.26 is what "
                           "sum a5a5 gives at d = k (0.259), not at d = 3k/4; the printed "
                           "rounded coefficients of (18) give 0.295",
    ("inf", "A", "a_bz"): "denominator: a_bz = 0.5/sqrt(n) (= 1.0/sqrt(N)); the row 110 A "
                          "(0.10 = 0.5/sqrt(25)) agrees with sqrt(n)",
    ("inf", "M", "a_bz"): "a_bz = 0.866/sqrt(n) = 1/sqrt(4/3 n) from (19) with d = k; "
                          "printed 0.80 over sqrt(N)",
    ("inf", "A", "a_phi"): "a_phi = 1/sqrt(n): (19) with d = e = 0 gives sum a4a4 = n k^2 "
                           "b^2 / z^2; the row 110 A (0.20 = 1/sqrt(25)) agrees",
}


@dataclass(frozen=True)
class Table1Row:
    n: int
    case: str
    computed: dict[str, float]
    printed: dict[str, float]
    closed_form: dict[str, float]
    flags: tuple[str, ...]
    params: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return clean({"n": self.n, "case": self.case, "computed": self.computed,
                      "printed": self.printed, "closed_form": self.closed_form,
                      "flags": list(self.flags), "layout": self.params})


@dataclass(frozen=True)
class Table1:
    rows: tuple[Table1Row, ...]
    asymptotic: dict[str, Any]
    reference: tuple[float, float, float]
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def flags(self) -> list[str]:
        out = [f"N={r.n} {r.case} {f}" for r in self.rows for f in r.flags]
        for case, block in self.asymptotic.items():
            out += [f"N->inf {case} {f}" for f in block["flags"]]
        return out

    def to_dict(self) -> dict[str, Any]:
        b, k, z = self.reference
        return clean({
            "schema": "roorient/table1/1",
            "reference": {"b": b, "k": k, "z": z,
                          "note": "the a_i are pure numbers on flat terrain: they do not "
                                  "depend on b, k, z"},
            "rounding": ROUNDING,
            "rows": [r.to_dict() for r in self.rows],
            "asymptotic": self.asymptotic,
        })


def _flag(name: str, printed: float, computed: float, note: str | None) -> str | None:
    if abs(printed - computed) <= ROUNDING + 1e-12:
        return None
    text = f"{name}: printed {printed:.2f}, computed {computed:.4f}"
    return f"{text} ({note})" if note else text


def neville(h: list[float], v: list[float]) -> float:
    """Value at h = 0 of the polynomial through (h_i, v_i)."""
    p = list(v)
    n = len(h)
    for j in range(1, n):
        for i in range(n - j):
            p[i] = (h[i + j] * p[i] - h[i] * p[i + 1]) / (h[i + j] - h[i])
    return p[0]


def limit_coefficients(
    d_over_k: float,
    e_over_b: float,
    b: float,
    k: float,
    z: float,
    ms: tuple[int, ...] = (8, 16, 32, 64, 128),
) -> dict[str, Any]:
    """N -> infinity coefficients from eq. (1) on refining layouts (module docstring)."""
    seq: dict[str, list[float]] = {"a_bz": [], "a_kappa": [], "a_phi": [], "c_omega": [],
                                   "g_omega": []}
    for m in ms:
        lay = section2(b, k, d_over_k * k, e_over_b * b, m + 1, m + 1, z)
        n = (m + 1) ** 2
        big_n = lay.n
        res = weight_numbers(lay, reliability=False)
        c = res.coefficients
        seq["a_bz"].append(c["a_bz"] * math.sqrt(n))
        seq["a_kappa"].append(c["a_kappa"] * math.sqrt(big_n))
        seq["a_phi"].append(c["a_phi"] * math.sqrt(n))
        base_line = lay.y == 0
        inv = []
        n_eff = []
        for w in (1.0, 2.0):
            p = np.where(base_line, w, 1.0)
            r = weight_numbers(lay, p=p, reference=res.reference, reliability=False)
            inv.append(1.0 / r.coefficients["a_omega"] ** 2)
            n_eff.append(float(p.sum()))
        # 1/a^2 = n u - (n^2 / N) v  with u = 1/c^2, v = g/c^2
        mat = np.array([[n, -n * n / n_eff[0]], [n, -n * n / n_eff[1]]])
        u, v = np.linalg.solve(mat, np.array(inv))
        seq["c_omega"].append(1.0 / math.sqrt(u))
        seq["g_omega"].append(v / u)
    h = [1.0 / m for m in ms]
    lim = {key: neville(h, vals) for key, vals in seq.items()}
    return {
        "a_bz": {"coefficient": lim["a_bz"], "denominator": "sqrt(n)"},
        "a_kappa": {"coefficient": lim["a_kappa"], "denominator": "sqrt(N)"},
        "a_phi": {"coefficient": lim["a_phi"], "denominator": "sqrt(n)"},
        "a_omega": {"coefficient": lim["c_omega"], "g": lim["g_omega"],
                    "denominator": f"sqrt(n(1-{lim['g_omega']:.4f}n/N))"},
        "sequence_m": list(ms),
    }


def _convert(coef: float, have: str, want: str) -> float:
    """Coefficient over sqrt(N) <-> over sqrt(n), with N -> 4n."""
    if have == want:
        return coef
    if have == "sqrt(n)" and want == "sqrt(N)":
        return coef * 2.0
    if have == "sqrt(N)" and want == "sqrt(n)":
        return coef / 2.0
    raise ValueError(f"{have} -> {want}")


def asymptotic_block(case: str, b: float, k: float, z: float) -> dict[str, Any]:
    from roorient.design.closed_forms import asymptotic_forms

    if case == "A":
        fd, fe = 0.0, 0.0
    else:
        fd, fe = (float(v) for v in CASE_M_LIMIT)
    comp = limit_coefficients(fd, fe, b, k, z)
    closed = asymptotic_forms(fd, fe)
    printed = PRINTED_ASYMPTOTIC[case]
    flags = []
    for name in COEFFICIENTS:
        pc, pden = printed[name]
        cc = comp[name]["coefficient"]
        if name == "a_omega":
            note = NOTES.get(("inf", case, name))
            f = _flag(name, pc, cc, note)
            if f:
                flags.append(f)
            g = comp[name]["g"]
            if abs(g - PRINTED_G[case]) > 0.05 + 1e-12:
                flags.append(f"a_omega: printed g = {PRINTED_G[case]}, computed {g:.4f}")
            continue
        cden = comp[name]["denominator"]
        in_printed = _convert(cc, cden, pden)
        f = _flag(f"{name} (over {pden})", pc, in_printed, NOTES.get(("inf", case, name)))
        if f:
            flags.append(f)
    return {
        "computed": comp,
        "printed": {k2: {"coefficient": v[0], "denominator": v[1]} for k2, v in printed.items()},
        "closed_form": {k2: {"coefficient": v[0], "denominator": v[1]}
                        for k2, v in closed.items()},
        "flags": flags,
        "layout": {"d": "k" if case == "M" else 0, "e": "b/2" if case == "M" else 0},
    }


def paper_rows(b: float, k: float, z: float, elements: ElementSet = DEPENDENT
               ) -> Iterator[tuple[int, str, Layout, DesignResult]]:
    """The rows of Table 1 and Table 1i: (N, case, layout, weight numbers of
    ``elements``) for N = 6 ... 110 and the cases A and M of section 2, at b, k, z."""
    for n_points in PAPER_COUNTS:
        for case in ("A", "M"):
            lay = paper_layout(n_points, case, b, k, z)
            yield n_points, case, lay, weight_numbers(lay, reliability=False,
                                                      elements=elements.name)


def table1(b: float = 90.0, k: float = 80.0, z: float = 152.0) -> Table1:
    """Reproduce Table 1 (rows N = 6 ... 110, cases A and M, and the limit)."""
    from roorient.design.closed_forms import special

    rows = []
    for n_points, case, lay, res in paper_rows(b, k, z):
        comp = res.coefficients
        pr = lay.params
        closed = special(n_points, b, k, pr["d"], pr["e"], z).coefficients(b, k, z)
        printed = dict(zip(COEFFICIENTS, PRINTED[(n_points, case)]))
        flags = []
        for name in COEFFICIENTS:
            f = _flag(name, printed[name], comp[name], NOTES.get((n_points, case, name)))
            if f:
                flags.append(f)
        fd, fe = CASE_M[n_points] if case == "M" else (0, 0)
        params = {"d": f"{fd} k" if fd else 0, "e": f"{fe} b" if fe else 0,
                  "rows": pr["rows"], "cols": pr["cols"], "n": pr["n"]}
        rows.append(Table1Row(n_points, case, comp, printed, closed, tuple(flags), params))
    asym = {case: asymptotic_block(case, b, k, z) for case in ("A", "M")}
    return Table1(tuple(rows), asym, (b, k, z))
