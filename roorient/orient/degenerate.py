"""Say in a photogrammetrist's words what is wrong with a pair's geometry.

As ``roorient.adjustment.explain`` does for eq. (1), but from the image
coordinates, before anything is solved (and, for the base, from the model after):

* all points on one line (in the left image): their rays lie in one plane
  through the left centre, and the five elements are not all determined -
  an error;
* all points on a plane that contains the base: the limiting case of the danger
  cylinder (the critical surface through both centres).  The plane passes through
  the left centre, so the points are on one line of the left image, and the line
  runs along the base (at the normal case, parallel to x): an error;
* a base too short for the depth: base-to-height ratio |B| / median(-Z) of the
  model below ``SHORT_BASE``: by, bz and the rotations are then nearly
  interchangeable - a warning;
* coordinates that do not look reduced to the principal point (their centre far
  from the origin, or coordinates larger than 3 c): a warning.

Thresholds (``THIN``, ``ALONG_BASE``, ``SHORT_BASE``, ``OFF_CENTRE``, ``WIDE``) are
named below; the convention is that of ``roorient.orient.rays`` (image vector
(x, y, -c), x along the base at the normal case).
"""

from __future__ import annotations

import numpy as np

from roorient.errors import GeometryError
from roorient.orient.rays import CheckedPair

#: points whose spread across their best line is below THIN times their extent
#: along it are "on one line"
THIN = 1e-3
#: a line within this sine of the x axis (about 3 degrees) runs along the base
ALONG_BASE = 0.05
#: base-to-height ratio below which the base is called too short for the depth
SHORT_BASE = 0.05
#: centre of the points farther from the origin than this share of their extent
OFF_CENTRE = 0.5
#: image coordinates larger than WIDE * c (a field angle over 71 degrees)
WIDE = 3.0


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray, float]:
    """(thinness, direction, offset): spread across / along the best line, its unit
    direction and its signed distance from the origin."""
    pts = np.column_stack([x - x.mean(), y - y.mean()])
    _, s, vt = np.linalg.svd(pts, full_matrices=False)
    thin = float(s[-1] / s[0]) if s[0] > 0 else 0.0
    d = vt[0]
    normal = np.array([-d[1], d[0]])
    return thin, d, float(np.array([x.mean(), y.mean()]) @ normal)


def check_lines(p: CheckedPair) -> None:
    """Raise GeometryError, in words, for points on one line or on a plane with the base."""
    size = max(float(np.ptp(p.x1)), float(np.ptp(p.y1)), 1e-300)
    distinct = {(round(float(a) / size, 9), round(float(b) / size, 9))
                for a, b in zip(p.x1, p.y1)}
    if len(distinct) < 5:
        raise GeometryError(
            f"by, bz, ω, φ and κ are not determined: only {len(distinct)} distinct point "
            "positions in the left image (coincident points); at least 5 are needed",
            model=p.name, source=p.source)
    thin, d, offset = _line(p.x1, p.y1)
    if thin >= THIN:
        return
    spread = f"their spread across it is {thin:.2g} of their extent along it"
    if abs(d[1]) < ALONG_BASE:
        why = (f"all points lie on a plane that contains the base: in the left image they are "
               f"on one line along the base (y = {offset:.4g} {p.unit}; {spread}), the "
               "limiting case of the danger cylinder, where any rotation about the base "
               "fits as well as another; add points off that plane (across the overlap)")
    else:
        why = (f"all points lie on one line (in the left image; {spread}): their rays lie in "
               "one plane through the left centre; spread the points over the overlap")
    raise GeometryError(f"by, bz, ω, φ and κ are not determined: {why}",
                        model=p.name, source=p.source)


def image_warnings(p: CheckedPair) -> tuple[str, ...]:
    """Warnings from the image coordinates alone (principal point, field angle)."""
    out: list[str] = []
    xs = np.concatenate([p.x1, p.x2])
    ys = np.concatenate([p.y1, p.y2])
    cx = float(np.mean(0.5 * (p.x1 + p.x2)))
    cy = float(np.mean(ys))
    extent = max(float(np.ptp(xs)), float(np.ptp(ys)), 1e-300)
    big = float(max(np.abs(xs).max(), np.abs(ys).max()))
    if np.hypot(cx, cy) > OFF_CENTRE * extent or big > WIDE * p.c:
        out.append(
            f"pair '{p.name}': the image coordinates do not look reduced to the principal "
            f"point: the centre of the overlap is at ({cx:.4g}, {cy:.4g}) {p.unit} for points "
            f"spread over {extent:.4g} {p.unit}, and the largest coordinate is {big:.4g} "
            f"(c = {p.c:g}); expected x, y measured from the principal point, in the unit "
            "of c (pixel or comparator coordinates need an interior orientation first)")
    return tuple(out)


def base_warnings(p: CheckedPair, totals: np.ndarray, Z: np.ndarray) -> tuple[str, ...]:
    """A base too short for the depth of the model (Kraus system, Z up)."""
    depth = float(np.median(-Z[np.isfinite(Z)])) if np.any(np.isfinite(Z)) else float("nan")
    base = float(np.hypot(p.bx, np.hypot(totals[0], totals[1])))
    if not depth > 0:
        return ()
    ratio = base / depth
    if ratio < SHORT_BASE:
        return (f"pair '{p.name}': the base is too short for the depth: base-to-height ratio "
                f"{ratio:.3g} (|B| = {base:.4g}, median depth {depth:.4g} {p.unit}), below "
                f"{SHORT_BASE:g}: by, bz and the rotations are nearly interchangeable and the "
                "model depth is weak; expect large std and correlations",)
    return ()
