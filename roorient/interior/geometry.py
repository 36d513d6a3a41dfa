"""Whether a set of marks can determine a fiducial transform (``docs/interior.md``).

A transform is determined only by points that spread as it needs: a similarity by two
points apart, an affine or a projective transform by points spread in two directions
(not on one line).  ``spread_problem`` says in words what is wrong, or None.  The test
is on the singular values s1 >= s2 of the centred coordinates: all at one place when
s1 is below 1e-12 of their magnitude, on one line when s2 < ``THIN`` s1.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: the spread across the best line, as a fraction of the spread along it, below which
#: points are said to lie on one line (an affine fit from them would magnify the
#: measuring error across the line more than a thousand times)
THIN = 1e-3


def best_line(x: Any, y: Any) -> tuple[float, np.ndarray, float]:
    """(thinness, direction, offset) of points (x, y): their spread across the best line
    over their spread along it (s2/s1, 0 when they all lie at one place), its unit
    direction and its signed distance from the origin.  Also the test of points on one
    line in ``roorient.relative.degenerate``."""
    x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
    pts = np.column_stack([x - x.mean(), y - y.mean()])
    _, s, vt = np.linalg.svd(pts, full_matrices=False)
    thin = abs(float(s[-1] / s[0])) if s[0] > 0 and len(s) > 1 else 0.0
    d = vt[0]
    normal = np.array([-d[1], d[0]])
    return thin, d, float(np.array([x.mean(), y.mean()]) @ normal) + 0.0


def spread_problem(x: Any, y: Any, transform: str) -> str | None:
    """Why points (x, y) cannot determine ``transform``, or None when they can."""
    xy = np.column_stack([np.asarray(x, float).ravel(), np.asarray(y, float).ravel()])
    if len(xy) == 0:
        return None
    if not np.all(np.isfinite(xy)):
        return "are not all finite numbers"
    size = float(np.max(np.abs(xy)))
    extent = float(np.max(np.ptp(xy, axis=0)))
    if extent <= 1e-12 * size or extent == 0.0:
        return (f"all lie at one place ({xy[0, 0]:g}, {xy[0, 1]:g}); the {transform} "
                "transform needs them apart")
    thin = best_line(xy[:, 0], xy[:, 1])[0]
    if transform != "similarity" and thin < THIN:
        return (f"lie on one line (their spread across it is {100 * thin:.2g} % of that "
                f"along it); the {transform} transform needs them spread in two directions")
    return None


def name_points(ids: Any, lines: Any = ()) -> str:
    """'fiducials 1, 2, 3 (lines 4-6)' for a message."""
    ids = [str(i) for i in ids]
    shown = ", ".join(ids[:12]) + (f" and {len(ids) - 12} more" if len(ids) > 12 else "")
    text = f"fiducial{'s' if len(ids) != 1 else ''} {shown}"
    ln = [int(v) for v in lines if v is not None]
    if ln:
        lo, hi = min(ln), max(ln)
        text += f" (line {lo})" if lo == hi else f" (lines {lo}-{hi})"
    return text


def surely_spread(x: Any, y: Any, transform: str) -> np.ndarray:
    """(M,) of a stack of point sets (x, y) (M, n): True where ``spread_problem`` surely
    finds nothing (every threshold passed with a margin of 2), so that only the others
    need its words; the singular values of all M at once."""
    xx, yy = np.asarray(x, float), np.asarray(y, float)
    ok = np.all(np.isfinite(xx) & np.isfinite(yy), axis=1)
    xx, yy = np.where(ok[:, None], xx, 0.0), np.where(ok[:, None], yy, 0.0)
    size = np.maximum(np.max(np.abs(xx), axis=1), np.max(np.abs(yy), axis=1))
    extent = np.maximum(np.ptp(xx, axis=1), np.ptp(yy, axis=1))
    ok &= (extent > 2e-12 * size) & (extent > 0.0)
    if transform != "similarity" and xx.shape[1] > 1 and ok.any():
        pts = np.stack([xx - xx.mean(axis=1, keepdims=True),
                        yy - yy.mean(axis=1, keepdims=True)], axis=-1)[ok]
        s = np.linalg.svd(pts, compute_uv=False)
        ok[ok] = s[:, -1] >= 2 * THIN * s[:, 0]
    elif transform != "similarity":
        ok[:] = False
    return ok
