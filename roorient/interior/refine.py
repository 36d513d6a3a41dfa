"""Image refinement: fiducial-system coordinates -> refined coordinates (``docs/interior.md``).

Every correction is computed at the coordinates reduced to the principal point,
x̄ = x − xp, ȳ = y − yp, r² = x̄² + ȳ² (mm), and they are added:
x' = x̄ + Δx_radial + Δx_decentering + Δx_refraction + Δx_curvature (likewise y).
A correction is the amount ADDED to the measured coordinate; a distortion is what the
lens or the atmosphere did to the image, so a correction is minus the distortion.

* radial: δr is the lens DISTORTION, outward positive; Δx = −x̄ δr/r, Δy = −ȳ δr/r.
  From coefficients δr = r (k0 + k1 r² + k2 r⁴ + k3 r⁶); from a table (r, δr) piecewise
  linear in r through (0, 0), the last segment extended beyond the table.
* decentering (Brown): δx = p1 (r² + 2x̄²) + 2 p2 x̄ȳ, δy = p2 (r² + 2ȳ²) + 2 p1 x̄ȳ;
  Δx = −δx, Δy = −δy.
* refraction (Bertram; H, h in km above the datum):
  K = (2410 H/(H² − 6H + 250) − 2410 h/(h² − 6h + 250) · h/H) · 10⁻⁶,
  Δx = −x̄ K (1 + r²/c²): refraction displaces images outward, the correction is inward.
* earth curvature: the image of a point on the curved earth lies inward by
  δr = H' r³ / (2 R c²) (H' = H − h the flying height above the terrain, R = 6 371 000 m);
  the correction is outward, Δx = +x̄ H' r² / (2 R c²).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.interior.atmosphere import EARTH_RADIUS, bertram_k
from roorient.io.camera import Camera

__all__ = ["CORRECTIONS", "EARTH_RADIUS", "Refined", "bertram_k", "camera_summary",
           "radial_distortion", "refine"]
#: the corrections, in the order they are reported
CORRECTIONS = ("radial", "decentering", "refraction", "curvature")


def radial_distortion(camera: Camera, r: Any) -> np.ndarray:
    """δr(r), the radial distortion (outward positive, mm) of the camera; 0 without one."""
    r = np.asarray(r, float)
    if camera.radial_k is not None:
        k0, k1, k2, k3 = camera.radial_k
        r2 = r * r
        return np.asarray(r * (k0 + r2 * (k1 + r2 * (k2 + r2 * k3))))
    if camera.radial_table is not None:
        tab = np.array(((0.0, 0.0), *camera.radial_table))
        rr, dr = tab[:, 0], tab[:, 1]
        out = np.interp(r, rr, dr)
        if len(rr) >= 2:  # beyond the table: the last segment extended
            slope = (dr[-1] - dr[-2]) / (rr[-1] - rr[-2])
            out = np.where(r > rr[-1], dr[-1] + slope * (r - rr[-1]), out)
        return np.asarray(out)
    return np.zeros_like(r)


def _radial_over_r(camera: Camera, r: np.ndarray) -> np.ndarray:
    """δr/r, with its limit at r = 0."""
    if camera.radial_k is not None:
        k0, k1, k2, k3 = camera.radial_k
        r2 = r * r
        return np.asarray(k0 + r2 * (k1 + r2 * (k2 + r2 * k3)))
    if camera.radial_table is not None:
        r1, d1 = camera.radial_table[0]
        safe = np.where(r > 0, r, 1.0)
        return np.where(r > 0, radial_distortion(camera, safe) / safe, d1 / r1)
    return np.zeros_like(r)


@dataclass(frozen=True)
class Refined:
    """The refinement of a set of points: every correction and the refined coordinates."""

    x_fiducial: np.ndarray
    y_fiducial: np.ndarray
    corrections: dict[str, tuple[np.ndarray, np.ndarray]]  # name -> (dx, dy), mm
    x: np.ndarray  # refined, reduced to the principal point, mm
    y: np.ndarray


def refine(camera: Camera, x: Any, y: Any) -> Refined:
    """Refine fiducial-system coordinates (mm).  A correction the camera does not have is 0."""
    xf, yf = np.asarray(x, float), np.asarray(y, float)
    xb = xf - camera.principal_point[0]
    yb = yf - camera.principal_point[1]
    r2 = xb * xb + yb * yb
    zero = np.zeros_like(xb)
    corr: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    k = _radial_over_r(camera, np.sqrt(r2))
    corr["radial"] = (-xb * k, -yb * k)
    if camera.decentering is not None:
        p1, p2 = camera.decentering
        corr["decentering"] = (-(p1 * (r2 + 2 * xb * xb) + 2 * p2 * xb * yb),
                               -(p2 * (r2 + 2 * yb * yb) + 2 * p1 * xb * yb))
    else:
        corr["decentering"] = (zero, zero)
    c2 = camera.focal ** 2
    if camera.refraction is not None:
        kk = bertram_k(*camera.refraction) * (1.0 + r2 / c2)
        corr["refraction"] = (-xb * kk, -yb * kk)
    else:
        corr["refraction"] = (zero, zero)
    if camera.earth_curvature is not None:
        h_fly, h_ter = camera.earth_curvature
        kc = (h_fly - h_ter) * r2 / (2.0 * EARTH_RADIUS * c2)
        corr["curvature"] = (xb * kc, yb * kc)
    else:
        corr["curvature"] = (zero, zero)
    xr = xb + sum(corr[n][0] for n in CORRECTIONS)
    yr = yb + sum(corr[n][1] for n in CORRECTIONS)
    return Refined(xf, yf, corr, np.asarray(xr), np.asarray(yr))


def camera_summary(camera: Camera) -> dict[str, Any]:
    """The camera's refinement settings, for a record."""
    return {
        "name": camera.name, "source": camera.source, "focal": camera.focal,
        "principal_point": list(camera.principal_point),
        "radial": ({"k": list(camera.radial_k)} if camera.radial_k is not None else
                   {"table": [list(t) for t in camera.radial_table]}
                   if camera.radial_table is not None else None),
        "decentering": (dict(zip(("p1", "p2"), camera.decentering))
                        if camera.decentering is not None else None),
        "refraction": (dict(zip(("flying_height", "terrain_height"), camera.refraction),
                            K=bertram_k(*camera.refraction))
                       if camera.refraction is not None else None),
        "earth_curvature": (dict(zip(("flying_height", "terrain_height"),
                                     camera.earth_curvature))
                            if camera.earth_curvature is not None else None),
    }
