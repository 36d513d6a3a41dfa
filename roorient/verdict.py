"""The verdict of an adjusted model: one status and one line for the operator.

``status`` (in this order):

* ``blunder_suspected``: an observation's |w| (|tau|) is over its critical value.
  ``point`` names it only when the tests can tell the points apart
  (``locatable``); otherwise no point is named (with f = 1 every |w| is the
  same, so naming one would name a point at random).
* ``global_test_failed``: the global test (a priori sigma0) rejected the model
  and no single observation stands out (or none can be located).
* ``not_testable``: nothing can be tested (f = 0; or f = 1 without an a priori
  sigma0, where |tau| = 1 for every observation).
* ``accepted``: otherwise.

A repeated reading is named with its number (``3 #2``, ``roorient.readings``) in
``text``; ``point`` is the id.

The blunder's size is the estimated blunder -v/r of ``roorient.stats``, in a
readable unit (micrometres when the length unit is mm).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.adjustment.stacks import SolvedStack
from roorient.readings import label, reading_numbers

STATUSES = ("accepted", "blunder_suspected", "global_test_failed", "not_testable")

#: readable units of a length: (unit, factor from the length unit)
READABLE = {"mm": ("µm", 1000.0), "m": ("mm", 1000.0), "cm": ("mm", 10.0),
            "um": ("µm", 1.0), "µm": ("µm", 1.0)}


def readable_unit(unit: str) -> tuple[str, float]:
    """The unit residuals are printed in, and the factor from ``unit``."""
    return READABLE.get(unit, (unit, 1.0))


def size_text(value: float, unit: str) -> str:
    """``value`` (in ``unit``) with two significant digits in the readable unit."""
    ru, k = readable_unit(unit)
    v = abs(value) * k
    text = f"{v:.0f}" if v >= 10 else f"{v:.2g}"
    return f"{text} {ru}"


def status_codes(st: SolvedStack) -> tuple[np.ndarray, np.ndarray]:
    """(status index into STATUSES, the named observation or -1) of every model."""
    ss = st.stats
    g = len(st)
    f = st.redundancy
    outliers = np.any(ss.outlier, axis=1)
    named = np.where(ss.locatable & outliers, ss.largest, -1)
    code = np.zeros(g, dtype=int)
    testable = np.any(np.isfinite(ss.w), axis=1) | np.isfinite(ss.statistic)
    code[~testable | (f == 0)] = 3
    failed = np.isfinite(ss.statistic) & ~ss.passed
    code[failed] = 2
    code[outliers] = 1
    return code, named


def verdicts(st: SolvedStack) -> list[dict[str, Any]]:
    """The verdict of every model of ``st`` (plain Python, JSON-ready)."""
    code, named = status_codes(st)
    ss = st.stats
    f = st.redundancy
    prep = st.prepared
    accepted = {"status": "accepted", "point": None, "text": _accepted_text(st)}
    out: list[dict[str, Any]] = []
    for i, (c, k) in enumerate(zip(code.tolist(), named.tolist())):
        if c == 0:
            out.append(accepted)
            continue
        extra = st.extras[i] if st.extras is not None else None
        cleaned = extra is not None and ("snooping" in extra or "robust" in extra)
        point = None
        if c == 3:
            text = ("not testable: f = 0, no observation is checked" if f == 0 else
                    "not testable: f = 1 without an a priori sigma0; give --sigma0")
        elif c == 1 and k >= 0:
            ids = prep.point_ids(i)
            point = ids[k]
            reading = reading_numbers(ids)[k] if ids.count(point) > 1 else 0
            size = size_text(float(ss.blunder[i, k]), prep.units[i])
            text = f"blunder suspected at {label(point, reading)}, about {size}"
            if not cleaned:
                text += "; rerun with --snoop"
        elif c == 1:
            text = _unlocated(f)
        else:
            ratio = float(np.sqrt(ss.statistic[i] / f))
            text = f"global test failed: m0/σ0 = {ratio:.3g}"
            if ratio < 1:
                text += "; m0 is far below σ0: check σ0"
            elif not ss.locatable[i]:
                text += ("; the cause cannot be located with f = 1" if f == 1 else
                         "; the cause cannot be located (tied test values)")
            else:
                text += "; check σ0 (1 when a sigma column is right) and the data"
        out.append({"status": STATUSES[c], "point": point, "text": text})
    return out


def _unlocated(f: int) -> str:
    if f == 1:
        return "a blunder is present but cannot be located with f = 1"
    return "a blunder is present but cannot be located (tied test values)"


def _accepted_text(st: SolvedStack) -> str:
    return "accepted" if st.a_priori else "accepted (no global test without --sigma0)"
