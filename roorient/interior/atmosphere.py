"""The atmosphere and the earth in the image: Bertram's refraction constant and the earth's
radius of the earth-curvature correction (used by ``roorient.interior.refine`` and by the
camera reader's plausible ranges, ``roorient.io.camera.check_ranges``)."""

from __future__ import annotations

#: mean earth radius, m (for the earth-curvature correction)
EARTH_RADIUS = 6_371_000.0


def bertram_k(flying_height: float, terrain_height: float) -> float:
    """Bertram's refraction constant K (dimensionless); heights in m above the datum."""
    h_fly, h_ter = flying_height / 1000.0, terrain_height / 1000.0
    return (2410.0 * h_fly / (h_fly**2 - 6.0 * h_fly + 250.0)
            - 2410.0 * h_ter / (h_ter**2 - 6.0 * h_ter + 250.0) * h_ter / h_fly) * 1e-6
