"""Fast JSON text of adjust records, formatted from the stacked arrays of a batch.

``AdjustmentResult.to_dict()`` + ``json.dumps`` is the reference layout.  For
a ``roorient.adjustment.batch.Stack`` (many models of equal N) this module fills one
``%``-template per stack with the numbers of each model (``%r`` of a Python
float is what ``json.dumps`` writes), which avoids building a dict per model.

The renderer checks itself: the first model of every stack is also rendered
through the reference (``api`` on that model alone, ``to_dict``); when the two
differ (for instance because the record gained fields this module does not
know), it switches to the reference for the rest of the run.  A model whose
numbers are not all finite is rendered through the reference (NaN -> null).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from roorient.adjustment.stream import AdjustOptions
from roorient.adjustment.batch import Chunk, Stack
from roorient.model import ANGLES, ELEMENTS
from roorient.result import M0_UNIT, SCHEMA
from roorient.units import angle_factor

#: models formatted at a time (full records hold hundreds of numbers each)
FULL_SLICE = 256
LEAN_SLICE = 8192


def _js(value: Any) -> str:
    return json.dumps(value, allow_nan=False, ensure_ascii=False, separators=(",", ":"))


class Renderer:
    """Records of a chunk stream as JSON text (one line each), in input order."""

    def __init__(self, options: AdjustOptions, angle_unit: str = "rad",
                 residuals: bool = True, exact: bool = False) -> None:
        self.options = options
        self.angle_unit = angle_unit
        self.residuals = residuals
        self.exact = exact  # True: every record through to_dict (the reference)
        self.mismatch: str | None = None

    def chunk_records(self, chunk: Chunk) -> list[tuple[str, dict[str, Any] | None, bool]]:
        """(json text, the record dict when it was built anyway, ok) for each model."""
        out = []
        for e, (text, rec) in zip(chunk.entries, self.records(chunk)):
            ok = rec["status"] == "ok" if rec is not None else isinstance(e, tuple)
            out.append((text, rec, ok))
        return out

    def records(self, chunk: Chunk) -> Iterator[tuple[str, dict[str, Any] | None]]:
        """(json text, the record dict when it was built anyway) for each model."""
        texts: dict[int, list[str] | list[dict[str, Any]]] = {}
        for st in chunk.stacks:
            texts[id(st)] = self._stack(st)
        for e in chunk.entries:
            if isinstance(e, tuple):
                got = texts[id(e[0])][e[1]]
                if isinstance(got, dict):
                    yield _js(got), got
                else:
                    yield got, None
            else:
                rec = e.to_dict(angle_unit=self.angle_unit, residuals=self.residuals)
                yield _js(rec), rec

    def _stack(self, st: Stack) -> list[str] | list[dict[str, Any]]:
        if not self.exact:
            fast = self._sliced(st)
            ref = st.reference(0, self.options).to_dict(angle_unit=self.angle_unit,
                                                           residuals=self.residuals)
            why = _differs(json.loads(fast[0]), json.loads(_js(ref)))
            if why is None:
                return fast
            self.exact = True
            self.mismatch = why
        return [r.to_dict(angle_unit=self.angle_unit, residuals=self.residuals)
                for r in st.results(self.options)]

    def _sliced(self, st: Stack) -> list[str]:
        """Full records hold hundreds of numbers each: format them a few hundred models
        at a time, so that memory stays small whatever the chunk."""
        step = FULL_SLICE if self.residuals else LEAN_SLICE
        if len(st) <= step:
            return self._format(st)
        out: list[str] = []
        for lo in range(0, len(st), step):
            out.extend(self._format(st.rows(lo, min(lo + step, len(st)))))
        return out

    # -- the templates ------------------------------------------------------------------
    def _format(self, st: Stack) -> list[str]:
        g = len(st)
        f = angle_factor(self.angle_unit)
        tpl = _Template(g)
        d = np.sqrt(np.diagonal(st.Q, axis1=1, axis2=2))
        bd = np.sqrt(np.diagonal(st.base_Q, axis1=1, axis2=2))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = st.Q / (d[:, :, None] * d[:, None, :])
            c = np.abs(corr)
            idx = np.arange(5)
            c[:, idx, idx] = 0.0
            max_corr = np.max(c, axis=(1, 2))  # NaN rows go to the reference below
        tpl.text('{"schema":' + _js(SCHEMA) + ',"model":')
        tpl.strings([_name_json(name) for name in st.names])
        tpl.text(',"source":' + _js(st.source)
                 + f',"n":{st.n},"redundancy":{st.redundancy},"status":"ok","error":null,'
                 + '"units":' + _js({
                     "length": st.unit, "angle": self.angle_unit,
                     "cofactor": "lengths and radians (unit weight)",
                     "m0": st.unit if st.weighting == "unit" else M0_UNIT[st.weighting],
                 }) + ',"base":')
        tpl.number(st.base)
        for key, col in (("x_d", 0), ("y_d", 1), ("z_d", 2)):
            tpl.text(("," if col else ',"centre":{') + f'"{key}":')
            tpl.number(st.centre[:, col])
        tpl.text(',"mode":' + _js(st.centre_mode) + '},"m0":')
        m0_slot = tpl.number(st.m0) if st.m0 is not None else tpl.text("null")
        tpl.text(',"sigma0":{"value":')
        if st.sigma0 is not None:
            tpl.number(st.sigma0, like=m0_slot)
        else:
            tpl.text("null")
        tpl.text(',"source":' + _js(st.sigma0_source) + '},"weighting":' + _js(st.weighting))
        slots: dict[tuple[int, str], int] = {}
        for which, x, dd in ((0, st.x, d), (1, st.base_x, bd)):
            tpl.text(',"elements":{' if which == 0 else ',"base_elements":{')
            std = None if st.sigma0 is None else dd * st.sigma0[:, None]
            for i, name in enumerate(ELEMENTS):
                k = f if name in ANGLES else 1.0
                tpl.text(("," if i else "") + _js(name) + ':{"value":')
                slots[which, name] = tpl.number(x[:, i] * k, like=slots.get((0, name)))
                tpl.text(',"std":')
                if std is None:
                    tpl.text("null")
                else:
                    slots[which, name + "_std"] = tpl.number(
                        std[:, i] * k, like=slots.get((0, name + "_std")))
                tpl.text("}")
            tpl.text("}")
        warnings: list[str] = []
        f_dof = st.redundancy
        if f_dof == 0:
            warnings = ["N = 5: exact solution, no redundancy; m0 is not defined"]
        elif f_dof <= 2 and self.options.sigma0 is not None:
            warnings = [f"f = {f_dof}: the global test has little power with so few "
                        "redundant observations"]
        tpl.text(',"condition":')
        tpl.number(st.condition)
        tpl.text(',"max_correlation":')
        tpl.number(max_corr)
        tpl.text(',"warnings":' + _js(warnings))
        ss = st.stats
        pj: np.ndarray | None = None
        if ss is not None:
            if self.residuals:
                pj = _point_json(st.points_of(), g, st.n)
            self._statistics(tpl, st, ss, pj)
        if self.residuals:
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
            if pj is None:
                pj = _point_json(st.points_of(), g, st.n)
            kf = np.array([f if name in ANGLES else 1.0 for name in ELEMENTS])
            for j in range(st.n):
                tpl.text(("," if j else "") + '{"point":')
                tpl.strings(pj[:, j])
                tpl.text(',"v":')
                tpl.number(st.v[:, j])
                tpl.text(',"weight":')
                tpl.number(st.p[:, j])
                if ss is not None:
                    self._residual_stats(tpl, ss, j, kf)
                tpl.text("}")
            tpl.text("]")
        tpl.text("}")
        out = tpl.render()
        for i in np.flatnonzero(~tpl.finite).tolist():
            out[i] = _js(st.reference(i, self.options).to_dict(
                angle_unit=self.angle_unit, residuals=self.residuals))
        return out


    def _statistics(self, tpl: _Template, st: Stack, ss: Any, pj: np.ndarray | None) -> None:
        """The "global_test" and "statistics" fields (``roorient.stats``)."""
        g = len(st)
        f_dof = st.redundancy
        lv = st.levels
        assert lv is not None
        rows = np.arange(g)
        tpl.text(',"global_test":')
        if self.options.sigma0 is not None and f_dof >= 1:
            tpl.text('{"statistic":')
            tpl.number(ss.statistic)
            tpl.text(f',"dof":{f_dof},"alpha":{lv.alpha!r},"p_value":')
            tpl.number(ss.p_value)
            tpl.text(',"passed":')
            tpl.strings(["true" if b else "false" for b in ss.passed.tolist()])
            tpl.text(',"chi2_interval":[')
            tpl.number(ss.chi2_lower)
            tpl.text(",")
            tpl.number(ss.chi2_upper)
            tpl.text('],"m0_ratio":')
            tpl.number(np.sqrt(ss.statistic / f_dof))
            tpl.text(',"m0_ratio_interval":[')
            tpl.number(np.sqrt(ss.chi2_lower / f_dof))
            tpl.text(",")
            tpl.number(np.sqrt(ss.chi2_upper / f_dof))
            tpl.text('],"two_sided":true}')
        else:
            tpl.text("null")
        from roorient.stats import UNCONTROLLED_R, WEAK_R, split

        tpl.text(',"statistics":{"alpha":' + repr(lv.alpha) + ',"alpha0":' + repr(lv.alpha0)
                 + ',"beta":' + repr(lv.beta) + ',"delta0":' + _js(lv.delta0)
                 + ',"test":' + _js(ss.test) + ',"critical_value":')
        tpl.number(ss.critical, nullable=True)
        tpl.text(',"weak_r":' + _js(WEAK_R) + ',"uncontrolled_r":' + _js(UNCONTROLLED_R)
                 + ',"largest":')
        has = ss.largest >= 0
        k = np.maximum(ss.largest, 0)
        if pj is not None:
            largest = pj[rows, k]
        else:  # only the largest point of each model
            pts = st.points_of()
            picked = None if pts is None else pts[rows, k]
            largest = _point_json(None if picked is None else picked[:, None], g, 1)[:, 0]
            if pts is None:
                largest = np.array([_js(str(i + 1)) for i in k.tolist()], dtype=object)
        tpl.strings(np.where(has, largest, "null").tolist())
        tpl.text(',"largest_value":')
        tpl.number(np.where(has, ss.w[rows, k], np.nan), nullable=True)
        tpl.text(',"outliers":')
        tpl.strings([str(c) for c in np.count_nonzero(ss.outlier, axis=1).tolist()])
        tpl.text(',"locatable":')
        tpl.strings(["true" if b else "false" for b in ss.locatable.tolist()])
        tpl.text(',"note":')
        notes = ["null"] * g
        for i in range(g):
            if f_dof == 0 or (ss.test == "pope_tau" and f_dof < 2) or not ss.locatable[i]:
                obs, _ = split(ss, i, lv, f_dof)
                notes[i] = _js(obs.note(st.model_of(i).points))
        tpl.strings(notes)
        tpl.text("}")

    @staticmethod
    def _residual_stats(tpl: _Template, ss: Any, j: int, kf: np.ndarray) -> None:
        """The statistics fields of residual j (``ObservationStats.residual_records``)."""
        from roorient.model import ELEMENTS as names

        for key in ("r", "w", "t", "blunder", "mdb"):
            tpl.text(f',"{key}":')
            tpl.number(getattr(ss, key)[:, j], nullable=True)
        tpl.text(',"test":' + _js(ss.test) + ',"outlier":')
        tpl.strings(["true" if b else "false" for b in ss.outlier[:, j].tolist()])
        tpl.text(',"markers":')
        code = (ss.outlier[:, j].astype(int) + 2 * (ss.largest == j)
                + 4 * ss.uncontrolled[:, j] + 8 * (ss.weak[:, j] & ~ss.uncontrolled[:, j])
                + 16 * ss.ties[:, j])
        tpl.strings([_MARKERS[c] for c in code.tolist()])
        for key, eff in (("mdb_effect", ss.effect), ("mdb_effect_base", ss.base_effect)):
            tpl.text(f',"{key}":{{')
            for e, name in enumerate(names):
                tpl.text(("," if e else "") + f'"{name}":')
                tpl.number(eff[:, j, e] * kf[e], nullable=True)
            tpl.text("}")


def _marker_json(code: int) -> str:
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
    return _js(out)


_MARKERS = [_marker_json(c) for c in range(32)]


class _Template:
    """A %-template with one slot per distinct column of values.

    A column whose values are all equal is written into the template once; a
    column equal to an earlier one (``like``) reuses that column's strings.
    """

    def __init__(self, g: int) -> None:
        self.g = g
        self.parts: list[str] = []
        self.columns: list[Any] = []  # per slot: list of strings (g,)
        self.slot_of_part: list[int] = []
        self.arrays: dict[int, np.ndarray] = {}
        self.finite = np.ones(g, dtype=bool)
        self._text: list[str] = []

    def text(self, s: str) -> int:
        self._text.append(s.replace("%", "%%"))
        return -1

    def _flush(self) -> None:
        self.parts.append("".join(self._text))
        self._text = []

    def strings(self, col: Any) -> int:
        col = list(col)
        if col and all(c == col[0] for c in col):
            self._text.append(str(col[0]).replace("%", "%%"))
            return -1
        return self._slot(col)

    def _slot(self, col: list[str]) -> int:
        self._flush()
        self.columns.append(col)
        self.slot_of_part.append(len(self.columns) - 1)
        return len(self.columns) - 1

    def number(self, arr: np.ndarray, like: int | None = None, nullable: bool = False) -> int:
        """A column of floats; ``nullable``: non-finite values are written as null (as
        ``roorient.result.clean`` does), else such a row goes to the reference."""
        arr = np.asarray(arr, dtype=float)
        if nullable:
            ok = np.isfinite(arr)
            if not ok.all():
                if not ok.any():
                    self._text.append("null")
                    return -1
                return self._slot([repr(v) if good else "null"
                                   for v, good in zip(arr.tolist(), ok.tolist())])
        self.finite &= np.isfinite(arr)
        if like is not None and like >= 0 and like in self.arrays \
                and np.array_equal(self.arrays[like], arr):
            self._flush()
            self.slot_of_part.append(like)
            return like
        if arr.size and np.all(arr == arr[0]) and math.isfinite(float(arr[0])):
            self._text.append(repr(float(arr[0])))
            return -1
        slot = self._slot(list(map(repr, arr.tolist())))
        self.arrays[slot] = arr
        return slot

    def render(self) -> list[str]:
        self._flush()
        head = self.parts[0]
        template = head + "".join("%s" + p for p in self.parts[1:])
        if not self.slot_of_part:
            return [template % ()] * self.g
        cols = [self.columns[s] for s in self.slot_of_part]
        return [template % row for row in zip(*cols)]


_PLAIN = __import__("re").compile(r"[A-Za-z0-9_.:/+\-]*\Z")


def _name_json(name: str) -> str:
    """json.dumps of a model id, quickly for the usual plain ids."""
    return f'"{name}"' if _PLAIN.match(name) else _js(name)


def _point_json(points: np.ndarray | None, g: int, n: int) -> np.ndarray:
    """JSON strings of the point ids, shape (g, n)."""
    if points is None:
        one = np.array([_js(str(i + 1)) for i in range(n)], dtype=object)
        return np.broadcast_to(one, (g, n))
    if points.dtype.kind == "S":
        flat = points.ravel()
        uniq, inv = np.unique(flat, return_inverse=True)
        quoted = np.array([_js(u.decode("ascii")) for u in uniq.tolist()], dtype=object)
        return quoted[inv].reshape(g, n)
    return np.array([[_js(str(p)) for p in row] for row in points.tolist()],
                    dtype=object).reshape(g, n)


def _differs(a: Any, b: Any, path: str = "") -> str | None:
    """Where two records differ beyond rounding (None when they agree)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if list(a) != list(b):
            return f"{path}: keys {sorted(set(a) ^ set(b))}"
        for key in a:
            why = _differs(a[key], b[key], f"{path}.{key}")
            if why:
                return why
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: lengths {len(a)} and {len(b)}"
        for i, (u, v) in enumerate(zip(a, b)):
            why = _differs(u, v, f"{path}[{i}]")
            if why:
                return why
        return None
    if isinstance(a, float) and isinstance(b, float):
        if math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-15):
            return None
        return f"{path}: {a!r} and {b!r}"
    if type(a) is not type(b) or a != b:
        return f"{path}: {a!r} and {b!r}"
    return None
