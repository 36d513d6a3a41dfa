"""The adjust record: the one encoder of ``roorient/adjust/1`` JSON text.

``encode(stack)`` writes the record of every model of a solved stack straight
from its arrays: one ``%``-template per stack, with one slot per column of
numbers that differs between its models (``repr`` of a Python float is what
``json.dumps`` writes, so the text is what ``json.dumps`` of the same record
would be).  ``AdjustmentResult.to_dict()`` is this text parsed, so the library,
the command line and every path through the pipeline write the same record.
Adding a field is one edit here and one in ``schemas/adjust-record.json``.

Units: lengths in the model's unit, angles in ``angle_unit`` (cofactors in
lengths and radians).  Non-finite numbers are written as null (valid JSON).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from roorient.adjustment.checks import model_warnings
from roorient.adjustment.stacks import SolvedStack
from roorient.readings import reading_numbers, rows_with_repeats
from roorient.stats import UNCONTROLLED_R, WEAK_R, split
from roorient.template import Template, name_json, point_json
from roorient.units import angle_factor
from roorient.verdict import verdicts

#: schema identifier written into every adjust record
SCHEMA = "roorient/adjust/1"

#: the unit of m0 for weighted adjustments (unweighted: the length unit)
M0_UNIT = {"sigma": "1 (ratio to sigma)", "weight": "length per unit weight"}

#: models formatted at a time (full records hold hundreds of numbers each)
FULL_SLICE = 256
LEAN_SLICE = 8192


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


def clean_rows(keys: tuple[str, ...], plain: list[list[Any]], numbers: list[np.ndarray]
               ) -> list[dict[str, Any]]:
    """Rows of a long list made clean by columns (``clean``'s rule, fast for big tables):
    ``plain`` columns (str, int, None) as they are, then ``numbers`` as floats with
    NaN/inf as None; ``keys`` name the columns in that order."""
    cols = plain + [[v if math.isfinite(v) else None for v in np.asarray(c, float).tolist()]
                    for c in numbers]
    return [dict(zip(keys, row)) for row in zip(*cols)]


def dumps(value: Any) -> str:
    """Compact, strict JSON (no NaN: ``clean`` first), UTF-8 kept as it is."""
    return json.dumps(value, allow_nan=False, ensure_ascii=False, separators=(",", ":"))


def units_of(length: str, weighting: str, angle_unit: str) -> dict[str, str]:
    """The record's ``units`` block."""
    return {"length": length, "angle": angle_unit,
            "cofactor": "lengths and radians (unit weight)",
            "m0": length if weighting == "unit" else M0_UNIT.get(weighting, length)}


def encode(stack: SolvedStack, angle_unit: str = "rad", residuals: bool = True,
           effects: bool = False) -> list[str]:
    """The JSON text of the record of every model of ``stack``, in order.

    ``residuals=False`` writes lean records (no residuals, no matrices); ``effects``
    adds to each residual the MDB effects on the five elements, centred and
    base-centred (``--effects``: external reliability in full, 10 numbers a residual).

    Full records hold hundreds of numbers each: they are formatted a few hundred
    models at a time, so that memory stays small whatever the stack.
    """
    step = FULL_SLICE if residuals else LEAN_SLICE
    m = len(stack)
    if m <= step:
        return _format(stack, angle_unit, residuals, effects)
    out: list[str] = []
    for lo in range(0, m, step):
        out.extend(_format(stack.take(np.arange(lo, min(lo + step, m))), angle_unit,
                           residuals, effects))
    return out


def _format(st: SolvedStack, angle_unit: str, residuals: bool, effects: bool) -> list[str]:
    g = len(st)
    prep = st.prepared
    f = angle_factor(angle_unit)
    tpl = Template(g)
    d = np.sqrt(np.diagonal(st.Q, axis1=1, axis2=2))
    bd = np.sqrt(np.diagonal(st.base_Q, axis1=1, axis2=2))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = st.Q / (d[:, :, None] * d[:, None, :])
        c = np.abs(corr)
        idx = np.arange(5)
        c[:, idx, idx] = 0.0
        max_corr = np.max(np.where(np.isnan(c), -np.inf, c), axis=(1, 2))  # as nanmax
    tpl.text('{"schema":' + dumps(SCHEMA) + ',"model":')
    tpl.strings([name_json(name) for name in prep.names])
    tpl.text(',"source":')
    tpl.strings(_json_of(prep.sources))
    tpl.text(f',"n":{st.n},"redundancy":{st.redundancy},"status":"ok","error":null,'
             '"units":')
    units: dict[tuple[str, str], str] = {}
    for pair in zip(prep.units, prep.weightings):
        if pair not in units:
            units[pair] = dumps(units_of(pair[0], pair[1], angle_unit))
    tpl.strings([units[pair] for pair in zip(prep.units, prep.weightings)])
    tpl.text(',"base":')
    tpl.number(prep.base)
    for key, col in (("x_d", 0), ("y_d", 1), ("z_d", 2)):
        tpl.text(("," if col else ',"centre":{') + f'"{key}":')
        tpl.number(st.centre[:, col])
    tpl.text(',"mode":' + dumps(st.centre_mode) + '},"m0":')
    m0_slot = tpl.number(st.m0)
    tpl.text(',"sigma0":{"value":')
    tpl.number(st.sigma0, like=m0_slot)
    tpl.text(',"source":' + dumps(st.sigma0_source) + '},"weighting":')
    tpl.strings(_json_of(prep.weightings))
    es = st.elements
    names, angles = es.names, es.angles
    tpl.text(',"element_set":' + dumps(es.name))
    slots: dict[tuple[int, str], int] = {}
    for which, x, dd in ((0, st.x, d), (1, st.base_x, bd)):
        tpl.text(',"elements":{' if which == 0 else ',"base_elements":{')
        std = dd * st.sigma0[:, None]
        for i, name in enumerate(names):
            k = f if name in angles else 1.0
            tpl.text(("," if i else "") + dumps(name) + ':{"value":')
            slots[which, name] = tpl.number(x[:, i] * k, like=slots.get((0, name)))
            tpl.text(',"std":')
            slots[which, name + "_std"] = tpl.number(
                std[:, i] * k, like=slots.get((0, name + "_std")))
            tpl.text("}")
        tpl.text("}")
    # the values to set on the projectors to clear the parallax: minus the
    # base-centred elements (the base_elements column's strings, negated)
    tpl.text(',"corrections":{')
    for i, name in enumerate(names):
        k = f if name in angles else 1.0
        tpl.text(("," if i else "") + dumps(name) + ":")
        tpl.negated(st.base_x[:, i] * k, slots[1, name])
    tpl.text("}")
    tpl.text(',"condition":')
    tpl.number(st.condition)
    tpl.text(',"max_correlation":')
    tpl.number(max_corr)
    tpl.text(',"warnings":')
    said: dict[tuple[str, ...], str] = {}
    tpl.strings([said[w] if w in said else said.setdefault(w, dumps(list(w)))
                 for w in model_warnings(st)])
    tpl.text(',"verdict":')
    done: dict[int, str] = {}
    tpl.strings([done[id(v)] if id(v) in done else done.setdefault(id(v), dumps(v))
                 for v in verdicts(st)])
    points = prep.point_array()
    pj = point_json(points) if residuals else None
    _statistics(tpl, st, points, pj)
    if residuals:
        assert pj is not None
        q_slots: dict[tuple[int, int], int] = {}
        for key, mat, shared in (("cofactor", st.Q, None), ("base_cofactor", st.base_Q, 2),
                                 ("correlation", corr, None)):
            tpl.text(f',"{key}":[')
            mine: dict[tuple[int, int], int] = {}
            for r in range(5):
                tpl.text(("," if r else "") + "[")
                for col in range(5):
                    if col:
                        tpl.text(",")
                    like = mine.get((col, r))  # symmetric
                    if like is None and shared is not None and r >= shared and col >= shared:
                        like = q_slots.get((r, col))  # the angle block is Q's
                    mine[r, col] = tpl.number(mat[:, r, col], like=like)
                tpl.text("]")
            tpl.text("]")
            if key == "cofactor":
                q_slots = mine
        tpl.text(',"residuals":[')
        kf = es.factors(f)
        rs = _ResidualColumns(st, kf, effects)
        named = _with_readings(pj, points)
        for j in range(st.n):
            tpl.text(("," if j else "") + '{"point":')
            tpl.strings(named[:, j])
            tpl.text(',"v":')
            tpl.number(st.v[:, j])
            tpl.text(',"weight":')
            tpl.number(prep.p[:, j])
            rs.write(tpl, j)
            tpl.text("}")
        tpl.text("]")
    if st.extras is not None:
        tpl.strings([_extra_json(e) for e in st.extras])
    tpl.text("}")
    return tpl.render()


def _with_readings(pj: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The residuals' point JSON, with ``,"reading":k`` after each reading of an id that
    a model holds more than once (``roorient.readings``)."""
    rows = np.flatnonzero(rows_with_repeats(points))
    if rows.size == 0:
        return pj
    out = pj.copy()
    for i in rows.tolist():
        for j, k in enumerate(reading_numbers(points[i].tolist())):
            if k:
                out[i, j] = f'{pj[i, j]},"reading":{k}'
    return out


def _json_of(values: tuple[Any, ...]) -> list[str]:
    """JSON of each value, each distinct value encoded once (sources, weightings)."""
    done: dict[Any, str] = {}
    return [done[v] if v in done else done.setdefault(v, dumps(v)) for v in values]


def _extra_json(extra: dict[str, Any] | None) -> str:
    """The snooping / IRLS fields, appended to the record (',"key":...' or nothing)."""
    if not extra:
        return ""
    return "," + dumps(clean(extra))[1:-1]


def _statistics(tpl: Template, st: SolvedStack, points: np.ndarray,
                pj: np.ndarray | None) -> None:
    """The "global_test" and "statistics" fields (``roorient.stats``)."""
    g = len(st)
    ss = st.stats
    f_dof = st.redundancy
    lv = st.levels
    rows = np.arange(g)
    tpl.text(',"global_test":')
    if st.a_priori and f_dof >= 1:
        sub = Template(g)
        sub.text('{"statistic":')
        sub.number(ss.statistic)
        sub.text(f',"dof":{f_dof},"alpha":{lv.alpha!r},"p_value":')
        sub.number(ss.p_value)
        sub.text(',"passed":')
        sub.strings(["true" if b else "false" for b in ss.passed.tolist()])
        sub.text(',"chi2_interval":[')
        sub.number(ss.chi2_lower)
        sub.text(",")
        sub.number(ss.chi2_upper)
        sub.text('],"m0_ratio":')
        sub.number(np.sqrt(ss.statistic / f_dof))
        sub.text(',"m0_ratio_interval":[')
        sub.number(np.sqrt(ss.chi2_lower / f_dof))
        sub.text(",")
        sub.number(np.sqrt(ss.chi2_upper / f_dof))
        sub.text('],"two_sided":true}')
        texts = sub.render()
        tested = np.isfinite(ss.statistic).tolist()
        tpl.strings([t if ok else "null" for t, ok in zip(texts, tested)])
    else:
        tpl.text("null")
    tpl.text(',"statistics":{"alpha":' + repr(lv.alpha) + ',"alpha0":' + repr(lv.alpha0)
             + ',"beta":' + repr(lv.beta) + ',"delta0":' + dumps(lv.delta0)
             + ',"test":' + dumps(ss.test) + ',"critical_value":')
    tpl.number(ss.critical)
    tpl.text(',"weak_r":' + dumps(WEAK_R) + ',"uncontrolled_r":' + dumps(UNCONTROLLED_R)
             + ',"largest":')
    # a point is named only when the tests can tell the points apart (locatable)
    has = (ss.largest >= 0) & ss.locatable
    k = np.maximum(ss.largest, 0)
    if pj is not None:
        largest = pj[rows, k]
    else:  # only the largest point of each model
        largest = point_json(points[rows, k][:, None])[:, 0]
    tpl.strings(np.where(has, largest, "null").tolist())
    tpl.text(',"largest_value":')
    tpl.number(np.where(ss.largest >= 0, ss.w[rows, k], np.nan))
    tpl.text(',"outliers":')
    tpl.strings([str(c) for c in np.count_nonzero(ss.outlier, axis=1).tolist()])
    tpl.text(',"locatable":')
    tpl.strings(["true" if b else "false" for b in ss.locatable.tolist()])
    tpl.text(',"note":')
    notes = ["null"] * g
    for i in range(g):
        if f_dof == 0 or (ss.test == "pope_tau" and f_dof < 2) or not ss.locatable[i]:
            obs, _ = split(ss, i, lv, f_dof)
            notes[i] = dumps(obs.note(st.prepared.point_ids(i)))
    tpl.strings(notes)
    tpl.text("}")


class _ResidualColumns:
    """The statistics fields of the residuals (as ``ObservationStats`` names them),
    prepared once per stack and written point by point."""

    def __init__(self, st: SolvedStack, kf: np.ndarray, effects: bool) -> None:
        ss = st.stats
        self.columns = [(f',"{key}":', getattr(ss, key)) for key in ("r", "w", "t", "blunder",
                                                                      "mdb", "external")]
        self.test = ',"test":' + dumps(ss.test) + ',"outlier":'
        self.outlier = ss.outlier
        largest = ((np.arange(st.n)[None, :] == ss.largest[:, None])
                   & ss.locatable[:, None])  # named only when locatable
        self.markers = (ss.outlier.astype(int) + 2 * largest + 4 * ss.uncontrolled
                        + 8 * (ss.weak & ~ss.uncontrolled) + 16 * ss.ties)
        self.effects = [(f',"{key}":{{', eff * kf) for key, eff in
                        zip(("mdb_effect", "mdb_effect_base"), ss.effects())] if effects else []
        self.names = [("," if e else "") + f'"{name}":'
                      for e, name in enumerate(st.elements.names)]

    def write(self, tpl: Template, j: int) -> None:
        for key, col in self.columns:
            tpl.text(key)
            tpl.number(col[:, j])
        tpl.text(self.test)
        tpl.strings(["true" if b else "false" for b in self.outlier[:, j].tolist()])
        tpl.text(',"markers":')
        tpl.strings([_MARKERS[c] for c in self.markers[:, j].tolist()])
        centred: list[int] = []
        for key, eff in self.effects:
            tpl.text(key)
            for e, name in enumerate(self.names):
                tpl.text(name)
                # the angles' effects are the same about the base (eq. (2)): formatted once
                slot = tpl.number(eff[:, j, e], like=centred[e] if len(centred) == 5 else None)
                if len(centred) < 5:
                    centred.append(slot)
            tpl.text("}")


def _marker_json(code: int) -> str:
    """The markers of ``ObservationStats.markers`` from their bits."""
    out = []
    if code & 1:
        out.append("outlier")
    if code & 2:
        out.append("largest")
    if code & 4:
        out.append("uncontrolled")
    elif code & 8:
        out.append("weak")
    if code & 16:
        out.append("indistinguishable")
    return dumps(out)


_MARKERS = [_marker_json(c) for c in range(32)]
