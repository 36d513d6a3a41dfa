"""Handling blunders: iterative data snooping and robust IRLS.

Both reuse the ordinary adjustment (``roorient.adjustment.pipeline``), one stacked
solve per iteration for all the models of a stack that are still moving (models
of equal N stay equal in N while they are snooped, so they are solved as one
stack each step).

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

from typing import Any

import numpy as np

from roorient.adjustment.options import AdjustOptions
from roorient.adjustment.pipeline import Entry, solve_entries, solve_prepared
from roorient.adjustment.stacks import PreparedStack, SolvedStack
from roorient.distributions import t_ppf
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

#: a model's outcome with the logs to attach to its record
Logged = tuple[Entry, dict[str, Any] | None]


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


def _view(entry: Entry) -> AdjustmentResult | None:
    return None if isinstance(entry, FailedModel) else AdjustmentResult(entry[0], entry[1])


def _solve_kept(group: PreparedStack, keeps: np.ndarray, options: AdjustOptions
                ) -> list[Entry]:
    """The models of ``group`` with their observations ``keeps`` (M, N), possibly of
    different counts: one stacked solve per count, outcomes in input order."""
    out: list[Entry | None] = [None] * len(group)
    counts = np.count_nonzero(keeps, axis=1)
    for n in dict.fromkeys(counts.tolist()):
        rows = np.flatnonzero(counts == n)
        for i, e in zip(rows.tolist(), solve_entries(group.take(rows).keep(keeps[rows]),
                                                     options)):
            out[i] = e
    return [e for e in out if e is not None]


def _rejected(res: AdjustmentResult, group: PreparedStack, j: int, keep: np.ndarray
              ) -> list[dict[str, Any]]:
    """Rejected observations of model j, with their residual against the final solution."""
    out: list[dict[str, Any]] = []
    idx = np.flatnonzero(~keep)
    if idx.size == 0:
        return out
    x, y, z, py, p = (group.x[j], group.y[j], group.z[j], group.py[j], group.p[j])
    a = res.stack.elements.design(x[idx], y[idx], z[idx], np.asarray(res.centre), res.base)
    v = a @ res.x - py[idx]
    qv = 1.0 / p[idx] + np.einsum("ni,ij,nj->n", a, res.Q, a)
    s0 = res.sigma0
    points, lines = group.point_ids(j), group.line_numbers(j)
    for k, i in enumerate(idx.tolist()):
        out.append({
            "point": points[i],
            "line": lines[i] if lines else None,
            "v": float(v[k]),
            "w": float(v[k] / (s0 * np.sqrt(qv[k]))) if s0 else None,
        })
    return out


def snoop(group: PreparedStack, options: AdjustOptions) -> list[Logged]:
    """Iterative data snooping of models of equal N (see the module docstring)."""
    plain = options.plain
    m, n = len(group), group.n
    keep = np.ones((m, n), bool)
    logs: list[list[dict[str, Any]]] = [[] for _ in range(m)]
    stops: list[str] = ["no test value over critical"] * m
    results = solve_entries(group, plain)
    active = list(range(m))
    while active:
        moved: list[int] = []
        for j in active:
            res = _view(results[j])
            if res is None:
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
            lines = res.lines
            logs[j].append({
                "point": res.points[k], "line": lines[k] if lines else None,
                "w": float(st.w[k]), "test": st.test, "critical": st.critical,
                "m0_before": res.m0, "m0_after": None,
            })
            keep[j][orig] = False
            moved.append(j)
        if not moved:
            break
        step = solve_entries(group.take(moved).keep(keep[moved]), plain)
        for j, r in zip(moved, step):
            results[j] = r
            after = _view(r)
            logs[j][-1]["m0_after"] = None if after is None else after.m0
        active = moved
    out: list[Logged] = []
    for j, e in enumerate(results):
        res = _view(e)
        if res is None:
            out.append((e, None))
            continue
        out.append((e, {"snooping": logs[j], "snooping_stop": stops[j],
                        "rejected": _rejected(res, group, j, keep[j]), "n_input": n}))
    return out


def irls(group: PreparedStack, options: AdjustOptions) -> list[Logged]:
    """Robust IRLS of models of equal N, then an ordinary adjustment of the accepted ones."""
    method = options.robust or "huber"
    weight_factor(method, np.zeros(1))  # validates the name
    plain = options.plain
    m, n = len(group), group.n
    p0 = group.p
    omega = np.ones((m, n))
    iterations = np.zeros(m, int)
    converged = np.zeros(m, bool)
    failed = np.zeros(m, bool)
    scale = np.full(m, np.nan)
    ufinal = np.zeros((m, n))
    if n <= 5:
        converged[:] = True
    for it in range(1, IRLS_MAXIT + 1):
        live = np.flatnonzero(~converged & ~failed)
        if not live.size:
            break
        solved, errors = solve_prepared(group.take(live).with_weights(p0[live] * omega[live]),
                                        plain)
        for jj, j in enumerate(live.tolist()):
            if errors[jj] is not None:
                failed[j] = True  # keep the last weights that worked
                continue
            r = AdjustmentResult(solved, jj)
            obs = r.obs_stats
            with np.errstate(divide="ignore", invalid="ignore"):
                su = r.v * np.sqrt(p0[j]) / np.sqrt(obs.r)
            su = np.where(obs.uncontrolled, np.nan, su)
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
    keeps = np.ones((m, n), bool)
    for j in range(m):
        keep = ~((np.abs(ufinal[j]) > crit) | (omega[j] <= 0.0))
        max_reject = max(n - 6, 0)
        if np.count_nonzero(~keep) > max_reject:
            order = np.argsort(-np.abs(ufinal[j]))  # largest |u| first
            keep = np.ones(n, bool)
            keep[order[:max_reject]] = False
        keeps[j] = keep
    finals = _solve_kept(group, keeps, plain)
    # re-admission: a rejected observation that agrees with the final solution
    # (its predicted residual tested like w, |.| <= critical) is accepted again
    again: list[int] = []
    for j, fin in enumerate(finals):
        res = _view(fin)
        if res is None or keeps[j].all():
            continue
        limit = crit if options.sigma0 is not None else (
            t_ppf(1.0 - options.alpha0 / 2.0, float(res.redundancy))
            if res.redundancy >= 1 else float("inf"))
        rejected = _rejected(res, group, j, keeps[j])
        back = [e for e in rejected if e["w"] is not None and abs(e["w"]) <= limit]
        if back:
            for e, i in zip(rejected, np.flatnonzero(~keeps[j]).tolist()):
                if e in back:
                    keeps[j][i] = True
            again.append(j)
    if again:
        for j, redone in zip(again, _solve_kept(group.take(again), keeps[again], plain)):
            finals[j] = redone
    out: list[Logged] = []
    for j, fin in enumerate(finals):
        res = _view(fin)
        if res is None:
            out.append((fin, None))
            continue
        points = group.point_ids(j)
        info = {
            "method": method, "tuning": TUNING[method], "iterations": int(iterations[j]),
            "converged": bool(converged[j] and not failed[j]),
            "scale": None if not np.isfinite(scale[j]) else float(scale[j]),
            "scale_source": "a priori" if options.sigma0 is not None else "MAD",
            "reject_above": crit,
            "weights": [{"point": points[i], "factor": float(omega[j, i]),
                         "u": float(ufinal[j, i]), "accepted": bool(keeps[j][i])}
                        for i in range(n)],
        }
        out.append((fin, {"robust": info, "rejected": _rejected(res, group, j, keeps[j]),
                          "n_input": n}))
    return out


def _irls_then_snoop(group: PreparedStack, options: AdjustOptions) -> list[Logged]:
    """IRLS first; snooping then works on its accepted observations (both logs kept)."""
    results = irls(group, options)
    out: list[Logged | None] = [None] * len(results)
    accepted = np.ones((len(group), group.n), bool)
    todo: list[int] = []
    for j, (e, extra) in enumerate(results):
        if extra is None:
            out[j] = (e, extra)
            continue
        accepted[j] = [w["accepted"] for w in extra["robust"]["weights"]]
        todo.append(j)
    counts = np.count_nonzero(accepted, axis=1)
    for n in dict.fromkeys(counts[todo].tolist()):
        idx = [j for j in todo if counts[j] == n]
        sub = group.take(idx).keep(accepted[idx])
        for j, (s, sextra) in zip(idx, snoop(sub, options)):
            prev = results[j][1]
            assert prev is not None
            merged = dict(sextra) if sextra is not None else None
            if merged is not None:
                merged.update({"robust": prev["robust"],
                               "rejected": prev["rejected"] + merged.get("rejected", []),
                               "n_input": prev["n_input"]})
            out[j] = (s, merged)
    return [o for o in out if o is not None]


def solve_robust(group: PreparedStack, options: AdjustOptions) -> list[Entry]:
    """The models of ``group`` snooped and/or reweighted as the options ask, each in the
    stack of its last adjustment with its logs attached (outcomes in input order)."""
    if options.robust:
        logged = _irls_then_snoop(group, options) if options.snoop else irls(group, options)
    else:
        logged = snoop(group, options)
    return _attach(logged)


def _attach(logged: list[Logged]) -> list[Entry]:
    """Put each model's logs into (a copy of) the stack holding its final solution."""
    by_stack: dict[int, tuple[SolvedStack, list[int]]] = {}
    for j, (e, _) in enumerate(logged):
        if not isinstance(e, FailedModel):
            by_stack.setdefault(id(e[0]), (e[0], []))[1].append(j)
    out: list[Entry] = [e for e, _ in logged]
    for stack, members in by_stack.values():
        rows = [logged[j][0][1] for j in members]  # type: ignore[index]
        final = stack.take(rows).with_extras([logged[j][1] for j in members])
        for k, j in enumerate(members):
            out[j] = (final, k)
    return out
