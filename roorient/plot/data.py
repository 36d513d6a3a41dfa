"""What the pictures show, as plain numpy: no matplotlib here.

``ModelView`` holds one model as the pictures need it (coordinates, residuals,
cofactor, and the statistics of the record when it has them);
``view_from_record`` builds it from an adjust record (schema roorient/adjust/1),
``layout_view`` from a planned layout.  ``redundancy_numbers`` and
``minimal_detectable_bias`` give the reliability of each point.
Conventions are roorient.model's: x along the base, y to the right of the
flight, z toward the nadir; lengths in the input unit, Q in lengths and radians.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.errors import InputError
from roorient.model import design_matrix, diagonal_centre
from roorient.stats import ALPHA0, BETA  # the defaults of the reliability


@dataclass(frozen=True)
class ModelView:
    """What the pictures need of one model: plain arrays, no matplotlib.

    ``v`` is None for a planned layout (nothing measured).  ``r``, ``w``,
    ``mdb``, ``outlier``, ``weak`` come from the statistics of the record
    (issue 4) when it has them, else they are None and nothing is marked.
    """

    model: str
    source: str | None
    unit: str
    base: float
    centre: tuple[float, float, float]
    points: tuple[str, ...]
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    p: np.ndarray
    v: np.ndarray | None = None
    Q: np.ndarray | None = None
    m0: float | None = None
    sigma0: float | None = None
    sigma0_source: str | None = None
    weighting: str = "unit"
    r: np.ndarray | None = None
    w: np.ndarray | None = None
    test: str | None = None
    mdb: np.ndarray | None = None
    outlier: np.ndarray | None = None
    weak: np.ndarray | None = None
    uncontrolled: np.ndarray | None = None
    levels: Mapping[str, Any] | None = None
    #: observations the adjustment rejected (data snooping): ids and (x, y)
    rejected: tuple[tuple[str, float, float], ...] = ()
    #: the record's global test block (null when not applicable)
    global_test: Mapping[str, Any] | None = None
    measured: bool = True

    @property
    def n(self) -> int:
        return len(self.points)


def _markers(entry: Mapping[str, Any]) -> list[str]:
    m = entry.get("markers")
    if m is None:
        return []
    if isinstance(m, str):
        return [m]
    return [str(s) for s in m]


def _has_marker(entry: Mapping[str, Any], name: str) -> bool:
    return any(name == s.lower() for s in _markers(entry))


def _optional(entries: Sequence[Mapping[str, Any]], key: str) -> np.ndarray | None:
    if not entries or not all(key in e for e in entries):
        return None
    return np.array([np.nan if e[key] is None else float(e[key]) for e in entries])


def view_from_record(
    rec: Mapping[str, Any],
    coords: Mapping[str, tuple[float, float, float]] | None = None,
    *,
    where: str | None = None,
) -> ModelView:
    """A ``ModelView`` from an adjust record (schema roorient/adjust/1).

    The record carries residuals but (so far) no coordinates: a residual
    entry's own ``x``, ``y``, ``z`` are used when present, else ``coords``
    (point id -> (x, y, z), from the CSV that was adjusted).  Raises
    ``InputError`` when a point has no coordinates or the record has no
    residuals (written with --no-residuals).
    """
    label = where or str(rec.get("source") or rec.get("model"))
    name = str(rec.get("model"))
    if rec.get("status") != "ok":
        raise InputError(f"model '{name}' failed in adjust ({rec.get('error')}); nothing to draw",
                         source=label)
    entries = rec.get("residuals")
    if not entries:
        raise InputError(f"model '{name}' has no residuals (written with --no-residuals?); "
                         "expected records with residuals", source=label)
    pts = tuple(str(e["point"]) for e in entries)
    xyz = np.empty((len(pts), 3))
    for i, (e, pid) in enumerate(zip(entries, pts)):
        if all(k in e and e[k] is not None for k in ("x", "y", "z")):
            xyz[i] = (e["x"], e["y"], e["z"])
        elif coords is not None and pid in coords:
            xyz[i] = coords[pid]
        else:
            raise InputError(
                f"model '{name}': no coordinates for point '{pid}'; expected them in the "
                "record or in the CSV that was adjusted (give --coords FILE.csv)", source=label)
    c = rec["centre"]
    s0 = rec.get("sigma0") or {}
    q = rec.get("cofactor")
    outlier = None
    if all("outlier" in e for e in entries):
        outlier = np.array([e["outlier"] is True for e in entries])
    weak = uncontrolled = None
    if all("markers" in e for e in entries):
        weak = np.array([_has_marker(e, "weak") for e in entries])
        uncontrolled = np.array([_has_marker(e, "uncontrolled") for e in entries])
    levels = rec.get("statistics")
    rejected = []
    for e in rec.get("rejected") or []:
        pid = str(e.get("point"))
        if e.get("x") is not None and e.get("y") is not None:
            rejected.append((pid, float(e["x"]), float(e["y"])))
        elif coords is not None and pid in coords:
            rejected.append((pid, float(coords[pid][0]), float(coords[pid][1])))
    tests = {e.get("test") for e in entries if e.get("test")}
    return ModelView(
        model=name, source=rec.get("source"),
        unit=str((rec.get("units") or {}).get("length") or "unspecified"),
        base=float(rec["base"]),
        centre=(float(c["x_d"]), float(c["y_d"]), float(c["z_d"])),
        points=pts, x=xyz[:, 0].copy(), y=xyz[:, 1].copy(), z=xyz[:, 2].copy(),
        p=np.array([float(e.get("weight", 1.0) or 1.0) for e in entries]),
        v=np.array([float(e["v"]) for e in entries]),
        Q=None if q is None else np.array(q, dtype=float),
        m0=rec.get("m0"), sigma0=s0.get("value"), sigma0_source=s0.get("source"),
        weighting=str(rec.get("weighting") or "unit"),
        r=_optional(entries, "r"), w=_optional(entries, "w"),
        test=", ".join(sorted(tests)) if tests else None,
        mdb=_optional(entries, "mdb"), outlier=outlier, weak=weak, uncontrolled=uncontrolled,
        levels=levels if isinstance(levels, Mapping) else None, rejected=tuple(rejected),
        global_test=rec.get("global_test") if isinstance(rec.get("global_test"), Mapping)
        else None,
    )


def view_from_result(
    res: Any,
    coords: Mapping[str, tuple[float, float]] | None = None,
) -> ModelView:
    """A ``ModelView`` from an ``AdjustmentResult`` (the object, not its record).

    ``coords`` (point id -> (x, y)) places the observations the adjustment
    rejected (snooping, IRLS), which are not in the result's own arrays.
    """
    from roorient.record import clean

    obs = res.obs_stats
    points = res.points
    x, y, z = res.coordinates
    levels = dict(obs.critical_values())
    levels.update({
        # named only when the tests can tell the points apart (as the record)
        "largest": points[obs.largest] if obs.largest >= 0 and obs.locatable else None,
        "largest_value": float(obs.w[obs.largest]) if obs.largest >= 0 else None,
        "outliers": int(np.count_nonzero(obs.outlier)), "locatable": obs.locatable,
        "note": obs.note(points),
    })
    rejected = []
    for e in res.extra.get("rejected") or []:
        pid = str(e.get("point"))
        if coords is not None and pid in coords:
            rejected.append((pid, float(coords[pid][0]), float(coords[pid][1])))
    gt = res.global_test

    def finite(a: np.ndarray) -> np.ndarray:
        return np.where(np.isfinite(a), a, np.nan)

    return ModelView(
        model=res.model, source=res.source, unit=res.length_unit, base=res.base,
        centre=res.centre, points=points, x=np.array(x, float), y=np.array(y, float),
        z=np.array(z, float), p=np.array(res.weights, float), v=np.array(res.v, float),
        Q=np.array(res.Q, float), m0=res.m0, sigma0=res.sigma0,
        sigma0_source=res.sigma0_source, weighting=res.weighting, r=finite(obs.r),
        w=finite(obs.w), test=obs.test, mdb=finite(obs.mdb), outlier=np.array(obs.outlier),
        weak=np.array(obs.weak & ~obs.uncontrolled), uncontrolled=np.array(obs.uncontrolled),
        levels=clean(levels), rejected=tuple(rejected),
        global_test=None if gt is None else clean(gt.to_dict()),
    )


def layout_view(
    name: str,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    base: float,
    points: Sequence[str] | None = None,
    p: np.ndarray | None = None,
    *,
    unit: str = "unspecified",
    source: str | None = None,
    sigma0: float | None = None,
) -> ModelView:
    """A planned layout (nothing measured): the diagonalising centre and Q = (AᵀPA)⁻¹."""
    from roorient.solve import solve_stack

    x, y, z = (np.asarray(a, dtype=float) for a in (x, y, z))
    pw = np.ones_like(x) if p is None else np.asarray(p, dtype=float)
    centre = diagonal_centre(x, y, z, pw)
    a = design_matrix(x, y, z, centre)
    sol = solve_stack(a, np.zeros_like(x), pw)
    if bool(sol.singular[0]):
        raise InputError(f"layout '{name}' leaves an element undetermined (condition "
                         f"{float(sol.cond[0]):.3g}); expected at least 5 well spread points",
                         source=source)
    pts = tuple(points) if points is not None else tuple(str(i + 1) for i in range(len(x)))
    return ModelView(
        model=name, source=source, unit=unit, base=float(base),
        centre=(float(centre[0]), float(centre[1]), float(centre[2])), points=pts,
        x=x, y=y, z=z, p=pw, Q=sol.Q[0], sigma0=sigma0,
        sigma0_source=None if sigma0 is None else "a priori", measured=False,
    )


def delta0(alpha0: float = ALPHA0, beta: float = BETA) -> float:
    """Baarda's non-centrality δ0 = z(1 − α0/2) + z(β) (4.13 for 0.001, 0.80), from
    ``roorient.stats``."""
    from roorient.stats import Levels

    return Levels(alpha0=alpha0, beta=beta).delta0


def _stats(view: ModelView, sigma0: float, alpha0: float, beta: float) -> Any:
    """``roorient.stats.stack_stats`` of the view's geometry (Q and r need no py)."""
    from roorient.stats import Levels, stack_stats

    if view.Q is None:
        raise InputError(f"model '{view.model}' has no cofactor matrix; expected a record "
                         "written with residuals", source=view.source)
    a = design_matrix(view.x, view.y, view.z, np.asarray(view.centre))
    n = view.n
    return stack_stats(a[None], view.p[None], np.zeros((1, n)), np.asarray(view.Q)[None],
                       np.zeros(1), n - 5, sigma0_prior=sigma0,
                       levels=Levels(alpha0=alpha0, beta=beta))


def redundancy_numbers(view: ModelView) -> np.ndarray:
    """r_i = 1 − p_i a_i Q a_iᵀ, the diagonal of Q_vv P (they sum to f = N − 5).

    Taken from the record's statistics when present; else computed by
    ``roorient.stats`` from eq. (1) about the view's centre and its cofactor
    Q = (AᵀPA)⁻¹ about the same centre.
    """
    if view.r is not None and np.all(np.isfinite(view.r)):
        return view.r
    r: np.ndarray = _stats(view, 1.0, ALPHA0, BETA).r[0]
    return r


def minimal_detectable_bias(
    view: ModelView, alpha0: float | None = None, beta: float | None = None
) -> tuple[np.ndarray, float, float, float, bool]:
    """MDB_i = δ0 σ0 / sqrt(p_i r_i); returns (mdb, δ0, α0, β, in_sigma0_units).

    α0 and β default to the record's levels (those adjust used), else
    0.001 and 0.80.  The record's own MDB is used when the levels agree;
    otherwise ``roorient.stats`` computes it.  σ0 is the view's (a priori
    or a posteriori); without one the MDB is in units of σ0 (the last value
    is then True).  An uncontrolled point (r ≈ 0) has an infinite MDB.
    """
    lv = view.levels or {}
    a0 = float(alpha0 if alpha0 is not None else lv.get("alpha0", ALPHA0))
    b0 = float(beta if beta is not None else lv.get("beta", BETA))
    d0 = delta0(a0, b0)
    if view.mdb is not None and lv.get("alpha0") == a0 and lv.get("beta") == b0:
        return np.where(np.isnan(view.mdb), np.inf, view.mdb), d0, a0, b0, False
    s0 = view.sigma0
    mdb: np.ndarray = _stats(view, 1.0 if s0 is None else float(s0), a0, b0).mdb[0]
    return mdb, d0, a0, b0, s0 is None
