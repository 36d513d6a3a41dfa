"""The strip summary of a batch (``roorient adjust --summary``).

Built from adjust records (the dicts of ``to_dict()``), one row per model:
model, source, status, N, m0, the five base-centred elements (``base_elements``:
rotation about the right projection centre, which stays put from model to model,
so the values compare along a strip; in the records' angle unit; with
``--elements independent`` the five independent elements dkappa1 .. domega2, which
already turn about the projection centres, ``roorient.elements``), the worst
test value and the flags.  Then the strip-wide distribution of m0 and of each
element over the adjusted models: count, median, MAD, the robust sigma
1.4826 MAD, percentiles 5/25/75/95, min and max.

A model's m0 *stands out* when its robust z score,

    z = (m0 - median(m0)) / (1.4826 MAD(m0)),

exceeds ``Z_LIMIT`` = 3.5 in absolute value (Iglewicz and Hoaglin's modified
z score; 1.4826 MAD estimates sigma for normal data, and 3.5 flags about
0.05 % of normal data).  m0 values are compared as they are, so compare
models measured with the same weighting.  With fewer than 5 models, or MAD
= 0, no model is flagged.

The worst test value is the largest |w| of the model (Baarda's w with an a
priori sigma0, else Pope's tau; ``roorient.stats``), read from the record's
``statistics.largest_value`` or, failing that, from ``residuals[].w``; None
when the record has no test values (f < 2 without sigma0, or N = 5).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roorient.elements import element_set

SCHEMA = "roorient/strip-summary/1"
Z_LIMIT = 3.5
MAD_SIGMA = 1.4826
PERCENTILES = (5, 25, 75, 95)
#: the frame of the summary's elements (the records' ``base_elements``), per element set
FRAME = {"dependent": "base-centred", "independent": "projection centres"}


def worst_test(rec: dict[str, Any]) -> tuple[float | None, str | None, str | None]:
    """(largest |w|, its point, the test's name) of a record, if it carries the tests:
    from ``statistics.largest_value`` / ``largest`` / ``test`` (lean records too), else
    from the residuals' ``w``."""
    st = rec.get("statistics")
    if isinstance(st, dict) and isinstance(st.get("largest_value"), (int, float)):
        return abs(float(st["largest_value"])), st.get("largest"), st.get("test")
    best: float | None = None
    point = test = None
    for r in rec.get("residuals") or []:
        w = r.get("w")
        if isinstance(w, (int, float)) and (best is None or abs(w) > best):
            best, point, test = abs(float(w)), r.get("point"), r.get("test")
    return best, point, test


def flags_of(rec: dict[str, Any]) -> list[str]:
    """Flags of one record (the m0 flag is added by ``Summary``)."""
    out: list[str] = []
    if rec.get("status") != "ok":
        out.append("failed")
        return out
    if rec.get("redundancy") == 0:
        out.append("no redundancy")
    gt = rec.get("global_test")
    if isinstance(gt, dict) and gt.get("passed") is False:
        out.append("global test failed")
    st = rec.get("statistics")
    if (isinstance(st, dict) and (st.get("outliers") or 0) > 0) or any(
            r.get("outlier") is True for r in rec.get("residuals") or []):
        out.append("outlier")
    if rec.get("warnings"):
        out.append("warnings")
    return out


@dataclass
class Summary:
    """Accumulates rows; ``result()`` gives the summary document."""

    angle_unit: str = "rad"
    #: the element set of the records (``--elements``): its names are the row's columns
    elements: str = "dependent"
    rows: list[dict[str, Any]] = field(default_factory=list)

    @property
    def names(self) -> tuple[str, ...]:
        return element_set(self.elements).names

    def add(self, rec: dict[str, Any]) -> None:
        worst, point, test = worst_test(rec)
        els = rec.get("base_elements") or {}
        self.rows.append({
            "model": rec.get("model"), "source": rec.get("source"),
            "status": rec.get("status"), "n": rec.get("n"), "m0": rec.get("m0"),
            "length_unit": (rec.get("units") or {}).get("length"),
            "m0_unit": (rec.get("units") or {}).get("m0"),
            **{name: (els.get(name) or {}).get("value") for name in self.names},
            "worst_test": worst, "worst_point": point, "test": test,
            "robust_z_m0": None, "flags": flags_of(rec),
            "error": rec.get("error"),
        })

    def extend(self, records: Iterable[dict[str, Any]]) -> None:
        for rec in records:
            self.add(rec)

    def result(self) -> dict[str, Any]:
        ok = [r for r in self.rows if r["status"] == "ok"]
        strip: dict[str, Any] = {
            "models": len(self.rows), "adjusted": len(ok), "failed": len(self.rows) - len(ok),
            "angle_unit": self.angle_unit, "elements_frame": FRAME[self.elements],
            "element_set": self.elements,
            "outlier_rule": f"|m0 - median| / ({MAD_SIGMA} MAD) > {Z_LIMIT}",
        }
        m0_rows = [r for r in ok if r["m0"] is not None]
        m0 = np.array([r["m0"] for r in m0_rows], dtype=float)
        strip["m0"] = distribution(m0)
        strip["elements"] = {
            name: distribution(np.array([r[name] for r in ok if r[name] is not None], float))
            for name in self.names
        }
        outliers: list[dict[str, Any]] = []
        if m0.size >= 5:
            med = float(np.median(m0))
            mad = float(np.median(np.abs(m0 - med)))
            if mad > 0:
                z = (m0 - med) / (MAD_SIGMA * mad)
                for r, zi in zip(m0_rows, z.tolist()):
                    r["robust_z_m0"] = zi
                    if abs(zi) > Z_LIMIT:
                        r["flags"].append("m0 stands out")
                        outliers.append({"model": r["model"], "source": r["source"],
                                         "m0": r["m0"], "robust_z": zi})
        strip["m0_outliers"] = outliers
        return {"schema": SCHEMA, "models": self.rows, "strip": strip}


def distribution(values: np.ndarray) -> dict[str, Any]:
    """Count, median, MAD, robust sigma, percentiles, min, max (None when empty)."""
    if values.size == 0:
        return {"count": 0, "median": None, "mad": None, "robust_sigma": None,
                **{f"p{p}": None for p in PERCENTILES}, "min": None, "max": None}
    med = float(np.median(values))
    mad = float(np.median(np.abs(values - med)))
    pct = np.percentile(values, PERCENTILES)
    return {"count": int(values.size), "median": med, "mad": mad,
            "robust_sigma": MAD_SIGMA * mad,
            **{f"p{p}": float(v) for p, v in zip(PERCENTILES, pct)},
            "min": float(values.min()), "max": float(values.max())}
