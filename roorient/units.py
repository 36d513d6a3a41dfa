"""Angle units.  Every angle inside roorient is in radians; conversion happens
only when a result is rendered.  Lengths are never converted: they stay in the
unit of the input (mm at model scale in the samples).

``cc`` is the centesimal second (1 gon = 100 c = 10 000 cc); ``mgon`` is 1e-3 gon.
"""

from __future__ import annotations

import math

#: factor that turns radians into the unit
ANGLE_UNITS: dict[str, float] = {
    "rad": 1.0,
    "mrad": 1e3,
    "urad": 1e6,
    "gon": 200.0 / math.pi,
    "mgon": 200_000.0 / math.pi,
    "cc": 2_000_000.0 / math.pi,
    "deg": 180.0 / math.pi,
    "arcsec": 648_000.0 / math.pi,
}


def angle_factor(unit: str) -> float:
    """Factor from radians to ``unit``; ``ValueError`` for an unknown unit."""
    try:
        return ANGLE_UNITS[unit]
    except KeyError:
        raise ValueError(
            f"unknown angle unit {unit!r}; expected one of {', '.join(ANGLE_UNITS)}"
        ) from None
