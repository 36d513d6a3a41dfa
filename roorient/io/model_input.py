"""The MODEL of ``roorient absolute``: an orient record (JSON or JSON Lines) or a CSV.

* an orient record (schema ``roorient/orient/1``, as written by ``roorient orient
  --format json|jsonl``): its ``points`` (X, Y, Z in the Kraus model system) and both
  projection centres: the left one at (0, 0, 0) with M = I, the right one at
  (bx, by, bz) with M2(omega, phi, kappa) (angles in the record's ``units.angle``);
* otherwise a CSV ``point, X, Y, Z`` read by the one table reader
  (``roorient.io.ground.read_model_points``), without cameras.

A file that starts with ``{`` is a record.  A JSON Lines file must hold one record.
``-`` reads stdin.  A record's numbers must be finite, its point ids unique, bx positive
and its angles within one turn (|angle| <= 2 pi); anything else is an ``InputError``
naming the file (exit 2).  An orient record's precision (the elements' std and
correlation, the points' sX, sY, sZ) is kept as ``OrientPrecision``:
``roorient.absolute.model_cov`` turns it into the model's covariance.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from roorient.errors import InputError
from roorient.io.ground import read_model_points
from roorient.rotation import rotation_matrix
from roorient.units import angle_factor

ORIENT_SCHEMA = "roorient/orient/1"


@dataclass(frozen=True)
class Camera:
    """A projection centre in the model system and its rotation (u ~ M (P - C))."""

    name: str
    centre: np.ndarray
    rotation: np.ndarray


@dataclass(frozen=True)
class OrientPrecision:
    """What an orient record says of its precision (lengths in the model unit, radians)."""

    theta: np.ndarray  # (5,) by, bz, omega, phi, kappa
    theta_cov: np.ndarray  # (5, 5) their covariance (std and correlation of the record)
    point_sd: np.ndarray  # (N, 3) sX, sY, sZ of the points
    focal: float
    bx: float
    criterion: str


@dataclass(frozen=True)
class ModelInput:
    source: str
    name: str
    points: tuple[str, ...]
    xyz: np.ndarray  # (N, 3)
    cameras: tuple[Camera, ...] = ()
    precision: OrientPrecision | None = None  # None: the model carries no precision


TURN = 2 * math.pi
ELEMENTS = ("by", "bz", "omega", "phi", "kappa")


def _number(value: Any, what: str, label: str, line: int | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{what} is {str(value)[:40]!r}; expected a number", source=label,
                         line=line)
    f = float(value)
    if not math.isfinite(f):
        raise InputError(f"{what} is {f}; expected a finite number", source=label, line=line)
    return f


def _precision(rec: dict[str, Any], el: dict[str, Any], theta: np.ndarray,
               pts: list[dict[str, Any]], bx: float, label: str, line: int | None
               ) -> OrientPrecision | None:
    """The record's precision, when it has all of it (std of every element and point)."""
    f = angle_factor((rec.get("units") or {}).get("angle", "rad"))
    try:
        std = [el[k].get("std") for k in ELEMENTS]
        sd = [[p.get(k) for k in ("sX", "sY", "sZ")] for p in pts]
    except AttributeError:
        return None
    if any(v is None for v in std) or any(v is None for row in sd for v in row):
        return None
    s = np.array([_number(v, f"the std of {k}", label, line) / (f if k in ELEMENTS[2:] else 1)
                  for k, v in zip(ELEMENTS, std)])
    corr = rec.get("correlation")
    c = np.eye(5)
    if corr is not None:
        try:
            c = np.array([[_number(v, "a correlation", label, line) for v in row]
                          for row in corr], float)
        except TypeError:
            c = np.zeros((0, 0))
        if c.shape != (5, 5):
            raise InputError("the correlation is not 5 x 5; expected that of by, bz, omega, "
                             "phi, kappa", source=label, line=line)
    psd = np.array([[_number(v, f"s{a} of point {p['point']!r}", label, line)
                     for v, a in zip(row, "XYZ")] for row, p in zip(sd, pts)], float)
    if (s < 0).any() or (psd < 0).any():
        raise InputError("a std is negative; expected std >= 0", source=label, line=line)
    focal = _number(rec.get("focal"), "focal", label, line)
    if not focal > 0:
        raise InputError(f"focal is {focal}; expected a positive number", source=label,
                         line=line)
    return OrientPrecision(theta, c * np.outer(s, s), psd, focal, bx,
                           str(rec.get("criterion") or "parallax"))


def model_of_record(rec: object, label: str, line: int | None = None) -> ModelInput:
    """The model of one orient record (see the module docstring)."""
    if not isinstance(rec, dict) or rec.get("schema") != ORIENT_SCHEMA:
        found = rec.get("schema") if isinstance(rec, dict) else type(rec).__name__
        raise InputError(f"found schema {found!r}; expected an orient record "
                         f"({ORIENT_SCHEMA}) or a CSV point, X, Y, Z", source=label, line=line)
    if rec.get("status") != "ok" or not rec.get("points"):
        why = rec.get("error") or "no points (written with --no-residuals?)"
        raise InputError(f"the orient record of '{rec.get('model')}' has no usable model: "
                         f"{why}; expected a record with status ok and its points",
                         source=label, line=line)
    points = rec["points"]
    if not isinstance(points, list) or not all(isinstance(p, dict) for p in points):
        raise InputError(f"'points' is a {type(points).__name__} of "
                         f"{'objects' if isinstance(points, list) else 'keys'}; expected a "
                         "list of points with point, X, Y, Z", source=label, line=line)
    el = rec.get("elements")
    if not isinstance(el, dict) or not all(isinstance(el.get(k), dict) for k in ELEMENTS):
        raise InputError("the orient record lacks its elements; expected elements by, bz, "
                         "omega, phi, kappa with a value each", source=label, line=line)
    f = angle_factor((rec.get("units") or {}).get("angle", "rad"))
    try:
        theta = np.array([_number(el[k]["value"], k, label, line) for k in ELEMENTS])
        pts = tuple(str(p["point"]) for p in points)
        xyz = np.array([[_number(p[a], f"{a} of point {str(p['point'])!r}", label, line)
                         for a in ("X", "Y", "Z")] for p in points], float)
        bx = _number(rec["bx"], "bx", label, line)
    except KeyError as exc:
        raise InputError(f"the orient record lacks {exc}; expected elements, bx and points "
                         "with X, Y, Z", source=label, line=line) from None
    theta[2:] /= f
    if not bx > 0:
        raise InputError(f"bx is {bx}; expected a positive base", source=label, line=line)
    for k, a in zip(ELEMENTS[2:], theta[2:]):
        if abs(a) > TURN:
            raise InputError(f"{k} is {a:.6g} rad; expected an angle within one turn "
                             "(|angle| <= 2 pi)", source=label, line=line)
    seen: set[str] = set()
    for p in pts:
        if p in seen:
            raise InputError(f"point {p!r} is in the record twice; expected each point "
                             "once", source=label, line=line)
        seen.add(p)
    cams = (Camera("left", np.zeros(3), np.eye(3)),
            Camera("right", np.array([bx, theta[0], theta[1]]), rotation_matrix(*theta[2:])))
    prec = _precision(rec, el, theta, points, bx, label, line)
    return ModelInput(label, str(rec.get("model")), pts, xyz, cams, prec)


def read_model(path: str) -> ModelInput:
    """Read MODEL (see the module docstring); ``-`` is stdin."""
    label = "<stdin>" if path == "-" else path
    try:
        data = sys.stdin.buffer.read() if path == "-" else Path(path).read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read it ({exc.strerror}); expected a readable file",
                         source=label) from None
    if not data[:4096].lstrip().startswith(b"{"):
        import io

        t = read_model_points(io.BytesIO(data), name=label)
        return ModelInput(t.source, "model" if path == "-" else Path(path).stem, t.points,
                          t.xyz)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"is not UTF-8 (byte {exc.start}); expected an orient record",
                         source=label) from None
    try:
        return model_of_record(json.loads(text), label, None)
    except json.JSONDecodeError:
        pass
    except RecursionError:
        raise InputError("is nested too deeply; expected an orient record",
                         source=label) from None
    recs = []
    for i, line in enumerate(text.splitlines(), 1):
        if line.strip():
            try:
                recs.append((i, json.loads(line)))
            except (json.JSONDecodeError, RecursionError) as exc:
                msg = exc.msg if isinstance(exc, json.JSONDecodeError) else "nested too deeply"
                raise InputError(f"found invalid JSON ({msg}); expected an orient record",
                                 source=label, line=i) from None
    if len(recs) != 1:
        raise InputError(f"found {len(recs)} records; expected one orient record",
                         source=label)
    return model_of_record(recs[0][1], label, recs[0][0])
