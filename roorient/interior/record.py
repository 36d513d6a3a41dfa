"""The record of an interior orientation (schema ``roorient/interior/1``)."""

from __future__ import annotations

import json
import math
from importlib import resources
from typing import Any

import numpy as np

from roorient.interior.transform import SCHEMA, TRANSFORMS, InteriorResult
from roorient.record import clean
from roorient.units import angle_factor

CONVENTION = {
    "measured": "u, v: the marks as measured (comparator or pixel units)",
    "fiducial": "x, y: the calibrated fiducial system, mm",
    "residual": "v = fitted - calibrated, mm",
    "observations": "x1, y1, x2, y2, ... (the x and y of every fiducial)",
}


def record_schema() -> dict[str, Any]:
    """The shipped JSON Schema of the record."""
    text = resources.files("roorient.schemas").joinpath("interior-record.json").read_text()
    schema: dict[str, Any] = json.loads(text)
    return schema


def to_dict(res: InteriorResult, angle_unit: str = "rad",
            residuals: bool = True) -> dict[str, Any]:
    """The JSON record of one photo (already JSON-clean: NaN -> null)."""
    names = TRANSFORMS[res.transform]
    std = res.std
    fac = angle_factor(angle_unit)
    der = res.derived()
    for key in ("rotation", "non_orthogonality"):
        der[key] = der[key] * fac
    st = res.stats
    n = len(res.fiducials)
    cov = None if res.cov is None else [_floats(row) for row in res.cov]
    # built JSON-clean (NaN/inf -> None) part by part: clean() only where numpy may hide
    rec: dict[str, Any] = {
        "schema": SCHEMA, "photo": res.photo, "source": res.source, "status": "ok", "error": None,
        "transform": res.transform, "n": n, "redundancy": int(res.redundancy),
        "parameters": {k: {"value": _f(res.params[i]), "std": _f(std[i])}
                       for i, k in enumerate(names)},
        "derived": clean(der),
        "s0": _f(res.s0),
        "rmse": {"x": _f(np.sqrt(np.mean(res.vx ** 2))), "y": _f(np.sqrt(np.mean(res.vy ** 2)))},
        "weighting": ({"sigma_fiducial": _f(res.sigma_fiducial),
                       "sigma_measured": _f(res.sigma_measured)} if res.weighted else None),
        "sigma0": {"value": _f(res.sigma0), "source": "a priori" if res.sigma0 is not None
                   else ("s0" if res.s0 is not None else None)},
        "std_from": res.std_from,
        "iterations": int(res.iterations),
        "statistics": clean({
            **st.critical_values(),
            "global_test": res.global_test.to_dict() if res.global_test is not None else None,
            "outliers": res.outliers,
            "largest": res.largest,
            "rejected": list(res.rejected),
            "note": st.note(tuple(f"{f}.{a}" for f in res.fiducials for a in "xy")),
        }),
        "units": {"measured": "measured (comparator or pixel) units", "fiducial": "mm",
                  "angle": angle_unit,
                  "s0": "ratio to the sigmas" if res.weighted else "mm"},
        "convention": dict(CONVENTION),
    }
    if residuals:
        rec["residuals"] = _rows(res)
        rec["covariance"] = {"order": list(names), "matrix": cov}
    return rec


def _floats(arr: np.ndarray) -> list[float | None]:
    """Plain floats of an array, None for NaN/inf."""
    return arr.tolist() if np.all(np.isfinite(arr)) else [_f(v) for v in arr.tolist()]


def _f(x: Any) -> float | None:
    """A plain float, None for None and for NaN/inf (JSON's null)."""
    if x is None:
        return None
    v = float(x)
    return v if math.isfinite(v) else None


def _rows(res: InteriorResult) -> list[dict[str, Any]]:
    """One row per fiducial, already JSON-clean (NaN/inf -> None)."""
    st = res.stats
    cols = {name: _floats(arr) for name, arr in (
        ("r", st.r), ("w", st.w), ("mdb", st.mdb), ("u", res.u), ("v", res.v), ("x", res.x),
        ("y", res.y), ("vx", res.vx), ("vy", res.vy))}
    out = st.outlier.tolist()
    rows = []
    for i, fid in enumerate(res.fiducials):
        row: dict[str, Any] = {
            "fiducial": fid, "line": int(res.lines[i]) if i < len(res.lines) else None,
            "u": cols["u"][i], "v": cols["v"][i], "x": cols["x"][i], "y": cols["y"][i],
            "vx": cols["vx"][i], "vy": cols["vy"][i],
            "outlier": bool(out[2 * i] or out[2 * i + 1]),
        }
        for axis, j in (("x", 2 * i), ("y", 2 * i + 1)):
            row[f"r_{axis}"] = cols["r"][j]
            row[f"w_{axis}"] = cols["w"][j]
            row[f"mdb_{axis}"] = cols["mdb"][j]
            row[f"markers_{axis}"] = st.markers(j)
        rows.append(row)
    return rows
