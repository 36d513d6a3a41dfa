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


def focal_warning(pair: Any, focal: float | None) -> str | None:
    """A one-line warning when c and the image coordinates look like different units
    (``roorient.plausible.focal_ratio_warning``, the one implementation)."""
    from roorient.plausible import focal_ratio_warning

    c = focal if focal is not None else getattr(pair, "focal", None)
    if getattr(pair, "error", None) is not None:
        return None
    coords = [getattr(pair, k) for k in ("x1", "y1", "x2", "y2")]
    return focal_ratio_warning(c, coords, str(pair.source or pair.name),
                               str(getattr(pair, "unit", "unspecified")))
