"""Warnings about an image pair that is readable but probably wrong (issue 17, F25).

A focal length in metres with image coordinates in mm (c = 0.152, coordinates up to
115) still converges, with m0 in the tens and no error: the rays are nearly
parallel to the image plane and the model is flattened.  The ratio of the largest
image coordinate to c tells it: aerial cameras have about 0.2 (c = 610 mm) to 1.3
(c = 88 mm, super-wide angle) for a 23 cm frame, so a ratio above ``MAX_RATIO`` or
below ``MIN_RATIO`` means c and the coordinates are in different units.

(Pairs with large rotations, phi >= 30 deg or kappa >= 60 deg, fail from the zero
start of the iteration; that is for the robust start of the raw-measurements work.)
"""

from __future__ import annotations

from typing import Any

import numpy as np

MAX_RATIO = 5.0
MIN_RATIO = 0.01


def focal_warning(pair: Any, focal: float | None) -> str | None:
    """A one-line warning when c and the image coordinates look like different units."""
    c = focal if focal is not None else getattr(pair, "focal", None)
    if c is None or not np.isfinite(c) or c <= 0 or getattr(pair, "error", None) is not None:
        return None
    coords = [np.asarray(getattr(pair, k), float) for k in ("x1", "y1", "x2", "y2")]
    if not all(a.size for a in coords):
        return None
    with np.errstate(invalid="ignore"):
        largest = float(max(np.nanmax(np.abs(a)) for a in coords))
    if not np.isfinite(largest) or largest == 0:
        return None
    ratio = largest / c
    if MIN_RATIO <= ratio <= MAX_RATIO:
        return None
    return (f"{pair.source or pair.name}: image coordinates reach {largest:.4g} with a focal "
            f"length c = {c:g} (ratio {ratio:.3g}; a camera has about 0.2 to 1.3): are c and "
            "the coordinates in the same unit (mm vs m)?")
