"""Handling blunders: iterative data snooping and robust IRLS.

Both reuse the ordinary adjustment (``roorient.adjustment.stream.solve_group``), one stacked
call per iteration for all models of a group (models of equal N stay equal in
N while they are snooped, so the group is solved as one stack each step).

Data snooping (``snoop=True``, Baarda): adjust; if the largest |w| (or |tau|)
is over its critical value, remove that observation and adjust again; log the
point, its test value and m0 before and after.  It stops when no test value is
over critical, when the blunder cannot be located (tied test values, see
``roorient.stats``), or before the redundancy would drop below 2.

Robust IRLS (``robust="huber" | "danish" | "igg3"``): iteratively reweighted
least squares on standardized residuals

    u_i = v_i sqrt(p_i) / (s sqrt(r'_i)),

where p_i is the observation's own weight, r'_i the redundancy number in the
reweighted adjustment, and s the a priori sigma0 when given, else the robust
scale 1.4826 * median |v_i sqrt(p_i) / sqrt(r'_i)| of the current iteration.
The weight of observation i is p_i * omega(u_i) with (u = |u_i|)

    huber   omega = 1 for u <= k, k / u otherwise;              k = 1.5
    danish  omega = 1 for u <= c, exp(1 - (u / c)^2) otherwise;  c = 2.0
    igg3    omega = 1 for u <= k0, (k0/u) ((k1 - u)/(k1 - k0))^2 for
            k0 < u <= k1, 0 beyond;                             k0 = 1.5, k1 = 3.0

Iterations stop when no weight factor changes by more than 1e-3, or after 50.
An observation is rejected when its final |u_i| exceeds the critical value of
the w-test at alpha0 (3.29 for alpha0 = 0.001, the same line snooping draws)
or its weight factor is 0 (igg3 beyond k1); at most N - 6 are rejected, the
largest |u| first, so that f >= 1 is kept.  A rejected observation is then
tested against the adjustment of the others (its predicted residual over its
standard deviation, against the w critical value, or t_f when sigma0 is a
posteriori) and re-admitted when it agrees; this undoes the occasional good
observation that the weight function pushed out while a blunder was still
distorting the fit.  The final statistics come from an ordinary adjustment of
the accepted observations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from roorient.adjustment.stream import AdjustOptions, Prepared, solve_group
from roorient.distributions import t_ppf
from roorient.model import design_matrix
from roorient.result import AdjustmentResult, FailedModel

TUNING: dict[str, dict[str, float]] = {
    "huber": {"k": 1.5},
    "danish": {"c": 2.0},
    "igg3": {"k0": 1.5, "k1": 3.0},
}
ROBUST_METHODS = tuple(TUNING)
#: IRLS stops when no weight factor changes by more than this
IRLS_TOL = 1e-3
IRLS_MAXIT = 50
#: snooping stops before the redundancy drops below this
SNOOP_MIN_F = 2

Result = AdjustmentResult | FailedModel


def weight_factor(method: str, u: np.ndarray) -> np.ndarray:
    """omega(u) of the IRLS weight functions (see the module docstring)."""
    au = np.abs(np.asarray(u, float))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if method == "huber":
            k = TUNING["huber"]["k"]
            om = np.where(au <= k, 1.0, k / au)
        elif method == "danish":
            c = TUNING["danish"]["c"]
            om = np.where(au <= c, 1.0, np.exp(1.0 - (au / c) ** 2))
        elif method == "igg3":
            k0, k1 = TUNING["igg3"]["k0"], TUNING["igg3"]["k1"]
            mid = (k0 / au) * ((k1 - au) / (k1 - k0)) ** 2
            om = np.where(au <= k0, 1.0, np.where(au <= k1, mid, 0.0))
        else:
            raise ValueError(f"unknown robust method {method!r}; expected one of "
                             f"{', '.join(ROBUST_METHODS)}")
    return np.where(np.isfinite(au), om, 1.0)


def _plain(options: AdjustOptions) -> AdjustOptions:
    return replace(options, snoop=False, robust=None)


def _drop(g: Prepared, keep: np.ndarray) -> Prepared:
    idx = np.flatnonzero(keep)
    return replace(
        g,
        points=tuple(g.points[i] for i in idx) if g.points else g.points,
        lines=tuple(g.lines[i] for i in idx) if g.lines else g.lines,
        x=g.x[idx], y=g.y[idx], z=g.z[idx], py=g.py[idx], p=g.p[idx],
    )


def _solve_by_n(preps: Sequence[Prepared], options: AdjustOptions) -> list[Result]:
    """solve_group for models of possibly different N, in input order."""
    out: list[Result | None] = [None] * len(preps)
    groups: dict[int, list[int]] = {}
    for i, g in enumerate(preps):
        groups.setdefault(g.py.shape[0], []).append(i)
    for idx in groups.values():
        for i, r in zip(idx, solve_group([preps[i] for i in idx], options)):
            out[i] = r
    return [r for r in out if r is not None]


def _rejected(res: AdjustmentResult, g: Prepared, keep: np.ndarray) -> list[dict[str, Any]]:
    """Rejected observations, with their residual against the final solution."""
    out: list[dict[str, Any]] = []
    idx = np.flatnonzero(~keep)
    if idx.size == 0:
        return out
    a = design_matrix(g.x[idx], g.y[idx], g.z[idx], np.asarray(res.centre))
    v = a @ res.x - g.py[idx]
    qv = 1.0 / g.p[idx] + np.einsum("ni,ij,nj->n", a, res.Q, a)
    s0 = res.sigma0
    for j, i in enumerate(idx):
        out.append({
            "point": g.points[i] if g.points else str(i + 1),
            "line": g.lines[i] if g.lines else None,
            "v": float(v[j]),
            "w": float(v[j] / (s0 * np.sqrt(qv[j]))) if s0 else None,
        })
    return out


def _with_extra(res: Result, **extra: Any) -> Result:
    if isinstance(res, FailedModel):
        return res
    merged = dict(res.extra)
    merged.update(extra)
    return replace(res, extra=merged)


def snoop_group(group: Sequence[Prepared], options: AdjustOptions) -> list[Result]:
    """Iterative data snooping of models of equal N (see the module docstring)."""
    plain = _plain(options)
    preps = list(group)
    keep = [np.ones(g.py.shape[0], bool) for g in group]
    logs: list[list[dict[str, Any]]] = [[] for _ in group]
    stops: list[str] = ["no test value over critical"] * len(group)
    results = solve_group(preps, plain)
    active = list(range(len(group)))
    while active:
        moved: list[int] = []
        for j in active:
            res = results[j]
            if isinstance(res, FailedModel) or res.obs_stats is None:
                stops[j] = "the model could not be adjusted"
                continue
            st = res.obs_stats
            k = st.largest
            if k < 0:
                stops[j] = "no observation can be tested (no redundancy to test with)"
                continue
            if not st.outlier[k]:
                stops[j] = "no test value over critical"
                continue
            if not st.locatable:
                stops[j] = "the largest test value is tied: the blunder cannot be located"
                continue
            if res.redundancy - 1 < SNOOP_MIN_F:
                stops[j] = f"removing another observation would leave f < {SNOOP_MIN_F}"
                continue
            orig = np.flatnonzero(keep[j])[k]
            logs[j].append({
                "point": res.points[k], "line": res.lines[k] if res.lines else None,
                "w": float(st.w[k]), "test": st.test, "critical": st.critical,
                "m0_before": res.m0, "m0_after": None,
            })
            keep[j][orig] = False
            preps[j] = _drop(group[j], keep[j])
            moved.append(j)
        if not moved:
            break
        for j, r in zip(moved, solve_group([preps[j] for j in moved], plain)):
            results[j] = r
            logs[j][-1]["m0_after"] = None if isinstance(r, FailedModel) else r.m0
        active = moved
    out: list[Result] = []
    for j, res in enumerate(results):
        if isinstance(res, FailedModel):
            out.append(res)
            continue
        out.append(_with_extra(
            res, snooping=logs[j], snooping_stop=stops[j],
            rejected=_rejected(res, group[j], keep[j]), n_input=int(group[j].py.shape[0]),
        ))
    return out


def irls_group(group: Sequence[Prepared], options: AdjustOptions) -> list[Result]:
    """Robust IRLS of models of equal N, then an ordinary adjustment of the accepted ones."""
    method = options.robust or "huber"
    weight_factor(method, np.zeros(1))  # validates the name
    plain = _plain(options)
    m = len(group)
    n = group[0].py.shape[0]
    p0 = np.stack([g.p for g in group])
    omega = np.ones((m, n))
    iterations = np.zeros(m, int)
    converged = np.zeros(m, bool)
    failed = np.zeros(m, bool)
    scale = np.full(m, np.nan)
    ufinal = np.zeros((m, n))
    if n <= 5:
        converged[:] = True
    for it in range(1, IRLS_MAXIT + 1):
        live = [int(j) for j in np.flatnonzero(~converged & ~failed)]
        if not live:
            break
        step = solve_group([replace(group[j], p=p0[j] * omega[j]) for j in live], plain)
        for jj, j in enumerate(live):
            r = step[jj]
            if isinstance(r, FailedModel) or r.obs_stats is None:
                failed[j] = True  # keep the last weights that worked
                continue
            with np.errstate(divide="ignore", invalid="ignore"):
                su = r.v * np.sqrt(p0[j]) / np.sqrt(r.obs_stats.r)
            su = np.where(r.obs_stats.uncontrolled, np.nan, su)
            if options.sigma0 is not None:
                s = float(options.sigma0)
            else:
                med = np.nanmedian(np.abs(su)) if np.any(np.isfinite(su)) else np.nan
                s = float(1.4826 * med) if med > 0 else float("nan")
            scale[j] = s
            if not np.isfinite(s) or s <= 0:
                converged[j] = True
                iterations[j] = it
                continue
            ufinal[j] = np.where(np.isfinite(su), su / s, 0.0)
            new = weight_factor(method, su / s)
            # never let fewer than 5 observations carry weight
            if np.count_nonzero(new > 0) < 5:
                order = np.argsort(-new)
                new[order[:5]] = np.maximum(new[order[:5]], 1e-3)
            change = float(np.max(np.abs(new - omega[j])))
            omega[j] = new
            iterations[j] = it
            if change < IRLS_TOL:
                converged[j] = True
    crit = options.levels.critical_w
    keeps = []
    for j in range(m):
        keep = ~((np.abs(ufinal[j]) > crit) | (omega[j] <= 0.0))
        max_reject = max(n - 6, 0)
        if np.count_nonzero(~keep) > max_reject:
            order = np.argsort(-np.abs(ufinal[j]))  # largest |u| first
            keep = np.ones(n, bool)
            keep[order[:max_reject]] = False
        keeps.append(keep)
    finals = _solve_by_n([_drop(g, k) for g, k in zip(group, keeps)], plain)
    # re-admission: a rejected observation that agrees with the final solution
    # (its predicted residual tested like w, |.| <= critical) is accepted again
    again: list[int] = []
    for j, fin in enumerate(finals):
        if isinstance(fin, FailedModel) or keeps[j].all():
            continue
        limit = crit if options.sigma0 is not None else (
            t_ppf(1.0 - options.alpha0 / 2.0, float(fin.redundancy))
            if fin.redundancy >= 1 else float("inf"))
        back = [e for e in _rejected(fin, group[j], keeps[j])
                if e["w"] is not None and abs(e["w"]) <= limit]
        if back:
            idx = np.flatnonzero(~keeps[j])
            for e, i in zip(_rejected(fin, group[j], keeps[j]), idx):
                if e in back:
                    keeps[j][i] = True
            again.append(j)
    if again:
        for j, r in zip(again, _solve_by_n([_drop(group[j], keeps[j]) for j in again], plain)):
            finals[j] = r
    out: list[Result] = []
    for j, fin in enumerate(finals):
        g = group[j]
        info = {
            "method": method, "tuning": TUNING[method], "iterations": int(iterations[j]),
            "converged": bool(converged[j] and not failed[j]),
            "scale": None if not np.isfinite(scale[j]) else float(scale[j]),
            "scale_source": "a priori" if options.sigma0 is not None else "MAD",
            "reject_above": crit,
            "weights": [{"point": g.points[i] if g.points else str(i + 1),
                         "factor": float(omega[j, i]), "u": float(ufinal[j, i]),
                         "accepted": bool(keeps[j][i])}
                        for i in range(n)],
        }
        if isinstance(fin, FailedModel):
            out.append(fin)
            continue
        out.append(_with_extra(fin, robust=info, rejected=_rejected(fin, g, keeps[j]),
                               n_input=n))
    return out


def solve_group_robust(group: Sequence[Prepared], options: AdjustOptions) -> list[Result]:
    """``solve_group`` with snooping and/or IRLS, as the options ask.

    With both, IRLS runs first and snooping then works on its accepted
    observations (the log of both is kept).
    """
    if options.robust:
        results = irls_group(group, options)
        if not options.snoop:
            return results
        # snoop the accepted sets: regroup by their N
        out: list[Result | None] = [None] * len(results)
        by_n: dict[int, list[int]] = {}
        accepted: list[Prepared | None] = []
        for j, r in enumerate(results):
            if isinstance(r, FailedModel):
                out[j] = r
                accepted.append(None)
                continue
            keep = np.array([w["accepted"] for w in r.extra["robust"]["weights"]])
            accepted.append(_drop(group[j], keep))
            by_n.setdefault(int(keep.sum()), []).append(j)
        for idx in by_n.values():
            snooped = snoop_group([a for a in (accepted[j] for j in idx) if a is not None],
                                  options)
            for j, s in zip(idx, snooped):
                prev = results[j]
                assert isinstance(prev, AdjustmentResult)
                extra = {"robust": prev.extra["robust"],
                         "rejected": prev.extra["rejected"] + (
                             s.extra.get("rejected", []) if isinstance(s, AdjustmentResult)
                             else []),
                         "n_input": prev.extra["n_input"]}
                out[j] = _with_extra(s, **extra)
        return [r for r in out if r is not None]
    return snoop_group(group, options)
