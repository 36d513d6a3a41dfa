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
* coordinates that do not look reduced to the principal point: in either photo the
  origin more than a quarter of the points' extent outside their box, or the
  centroid of y more than 0.4 of it from 0 (``_off_principal_point``), or
  coordinates larger than 3 c: a warning.

Thresholds (``THIN``, ``ALONG_BASE``, ``SHORT_BASE``, ``OFF_BOX``, ``OFF_Y``, ``WIDE``) are
named below; the convention is that of ``roorient.relative.rays`` (image vector
(x, y, -c), x along the base at the normal case).
"""

from __future__ import annotations

import numpy as np

from roorient.errors import GeometryError
from roorient.interior.geometry import best_line
from roorient.relative.rays import CheckedPair

#: points whose spread across their best line is below THIN times their extent
#: along it are "on one line"
THIN = 1e-3
#: a line within this sine of the x axis (about 3 degrees) runs along the base
ALONG_BASE = 0.05
#: base-to-height ratio below which the base is called too short for the depth
SHORT_BASE = 0.05
#: the origin of a photo farther outside the box of its points than this share of their
#: extent, or the centroid of their y farther from 0 than OFF_Y of it (principal point)
OFF_BOX = 0.25
OFF_Y = 0.4
#: image coordinates larger than WIDE * c (a field angle over 71 degrees)
WIDE = 3.0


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
    thin, d, offset = best_line(p.x1, p.y1)
    if thin >= THIN:
        return
    spread = f"their spread across it is {thin:.2g} of their extent along it"
    unit = f" {p.unit}" if p.unit not in ("", "unspecified") else ""
    if abs(d[1]) < ALONG_BASE:
        why = (f"all points lie on a plane that contains the base: in the left image they are "
               f"on one line along the base (y = {offset:.4g}{unit}; {spread}), the "
               "limiting case of the danger cylinder, where any rotation about the base "
               "fits as well as another; add points off that plane (across the overlap)")
    else:
        why = (f"all points lie on one line (in the left image; {spread}): their rays lie in "
               "one plane through the left centre; spread the points over the overlap")
    raise GeometryError(f"by, bz, ω, φ and κ are not determined: {why}",
                        model=p.name, source=p.source)


def _off_principal_point(x: np.ndarray, y: np.ndarray) -> str | None:
    """Why the points of one photo do not look reduced to its principal point (None: they
    do).  ``S`` is their extent (the larger of the x and y ranges), the part of the format
    they cover.  At the usual overlap every photo holds its nadir area, and the points
    spread to both sides of the base (y):

    * the origin lies farther than ``OFF_BOX`` * S outside the box of the points, or
    * the centroid of y is farther than ``OFF_Y`` * S from 0.

    On 2000 simulated reduced pairs of 12 to 30 points scattered at random over the
    overlap the largest values were 0.23 and 0.51 (at the 99th percentile 0.11 and
    0.22); on the six von Gruber positions jittered by +-15 mm, 0.11 and 0.12.  The
    issue's case, one photo +115 mm in x, gives 0.6; both photos +115 mm in y, 0.62.
    Fewer points scattered at random (6 to 11) can leave a nadir area empty and warn.
    """
    size = max(float(np.ptp(x)), float(np.ptp(y)), 1e-300)
    dx = max(float(x.min()), -float(x.max()), 0.0)
    dy = max(float(y.min()), -float(y.max()), 0.0)
    d = float(np.hypot(dx, dy))
    my = float(np.mean(y))
    box = (f"x {float(x.min()):.4g} to {float(x.max()):.4g}, y {float(y.min()):.4g} to "
           f"{float(y.max()):.4g}")
    if d > OFF_BOX * size:
        return f"the origin is {d:.4g} outside the points ({box}; extent {size:.4g})"
    if abs(my) > OFF_Y * size:
        return (f"the centroid of y is {my:.4g} for points of extent {size:.4g} ({box}): all "
                "on one side of the base")
    return None


def image_warnings(p: CheckedPair) -> tuple[str, ...]:
    """Warnings from the image coordinates alone (principal point, field angle)."""
    xs = np.concatenate([p.x1, p.x2])
    ys = np.concatenate([p.y1, p.y2])
    big = float(max(np.abs(xs).max(), np.abs(ys).max()))
    why = [f"in the {side} photo {w}" for side, w in
           (("left", _off_principal_point(p.x1, p.y1)),
            ("right", _off_principal_point(p.x2, p.y2))) if w is not None]
    if big > WIDE * p.c:
        why.append(f"the largest coordinate is {big:.4g} (c = {p.c:g}; above {WIDE:g} c)")
    if not why:
        return ()
    return (f"pair '{p.name}': the image coordinates do not look reduced to the principal "
            f"point: {'; '.join(why)} ({p.unit}); expected x, y measured from the principal "
            "point, in the unit of c (pixel or comparator coordinates need an interior "
            "orientation first)",)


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
