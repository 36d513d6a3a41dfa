"""Plausibility warnings: input that is readable but probably in the wrong unit (issue 24).

Each function returns one-line warnings (empty when nothing looks wrong); the commands
print them on stderr and keep them in the record.  They name the likely slip.  Values
that cannot be right at all (a focal length of 5 km) are the readers' errors, not these.

* a focal length in metres (``focal: 0.152``): below ``MIN_FOCAL_MM`` mm, or so small
  that the fiducials lie at more than ``MAX_FIELD`` times c from the centre;
* a flying height in km (``flying_height: 1.77``): a photo scale H / c above 1 : ``MIN_SCALE``
  is no aerial photo;
* coordinates far outside the camera's format (pixels or comparator units where mm are
  expected: ``refine`` without ``--marks``): more than ``FORMAT_SLACK`` times the largest
  calibrated fiducial coordinate;
* image coordinates and the focal length in different units (``focal_ratio_warning``: a
  focal length in metres, ``# focal: 0.152``, or pixel coordinates, or 1e11, where mm
  are expected): the largest coordinate over c beyond ``MAX_RATIO`` (or below
  ``MIN_RATIO``) while a frame camera has about 0.2 (c = 610 mm) to 1.3 (c = 88 mm,
  super-wide angle) for a 23 cm format; used by orient, strip and bundle
  (``observation_warnings``);
* x and y swapped in an image pair: the model's m0 is more than ``SWAP_FACTOR`` times the
  m0 of the pair with x and y exchanged (``swapped_warning``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

#: below this a focal length (mm) is taken for metres: the shortest photogrammetric
#: lenses are a few mm (a phone), aerial ones 88 to 610 mm
MIN_FOCAL_MM = 1.0
#: the fiducials of a frame camera lie within about 1.3 c of the centre (super-wide angle)
MAX_FIELD = 5.0
#: photo scale number H / c below which a flying height (m) is taken for km
MIN_SCALE = 100.0
#: image coordinates beyond this multiple of the format's half-width are not mm
FORMAT_SLACK = 2.0
#: a pair whose m0 drops by this factor with x and y exchanged had them swapped
SWAP_FACTOR = 10.0


def camera_warnings(camera: Any) -> list[str]:
    """The focal length and flying heights of a camera file (``roorient.io.camera``)."""
    out: list[str] = []
    where = getattr(camera, "source", None) or "the camera file"
    c = float(camera.focal)
    half = format_half_width(camera)
    if c < MIN_FOCAL_MM or (half is not None and half > MAX_FIELD * c):
        reach = f" while the fiducials reach {half:g} mm" if half is not None else ""
        out.append(f"{where}: focal {c:g}{reach}: a focal length in metres? expected the "
                   f"principal distance c in mm (e.g. {c * 1000:g})")
    for key in ("refraction", "earth_curvature"):
        heights = getattr(camera, key, None)
        if heights is None:
            continue
        h_fly, h_ter = heights
        scale = (h_fly - h_ter) * 1000.0 / c
        if scale < MIN_SCALE:
            out.append(f"{where}: {key} flying_height {h_fly:g} m gives a photo scale of "
                       f"1:{scale:.3g}, too large for an aerial photo: kilometres taken for "
                       f"metres? expected metres above the datum (e.g. {h_fly * 1000:g})")
    return out


def format_half_width(camera: Any) -> float | None:
    """The largest calibrated fiducial coordinate (mm), the half-width of the format."""
    fids = getattr(camera, "fiducials", None) or {}
    if not fids:
        return None
    return float(max(max(abs(x), abs(y)) for x, y in fids.values()))


def format_warning(x: Any, y: Any, camera: Any, where: str, hint: str) -> str | None:
    """Image coordinates (mm, the fiducial system) far outside the camera's format."""
    half = format_half_width(camera)
    xs, ys = np.asarray(x, float), np.asarray(y, float)
    if half is None or not xs.size:
        return None
    with np.errstate(invalid="ignore"):
        reach = float(np.nanmax(np.maximum(np.abs(xs), np.abs(ys))))
    if not np.isfinite(reach) or reach <= FORMAT_SLACK * half:
        return None
    return (f"{where}: image coordinates reach {reach:.6g}, far outside the camera's format "
            f"(fiducials within {half:g} mm): pixels or comparator units where mm are "
            f"expected? {hint}")


#: the largest image coordinate over c outside these: c and the coordinates differ in unit
MAX_RATIO = 5.0
MIN_RATIO = 0.01


def focal_ratio_warning(c: float | None, coords: Sequence[Any], where: str,
                        unit: str = "unspecified") -> str | None:
    """A one-line warning when the focal length c and the image coordinates look like
    different units: a focal length in metres (c below ``MIN_FOCAL_MM`` with mm, or
    far below the coordinates), or coordinates far outside any format (pixels where mm
    are expected)."""
    if c is None or not np.isfinite(c) or c <= 0:
        return None
    arrays = [np.asarray(a, float) for a in coords]
    if not arrays or not all(a.size for a in arrays):
        return None
    with np.errstate(invalid="ignore"):
        largest = float(max(np.nanmax(np.abs(a)) for a in arrays))
    if not np.isfinite(largest) or largest == 0:
        return None
    ratio = largest / c
    if MIN_RATIO <= ratio <= MAX_RATIO:
        return None
    if ratio > MAX_RATIO and (c < MIN_FOCAL_MM or (unit == "mm" and largest <= 400.0)):
        slip = (f"a focal length in metres? expected c in the unit of the coordinates "
                f"(e.g. {c * 1000:g})")
    elif ratio > MAX_RATIO:
        slip = ("pixel or comparator coordinates where the unit of c is expected? (reduce "
                "them with --camera and --marks, or give c in the same unit)")
    else:
        slip = "are c and the coordinates in the same unit (mm vs m)?"
    if ratio > MAX_RATIO:
        slip = f"c and the coordinates are not in the same unit: {slip}"
    return (f"{where}: image coordinates reach {largest:.4g} with a focal length c = {c:g} "
            f"(ratio {ratio:.3g}; a camera has about 0.2 to 1.3): {slip}")


def observation_warnings(obs: Any, focal: float | None) -> list[str]:
    """The unit slips of long-form observations (``roorient.io.observations``) and
    their focal length: strip and bundle."""
    w = focal_ratio_warning(focal, (obs.x, obs.y), str(obs.source),
                            str(getattr(obs, "unit", "unspecified")))
    return [w] if w else []


#: m0 that makes a pair suspect: a ratio to its sigmas, or mm with unit weights
SUSPECT_RATIO = 5.0
SUSPECT_MM = 0.05


def suspect(failed: bool, m0: float | None, weighted: bool, unit: str) -> bool:
    """Worth trying x and y exchanged: the pair failed, or its m0 is implausibly large."""
    if failed:
        return True
    if m0 is None or not np.isfinite(m0):
        return False
    if weighted:
        return m0 > SUSPECT_RATIO
    return unit == "mm" and m0 > SUSPECT_MM


def swapped_warning(pair: Any, m0: float | None,
                    orient: Callable[[Any], float | None]) -> str | None:
    """x and y exchanged in an image pair: ``orient(swapped pair)`` returns its m0 (None
    when it fails); a warning when that is ``SWAP_FACTOR`` times smaller than ``m0``
    (``m0`` None: the pair itself failed)."""
    from dataclasses import replace

    if m0 is not None and (not np.isfinite(m0) or m0 <= 0):
        return None
    swapped = replace(pair, x1=pair.y1, y1=pair.x1, x2=pair.y2, y2=pair.x2)
    try:
        other = orient(swapped)
    except Exception:  # the swapped pair cannot be oriented: no sign of a swap
        return None
    if other is None or not np.isfinite(other) or (m0 is not None and other * SWAP_FACTOR > m0):
        return None
    got = "the pair fails" if m0 is None else f"m0 = {m0:.4g}"
    return (f"{pair.source or pair.name}: {got}, but m0 = {other:.4g} with x and y "
            "exchanged: are the columns x and y swapped? (x is along the base, y across "
            "it: docs/conventions.md)")


def report(warn: Callable[[str], None], lines: Sequence[str | None]) -> list[str]:
    """Print each warning through ``warn``; the ones printed, for the record."""
    shown = [w for w in lines if w]
    for w in shown:
        warn(w)
    return shown
