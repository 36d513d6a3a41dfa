"""Say in a photogrammetrist's words why a layout leaves an element undetermined.

The decision that a model is singular is made in ``roorient.solve`` from the
condition number of the column-scaled normal matrix.  This module only
explains it: which element the near-null direction belongs to, and what is
wrong with the points.
"""

from __future__ import annotations

import numpy as np

from roorient.elements import DEPENDENT, ElementSet
from roorient.solve import NEGLIGIBLE

#: element names as printed in messages (the dependent set's)
PRETTY = DEPENDENT.pretty


def _collinear(x: np.ndarray, y: np.ndarray, tol: float) -> bool:
    pts = np.column_stack([x - x.mean(), y - y.mean()])
    if len(pts) < 2:
        return True
    s = np.linalg.svd(pts, compute_uv=False)
    return bool(s[-1] <= tol * max(s[0], 1e-300))


def undetermined_elements(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, p: np.ndarray, centre: np.ndarray,
    tol: float = 1e-5, elements: ElementSet = DEPENDENT, base: float = 0.0,
) -> list[str]:
    """Elements whose column of A is (nearly) a combination of the columns before it.

    The columns are taken in the paper's order db_y, db_z, dkappa, dphi, domega,
    weighted and scaled to unit length; a QR factorisation then shows, column by
    column, what is new.  On points along y = const on flat terrain, db_z repeats
    db_y, dphi repeats dkappa and domega repeats db_y: those three are named.
    """
    names = elements.names
    a = elements.design(x, y, z, centre, base) * np.sqrt(p)[:, None]
    norms = np.linalg.norm(a, axis=0)
    norms = np.where(norms < NEGLIGIBLE * elements.reference(x, y, z, p), 0.0, norms)
    out = [names[j] for j in range(5) if not norms[j] > 0]
    safe = np.where(norms > 0, norms, 1.0)
    if len(x) >= 5:
        r = np.asarray(np.linalg.qr(a / safe, mode="r"))
        out += [names[j] for j in range(5)
                if norms[j] > 0 and abs(r[j, j]) < tol and names[j] not in out]
    return [e for e in names if e in out]


def explain_singular(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    p: np.ndarray,
    centre: np.ndarray,
    cond: float,
    elements: ElementSet = DEPENDENT,
    base: float = 0.0,
) -> str:
    """One sentence: which element is not determined, and why (in ``elements``)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    z = np.asarray(z, float)
    order = undetermined_elements(x, y, z, np.asarray(p, float), np.asarray(centre, float),
                                  elements=elements, base=base)
    if not order:  # near-singular as a whole: name the weakest direction
        a = elements.design(x, y, z, centre, base) * np.sqrt(p)[:, None]
        a = a / np.where(np.linalg.norm(a, axis=0) > 0, np.linalg.norm(a, axis=0), 1.0)
        _, vecs = np.linalg.eigh(a.T @ a)
        order = [elements.names[int(np.argmax(np.abs(vecs[:, 0])))]]
    pretty = [elements.pretty[e] for e in order]
    names = pretty[0] if len(pretty) == 1 else ", ".join(pretty[:-1]) + " and " + pretty[-1]
    verb = "are" if len(pretty) > 1 else "is"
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
