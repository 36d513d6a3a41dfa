"""The MODEL of ``roorient absolute``: an orient record (JSON or JSON Lines) or a CSV.

* an orient record (schema ``roorient/orient/1``, as written by ``roorient orient
  --format json|jsonl``): its ``points`` (X, Y, Z in the Kraus model system) and both
  projection centres: the left one at (0, 0, 0) with M = I, the right one at
  (bx, by, bz) with M2(omega, phi, kappa) (angles in the record's ``units.angle``);
* otherwise a CSV ``point, X, Y, Z`` read by the one table reader
  (``roorient.io.ground.read_model_points``), without cameras.

A file that starts with ``{`` is a record.  A JSON Lines file must hold one record.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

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
class ModelInput:
    source: str
    name: str
    points: tuple[str, ...]
    xyz: np.ndarray  # (N, 3)
    cameras: tuple[Camera, ...] = ()


def _record(rec: object, label: str, line: int | None) -> ModelInput:
    if not isinstance(rec, dict) or rec.get("schema") != ORIENT_SCHEMA:
        found = rec.get("schema") if isinstance(rec, dict) else type(rec).__name__
        raise InputError(f"found schema {found!r}; expected an orient record "
                         f"({ORIENT_SCHEMA}) or a CSV point, X, Y, Z", source=label, line=line)
    if rec.get("status") != "ok" or not rec.get("points"):
        why = rec.get("error") or "no points (written with --no-residuals?)"
        raise InputError(f"the orient record of '{rec.get('model')}' has no usable model: "
                         f"{why}; expected a record with status ok and its points",
                         source=label, line=line)
    try:
        f = angle_factor((rec.get("units") or {}).get("angle", "rad"))
        el = rec["elements"]
        by, bz = float(el["by"]["value"]), float(el["bz"]["value"])
        om, ph, ka = (float(el[k]["value"]) / f for k in ("omega", "phi", "kappa"))
        pts = tuple(str(p["point"]) for p in rec["points"])
        xyz = np.array([[float(p["X"]), float(p["Y"]), float(p["Z"])] for p in rec["points"]])
        bx = float(rec["bx"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"the orient record lacks {exc}; expected elements, bx and points "
                         "with X, Y, Z", source=label, line=line) from None
    cams = (Camera("left", np.zeros(3), np.eye(3)),
            Camera("right", np.array([bx, by, bz]), rotation_matrix(om, ph, ka)))
    return ModelInput(label, str(rec.get("model")), pts, xyz, cams)


def read_model(path: str) -> ModelInput:
    """Read MODEL (see the module docstring)."""
    p = Path(path)
    try:
        head = p.read_bytes()[:4096].lstrip()
    except OSError as exc:
        raise InputError(f"cannot read it ({exc.strerror}); expected a readable file",
                         source=path) from None
    if not head.startswith(b"{"):
        t = read_model_points(path)
        return ModelInput(t.source, p.stem, t.points, t.xyz)
    text = p.read_text("utf-8")
    try:
        return _record(json.loads(text), path, None)
    except json.JSONDecodeError:
        pass
    recs = []
    for i, line in enumerate(text.splitlines(), 1):
        if line.strip():
            try:
                recs.append((i, json.loads(line)))
            except json.JSONDecodeError as exc:
                raise InputError(f"found invalid JSON ({exc.msg}); expected an orient record",
                                 source=path, line=i) from None
    if len(recs) != 1:
        raise InputError(f"found {len(recs)} records; expected one orient record",
                         source=path)
    return _record(recs[0][1], path, recs[0][0])
