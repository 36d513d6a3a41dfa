"""Adjustment statistics for a stack of models: global test, blunder tests, reliability.

Every function works on a stack (leading axis M = model, as
``roorient.solve.StackSolution``), with no Python loop over the models.

Notation (v = A x - l, P = diag(p), Q = (A^T P A)^-1, f = N - 5):

- cofactor of the residuals  Q_vv = P^-1 - A Q A^T; only its diagonal is
  formed: q_vv,i = 1/p_i - a_i Q a_i^T.
- redundancy number  r_i = q_vv,i p_i = 1 - p_i a_i Q a_i^T, 0 <= r_i <= 1,
  sum r_i = f.
- test value  Baarda's w_i = v_i / (sigma0 sqrt(q_vv,i)) when sigma0 is a
  priori (``--sigma0``), normal under H0, two-sided against N(0,1) at alpha0;
  otherwise Pope's tau_i = v_i / (m0 sqrt(q_vv,i)), tested against the tau
  distribution with f degrees of freedom at alpha0 (f >= 2; for f = 1,
  |tau_i| = 1 for every observation and nothing can be tested).
- externally studentized t_i = v_i / (s_(i) sqrt(q_vv,i)), with the m0 of the
  refit without i,  s_(i)^2 = (v^T P v - p_i v_i^2 / r_i) / (f - 1)  (f >= 2);
  t_i ~ t_{f-1} under H0.
- estimated blunder  nabla_i = -v_i / r_i  (an error +nabla in l_i gives
  v_i = -r_i nabla in expectation; equal to the residual of observation i
  against the refit without it, with the opposite sign).
- minimal detectable bias  MDB_i = delta0 sigma_i / sqrt(r_i),
  sigma_i = sigma0 / sqrt(p_i), delta0 = z(1 - alpha0/2) + z(beta)
  (alpha0 = 0.001, beta = 0.80 -> delta0 = 4.13).  sigma0 is the a priori
  value when given, else m0.
- effect of an MDB-sized blunder on the elements  nabla x = Q a_i^T p_i MDB_i
  (the change of the solution when l_i is off by +MDB_i), for the centred
  elements and, through eq. (2), for the base-centred ones.
- global test  T = v^T P v / sigma0^2 ~ chi^2(f), two-sided at alpha: passed
  when chi^2_{alpha/2}(f) <= T <= chi^2_{1-alpha/2}(f); p-value
  2 min(F(T), 1 - F(T)); the acceptance interval for m0/sigma0 is
  sqrt(chi^2_{alpha/2}/f) .. sqrt(chi^2_{1-alpha/2}/f).  Needs an a priori
  sigma0 and f >= 1.

Markers (per observation): ``outlier`` (|test| over the critical value),
``largest`` (the largest |test| of the model), ``weak`` (r < WEAK_R: a blunder
there is at least 1/sqrt(0.1) = 3.2 times larger than its sigma_i*delta0
before it can be found), ``uncontrolled`` (r < UNCONTROLLED_R: the
observation is not checked at all; no test value).

Locating a blunder: when another observation's residual is perfectly
correlated with the largest one's (|rho| > 1 - 1e-9, e.g. always when f = 1),
their test values are equal whatever the data, so a blunder can be detected
but not located.  ``locatable`` says so per model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.distributions import chi2_ppf, gammainc_pq, norm_ppf, tau_ppf

#: redundancy numbers below this mark an observation as weakly controlled
WEAK_R = 0.1
#: redundancy numbers below this mark an observation as uncontrolled
UNCONTROLLED_R = 1e-6
#: |correlation| of two residuals above this makes them indistinguishable
TIE_RHO = 1.0 - 1e-9

ALPHA = 0.05
ALPHA0 = 0.001
BETA = 0.80


@dataclass(frozen=True)
class Levels:
    """Significance levels of the tests and the power of the reliability measures."""

    alpha: float = ALPHA  # global test
    alpha0: float = ALPHA0  # single-observation tests (two-sided)
    beta: float = BETA  # power for the MDB

    @property
    def delta0(self) -> float:
        """Non-centrality of the MDB: z(1 - alpha0/2) + z(beta)."""
        return norm_ppf(1.0 - self.alpha0 / 2.0) + norm_ppf(self.beta)

    @property
    def critical_w(self) -> float:
        """Critical value of |w| (two-sided normal at alpha0)."""
        return norm_ppf(1.0 - self.alpha0 / 2.0)

    def critical_tau(self, f: int) -> float:
        """Critical value of |tau| with f degrees of freedom (NaN when f < 2)."""
        return tau_ppf(1.0 - self.alpha0 / 2.0, float(f)) if f >= 2 else float("nan")


@dataclass(frozen=True)
class StackStats:
    """Per-observation and per-model statistics of a stack; axis 0 is the model."""

    r: np.ndarray  # (M, N) redundancy numbers
    qvv: np.ndarray  # (M, N) diagonal of Q_vv
    w: np.ndarray  # (M, N) Baarda's w or Pope's tau (NaN when untestable)
    test: str  # "baarda_w" | "pope_tau"
    critical: np.ndarray  # (M,) critical value of |w| / |tau|
    t: np.ndarray  # (M, N) externally studentized residual (NaN when f < 2)
    blunder: np.ndarray  # (M, N) estimated blunder -v/r
    mdb: np.ndarray  # (M, N) minimal detectable bias
    external: np.ndarray  # (M, N) Baarda's external reliability delta0 sqrt((1 - r) / r)
    aq: np.ndarray  # (M, N, 5) row i is a_i Q: what the MDB effects are made of
    p: np.ndarray  # (M, N) weights
    base_t: np.ndarray | None  # (M, 5, 5) the eq. (2) transformation, or None
    outlier: np.ndarray  # (M, N) bool
    weak: np.ndarray  # (M, N) bool
    uncontrolled: np.ndarray  # (M, N) bool
    largest: np.ndarray  # (M,) index of the largest |test| (-1 when none)
    locatable: np.ndarray  # (M,) bool
    ties: np.ndarray  # (M, N) bool: residual perfectly correlated with the largest (and the
    # largest itself when it is so: a blunder cannot be located, ``locatable`` False)
    sigma0: np.ndarray  # (M,) sigma0 used (a priori or m0; NaN when neither)
    # global test (NaN where not applicable)
    statistic: np.ndarray
    p_value: np.ndarray
    chi2_lower: np.ndarray
    chi2_upper: np.ndarray
    passed: np.ndarray

    # The MDB effects are computed when asked for (the verbose report, records with
    # --effects): lean and plain full records never pay for the two (M, N, 5) arrays.
    def effects(self, i: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The effect of an MDB-sized blunder at each observation on the centred
        elements, Q a_j^T p_j MDB_j, and on the base-centred ones (eq. (2)); NaN where
        uncontrolled (and the base-centred ones without eq. (2)).  (N, 5) each for model
        ``i``, (M, N, 5) for every model when ``i`` is None."""
        sel = slice(None) if i is None else i
        with np.errstate(all="ignore"):
            eff = self.aq[sel] * (self.p[sel] * self.mdb[sel])[..., None]
            eff[self.uncontrolled[sel]] = np.nan
            if self.base_t is None:
                return eff, np.full_like(eff, np.nan)
            return eff, eff @ np.swapaxes(self.base_t[sel], -1, -2)

    @property
    def effect(self) -> np.ndarray:
        """(M, N, 5) MDB effects on the centred elements (``effects``)."""
        return self.effects()[0]

    @property
    def base_effect(self) -> np.ndarray:
        """(M, N, 5) MDB effects on the base-centred elements (``effects``)."""
        return self.effects()[1]


def _per_dof(f: np.ndarray, func: Callable[[float], float]) -> np.ndarray:
    """func(f) for an array of degrees of freedom, evaluated once per distinct value."""
    uniq, inv = np.unique(f, return_inverse=True)
    return np.array([func(float(k)) for k in uniq], dtype=float)[inv.reshape(f.shape)]


def stack_stats(
    a: np.ndarray,
    p: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    vtpv: np.ndarray,
    f: np.ndarray | int,
    base_t: np.ndarray | None = None,
    sigma0_prior: float | None = None,
    levels: Levels | None = None,
    hat: np.ndarray | None = None,
) -> StackStats:
    """All statistics of M adjusted models at once.  See the module docstring.

    ``a`` (M, N, 5), ``p``/``v`` (M, N), ``q`` (M, 5, 5), ``vtpv`` (M,),
    ``f`` redundancy (scalar or (M,)), ``base_t`` (M, 5, 5) the eq. (2)
    transformation to the base-centred elements.  ``hat`` (M, N), when given, is the
    diagonal of A Q A^T formed elsewhere (the bundle's blocks of Q); ``a`` and ``q`` are
    then zeros of one column, so no ties and no MDB effects are found.
    """
    lv = levels or Levels()
    m, n, _ = a.shape
    f_arr = np.broadcast_to(np.asarray(f, dtype=float), (m,)).copy()
    with np.errstate(all="ignore"):
        aq = a @ q  # (M, N, 5): row i is a_i Q (= (Q a_i^T)^T, Q symmetric)
        aqa = np.sum(aq * a, axis=-1) if hat is None else np.asarray(hat, dtype=float)
        r = np.clip(1.0 - p * aqa, 0.0, 1.0)
        qvv = r / p
        sqvv = np.sqrt(qvv)
        uncontrolled = r < UNCONTROLLED_R
        weak = r < WEAK_R
        m0 = np.where(f_arr > 0, np.sqrt(vtpv / np.where(f_arr > 0, f_arr, 1.0)), np.nan)
        if sigma0_prior is not None:
            s0 = np.full(m, float(sigma0_prior))
            test = "baarda_w"
            w = v / (s0[:, None] * sqvv)
            critical = np.full(m, lv.critical_w)
        else:
            s0 = m0
            test = "pope_tau"
            w = v / (m0[:, None] * sqvv)
            critical = _per_dof(f_arr, lambda k: lv.critical_tau(int(k)))
        # untestable: f = 0; or Pope's tau with f = 1, where |tau| = 1 whatever the data
        untestable = f_arr < (2 if test == "pope_tau" else 1)
        w = np.where(uncontrolled | untestable[:, None], np.nan, w)
        # t: m0 of the refit without observation i
        s2 = (vtpv[:, None] - p * v * v / r) / (f_arr[:, None] - 1.0)
        t = np.where((f_arr[:, None] >= 2) & ~uncontrolled & (s2 > 0),
                     v / (np.sqrt(s2) * sqvv), np.nan)
        blunder = np.where(uncontrolled, np.nan, -v / r)
        external = np.where(uncontrolled, np.nan, lv.delta0 * np.sqrt((1.0 - r) / r))
        mdb = np.where(uncontrolled, np.inf,
                       lv.delta0 * s0[:, None] / np.sqrt(p) / np.sqrt(r))
        outlier = np.abs(w) > critical[:, None]
        aw = np.where(np.isfinite(w), np.abs(w), -1.0)
        largest = np.where(np.any(np.isfinite(w), axis=1), np.argmax(aw, axis=1), -1)
        # correlation of every residual with the largest one's
        k = np.maximum(largest, 0)
        aqk = aq[np.arange(m), k]  # (M, 5): a_k Q
        qvv_kj = -(a @ aqk[..., None])[..., 0]
        qvv_kj[np.arange(m), k] = qvv[np.arange(m), k]
        rho = qvv_kj / (sqvv * sqvv[np.arange(m), k][:, None])
        ties = (np.abs(rho) > TIE_RHO) & ~uncontrolled & (largest[:, None] >= 0)
        ties[np.arange(m), k] = False
        locatable = (largest >= 0) & ~ties.any(axis=1)
        # the largest is as indistinguishable as those tied with it: marking only the
        # others would single it out (with f = 1, the point the tests cannot tell)
        ties[np.arange(m), k] = (largest >= 0) & ~locatable
        # global test (needs an a priori sigma0 and f >= 1)
        stat = pval = lo = hi = np.full(m, np.nan)
        passed = np.zeros(m, bool)
        if sigma0_prior is not None:
            gt_ok = f_arr >= 1
            fsafe = np.where(gt_ok, f_arr, 1.0)
            stat = np.where(gt_ok, vtpv / s0**2, np.nan)
            lo = _per_dof(fsafe, lambda k: chi2_ppf(lv.alpha / 2.0, k))
            hi = _per_dof(fsafe, lambda k: chi2_ppf(1.0 - lv.alpha / 2.0, k))
            cdf, sf = gammainc_pq(fsafe / 2.0, np.where(gt_ok, stat, 0.0) / 2.0)  # F, 1 - F
            pval = np.where(gt_ok, np.minimum(1.0, 2.0 * np.minimum(cdf, sf)), np.nan)
            passed = gt_ok & (stat >= lo) & (stat <= hi)
            lo = np.where(gt_ok, lo, np.nan)
            hi = np.where(gt_ok, hi, np.nan)
    return StackStats(
        r=r, qvv=qvv, w=w, test=test, critical=critical, t=t, blunder=blunder, mdb=mdb,
        external=external,
        aq=aq, p=np.asarray(p, dtype=float), base_t=base_t, outlier=outlier, weak=weak,
        uncontrolled=uncontrolled, largest=largest, locatable=locatable, ties=ties,
        sigma0=s0, statistic=stat, p_value=pval, chi2_lower=lo, chi2_upper=hi,
        passed=passed,
    )


@dataclass(frozen=True)
class GlobalTest:
    """T = v^T P v / sigma0^2 against chi^2(f), two-sided at alpha."""

    statistic: float
    dof: int
    alpha: float
    p_value: float
    passed: bool
    chi2_lower: float
    chi2_upper: float

    @property
    def ratio_interval(self) -> tuple[float, float]:
        """Acceptance interval for m0 / sigma0."""
        return (float(np.sqrt(self.chi2_lower / self.dof)),
                float(np.sqrt(self.chi2_upper / self.dof)))

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.ratio_interval
        return {
            "statistic": self.statistic, "dof": self.dof, "alpha": self.alpha,
            "p_value": self.p_value, "passed": self.passed,
            "chi2_interval": [self.chi2_lower, self.chi2_upper],
            "m0_ratio": float(np.sqrt(self.statistic / self.dof)),
            "m0_ratio_interval": [lo, hi],
            "two_sided": True,
        }


@dataclass(frozen=True)
class ObservationStats:
    """The statistics of one model's observations (arrays over its N points)."""

    r: np.ndarray
    w: np.ndarray
    test: str
    critical: float
    t: np.ndarray
    blunder: np.ndarray
    mdb: np.ndarray
    effect: np.ndarray  # (N, 5) radians and lengths
    base_effect: np.ndarray  # (N, 5)
    outlier: np.ndarray
    weak: np.ndarray
    uncontrolled: np.ndarray
    ties: np.ndarray
    largest: int
    locatable: bool
    levels: Levels
    dof: int

    def markers(self, i: int) -> list[str]:
        out = []
        if self.outlier[i]:
            out.append("outlier")
        if i == self.largest and self.locatable:  # never a point picked at random
            out.append("largest")
        if self.uncontrolled[i]:
            out.append("uncontrolled")
        elif self.weak[i]:
            out.append("weak")
        if self.ties[i]:
            out.append("indistinguishable")
        return out

    def note(self, points: tuple[str, ...]) -> str | None:
        """A plain-words remark on what the tests can and cannot tell."""
        if self.dof == 0:
            return ("no redundancy (f = 0: as many observations as unknowns): no test, no "
                    "observation is checked; a blunder cannot even be detected")
        if self.test == "pope_tau" and self.dof < 2:
            return ("f = 1 without an a priori sigma0: |tau| = 1 for every observation, so no "
                    "blunder can be detected or located; give --sigma0 to test the model")
        if not self.locatable:
            tied = [points[j] for j in np.flatnonzero(self.ties | (
                np.arange(len(points)) == self.largest))]
            if self.dof == 1:
                return ("f = 1: a blunder can be detected (global test, |w|) but never located: "
                        "every observation has the same |w|, so any of them may be the bad one")
            return (f"a blunder can be detected but not located: the test values of points "
                    f"{', '.join(tied)} are tied whatever the data")
        return None

    def critical_values(self) -> dict[str, Any]:
        return {
            "alpha": self.levels.alpha, "alpha0": self.levels.alpha0, "beta": self.levels.beta,
            "delta0": self.levels.delta0, "test": self.test,
            "critical_value": self.critical,
            "weak_r": WEAK_R, "uncontrolled_r": UNCONTROLLED_R,
        }


def split(stats: StackStats, i: int, levels: Levels, dof: int) -> tuple[
        ObservationStats, GlobalTest | None]:
    """The statistics of model i of a stack (read-only views)."""
    effect, base_effect = stats.effects(i)
    arrays = [stats.r[i], stats.w[i], stats.t[i], stats.blunder[i], stats.mdb[i],
              effect, base_effect, stats.outlier[i], stats.weak[i],
              stats.uncontrolled[i], stats.ties[i]]
    for arr in arrays:
        arr.setflags(write=False)
    obs = ObservationStats(
        r=stats.r[i], w=stats.w[i], test=stats.test, critical=float(stats.critical[i]),
        t=stats.t[i], blunder=stats.blunder[i], mdb=stats.mdb[i], effect=effect,
        base_effect=base_effect, outlier=stats.outlier[i], weak=stats.weak[i],
        uncontrolled=stats.uncontrolled[i], ties=stats.ties[i],
        largest=int(stats.largest[i]), locatable=bool(stats.locatable[i]), levels=levels,
        dof=dof,
    )
    gt = None
    if np.isfinite(stats.statistic[i]):
        gt = GlobalTest(
            statistic=float(stats.statistic[i]), dof=dof, alpha=levels.alpha,
            p_value=float(stats.p_value[i]), passed=bool(stats.passed[i]),
            chi2_lower=float(stats.chi2_lower[i]), chi2_upper=float(stats.chi2_upper[i]),
        )
    return obs, gt
