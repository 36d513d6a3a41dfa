"""Iterative data snooping of the fiducial fits (``roorient.interior.transform``): the
photos still snooping are one stack each round."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from roorient.errors import ModelError
from roorient.interior.transform import InteriorResult, PhotoMarks, fit_stack, photo_marks


def snoop_interior(u: Any, v: Any, x: Any, y: Any, *, fiducials: Any = None,
                   lines: tuple[int, ...] = (), photo: str = "photo",
                   source: str | None = None, **kw: Any) -> InteriorResult:
    """Iterative data snooping of one photo (``snoop_stack``); raises ModelError."""
    res = snoop_stack([photo_marks(u, v, x, y, fiducials=fiducials, photo=photo,
                                   source=source, lines=lines)], **kw)[0]
    if isinstance(res, ModelError):
        raise res
    return res


def snoop_stack(marks: list[PhotoMarks], **kw: Any) -> list[InteriorResult | ModelError]:
    """Iterative data snooping of every photo: remove the fiducial of the largest test value
    over the critical one (both its coordinates), fit again, until none is; the redundancy
    is kept >= 2.  The removed fiducials, with their test values, are ``rejected``.  Each
    round fits the photos still snooping as one ``fit_stack``."""
    out: list[InteriorResult | ModelError | None] = [None] * len(marks)
    keep = [np.ones(len(m.u), bool) for m in marks]
    rejected: list[list[dict[str, Any]]] = [[] for _ in marks]
    pending = list(range(len(marks)))
    while pending:
        subs = []
        for i in pending:
            m, sel = marks[i], np.flatnonzero(keep[i])
            subs.append(PhotoMarks(m.photo, tuple(m.fiducials[j] for j in sel), m.u[sel],
                                   m.v[sel], m.x[sel], m.y[sel], m.source,
                                   tuple(m.lines[j] for j in sel) if m.lines else ()))
        nxt = []
        for i, res in zip(pending, fit_stack(subs, **kw)):
            if isinstance(res, ModelError):
                out[i] = res
                continue
            kk = res.stats.largest
            if kk < 0 or not res.stats.outlier[kk] or res.redundancy - 2 < 2:
                out[i] = replace(res, rejected=tuple(rejected[i]))
                continue
            m = marks[i]
            j = int(np.flatnonzero(keep[i])[kk // 2])
            rejected[i].append({"fiducial": m.fiducials[j],
                                "line": m.lines[j] if m.lines else None,
                                "axis": "xy"[kk % 2], "test": res.stats.test,
                                "value": float(res.stats.w[kk]),
                                "critical": res.stats.critical})
            keep[i][j] = False
            nxt.append(i)
        pending = nxt
    return [r for r in out if r is not None]
