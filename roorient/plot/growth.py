"""What the strip-growth picture shows, as plain numpy (no matplotlib here).

``growth_view`` reads one ``roorient design --strip K`` record (schema
roorient/design-strip/1): per photo 2..K+1, k = the number of models from the first
photo, the predicted std of its projection centre (sX, sY, sZ, in ``units.length`` at
model scale) and of its rotation (somega, sphi, skappa, in ``units.angle``).
``power_law`` gives the reference lines of successive connection drawn beside them:
y_1 k^p through the first value (p = 1.5 for the height, 0.5 for the rotations).
A record that is not a design --strip record raises ``InputError`` (one line).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.errors import InputError

SCHEMA = "roorient/design-strip/1"
CENTRE = ("sX", "sY", "sZ")
ROTATION = ("somega", "sphi", "skappa")


@dataclass(frozen=True)
class GrowthView:
    """One layout's predicted growth along a strip."""

    layout: str
    n: int
    sigma0: float
    length_unit: str
    angle_unit: str
    k: np.ndarray  # (K,) models from the first photo
    centre: dict[str, np.ndarray]  # sX, sY, sZ: (K,)
    rotation: dict[str, np.ndarray]  # somega, sphi, skappa: (K,)
    target: float | None = None
    name: str | None = None  # a measured strip's label (a strip record), else "N = n"
    #: a strip record's photos 1..K+1: ids, centres (X, Y, Z) and their std (sX, sY, sZ;
    #: 0 for the first photo, which defines the frame); None for a prediction
    photos: tuple[str, ...] = ()
    centres: np.ndarray | None = None
    centre_std: np.ndarray | None = None

    @property
    def label(self) -> str:
        return self.name or f"N = {self.n}"


def _number(value: Any, where: str, source: str | None, line: int | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise InputError(f"{where} is {value!r}; expected a number (roorient design --strip "
                         "--format json)", source=source, line=line)
    return float(value)


def growth_view(doc: Mapping[str, Any], *, source: str | None = None,
                line: int | None = None) -> GrowthView:
    """A ``GrowthView`` of a design --strip record (checked field by field)."""
    if doc.get("schema") != SCHEMA:
        raise InputError(f"schema is {doc.get('schema')!r}; expected {SCHEMA!r}",
                         source=source, line=line)
    rows = doc.get("photos")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise InputError("photos holds no rows; expected the output of roorient design "
                         "--strip K --format json", source=source, line=line)
    raw_units = doc.get("units")
    units: Mapping[str, Any] = raw_units if isinstance(raw_units, dict) else {}
    k = np.array([_number(r.get("models"), f"photos[{i}].models", source, line)
                  for i, r in enumerate(rows)])
    cols = {}
    for name in (*CENTRE, *ROTATION):
        cols[name] = np.array([_number(r.get(name), f"photos[{i}].{name}", source, line)
                               for i, r in enumerate(rows)])
    tg = doc.get("target")
    target = None
    if isinstance(tg, dict) and tg.get("value") is not None:
        target = _number(tg["value"], "target.value", source, line)
    n = doc.get("n")
    return GrowthView(str(doc.get("layout", "?")), int(n) if isinstance(n, int) else 0,
                      _number(doc.get("sigma0"), "sigma0", source, line),
                      str(units.get("length", "")), str(units.get("angle", "")), k,
                      {c: cols[c] for c in CENTRE}, {c: cols[c] for c in ROTATION}, target)


STRIP_SCHEMA = "roorient/strip/1"


def strip_growth_view(doc: Mapping[str, Any], *, source: str | None = None,
                      line: int | None = None) -> GrowthView:
    """The std along a strip as oriented (a ``roorient strip`` record, roorient/strip/1):
    photos 2..K+1 at k = 1..K models from the first photo, drawn beside design --strip's
    prediction when both are given."""
    rows = doc.get("photos")
    if not isinstance(rows, list) or len(rows) < 2 or not all(isinstance(r, dict)
                                                              for r in rows):
        raise InputError("photos holds fewer than 2 rows; expected the output of roorient "
                         "strip --format json", source=source, line=line)
    rows = rows[1:]  # the first photo defines the strip's frame: std 0
    cols = {}
    for name in (*CENTRE, *ROTATION):
        cols[name] = np.array([_number(r.get(name), f"photos[{i + 1}].{name}", source, line)
                               for i, r in enumerate(rows)])
    raw_units = doc.get("units")
    units: Mapping[str, Any] = raw_units if isinstance(raw_units, dict) else {}
    s0 = doc.get("sigma0")
    sigma0 = _number(s0.get("value") if isinstance(s0, dict) else s0, "sigma0", source, line)
    every = doc["photos"]
    xyz = np.array([[_number(r.get(c), f"photos[{i}].{c}", source, line) for c in "XYZ"]
                    for i, r in enumerate(every)])
    std = np.vstack([np.zeros((1, 3)), np.column_stack([cols[c] for c in CENTRE])])
    return GrowthView(f"strip {source or ''}".strip(), 0, sigma0, str(units.get("length", "")),
                      str(units.get("angle", "")), np.arange(1.0, len(rows) + 1),
                      {c: cols[c] for c in CENTRE}, {c: cols[c] for c in ROTATION},
                      name="strip (oriented)", photos=tuple(str(r.get("photo")) for r in every),
                      centres=xyz, centre_std=std)


def power_law(k: np.ndarray, y: np.ndarray, exponent: float) -> np.ndarray:
    """y_1 (k / k_1)^exponent: the line of successive connection through the first value."""
    k = np.asarray(k, float)
    return float(y[0]) * (k / k[0]) ** exponent


def growth_exponent(k: np.ndarray, y: np.ndarray) -> float | None:
    """The least-squares slope of log y against log k (None: fewer than 2 positive values)."""
    ok = (np.asarray(y) > 0) & (np.asarray(k) > 0)
    if ok.sum() < 2:
        return None
    return float(np.polyfit(np.log(np.asarray(k)[ok]), np.log(np.asarray(y)[ok]), 1)[0])
