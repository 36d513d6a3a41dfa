"""Say in a photogrammetrist's words why a layout leaves an element undetermined.

The decision that a model is singular is made in ``roorient.solve`` from the
condition number of the column-scaled normal matrix.  This module only
explains it: which element the near-null direction belongs to, and what is
wrong with the points.
"""

from __future__ import annotations

import numpy as np

from roorient.model import ELEMENTS

#: element names as printed in messages
PRETTY = {"db_y": "db_y", "db_z": "db_z", "dkappa": "dκ", "dphi": "dφ", "domega": "dω"}


def _collinear(x: np.ndarray, y: np.ndarray, tol: float) -> bool:
    pts = np.column_stack([x - x.mean(), y - y.mean()])
    if len(pts) < 2:
        return True
    s = np.linalg.svd(pts, compute_uv=False)
    return bool(s[-1] <= tol * max(s[0], 1e-300))


def explain_singular(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    null_vector: np.ndarray,
    cond: float,
) -> str:
    """One sentence: which element is not determined, and why."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    z = np.asarray(z, float)
    nv = np.abs(np.asarray(null_vector, float))
    if np.all(np.isfinite(nv)) and nv.max() > 0:
        order = [ELEMENTS[i] for i in np.argsort(-nv) if nv[i] > 0.3 * nv.max()]
    else:
        order = list(ELEMENTS)
    names = " and ".join(PRETTY[e] for e in order[:2])
    verb = "are" if len(order[:2]) > 1 else "is"
    size = max(float(np.ptp(x)), float(np.ptp(y)), float(np.abs(x).max()), 1e-300)
    tol = 1e-9 * size
    positions = {(round(float(a) / size, 9), round(float(b) / size, 9)) for a, b in zip(x, y)}
    if len(positions) < 5:
        why = (
            f"only {len(positions)} distinct point positions in plan (coincident points); "
            "at least 5 are needed"
        )
    elif np.ptp(y) <= tol:
        why = f"all points lie on one line y = {float(y.mean()):.6g}"
        if abs(float(y.mean())) <= tol:
            why += " (the base line), so nothing tilts the model across the base"
    elif np.ptp(x) <= tol:
        why = f"all points lie on one line x = {float(x.mean()):.6g}"
    elif _collinear(x, y, 1e-9):
        why = "all points lie on one straight line in plan"
    elif np.ptp(np.abs(y)) <= tol and np.ptp(z) <= tol:
        why = (
            f"all points lie at the same distance |y| = {float(np.abs(y).mean()):.6g} from the "
            "base on flat terrain, so a rotation about the base line cannot be told from db_y; "
            "add points near y = 0 or with relief"
        )
    else:
        why = "the point layout is too close to a degenerate one"
    return f"{names} {verb} not determined: {why} (scaled condition number {cond:.3g})"
