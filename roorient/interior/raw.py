"""The raw chain: measured marks and points -> interior orientation -> refined coordinates.

``interior_of`` fits one photo's interior orientation from its marks (``PhotoRows`` of a
marks file) and the camera's calibrated fiducials; ``refine_photos`` takes the photos of
an observations file through their interior orientation (when there are marks) and the
refinement of ``roorient.interior.refine``; ``refined_observations`` makes them the
long form again (``roorient.io.observations.Observations``, whose ``pair`` is the
``ImagePair`` of two photos for ``roorient.relative.iterate``).  Errors name the file and the line:
``ModelError`` (exit 1) for a photo that cannot be oriented, ``InputError`` (exit 2) for
observations that cannot be refined.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.errors import InputError, ModelError
from roorient.interior.geometry import name_points, spread_problem
from roorient.interior.refine import CORRECTIONS, Refined, refine
from roorient.interior.transform import (
    DEFAULT_TRANSFORM,
    InteriorResult,
    fit_interior,
    needed,
    snoop_interior,
)
from roorient.io.camera import Camera
from roorient.io.marks import PhotoRows
from roorient.stats import Levels


def interior_of(camera: Camera, photo: PhotoRows, *, transform: str = DEFAULT_TRANSFORM,
                sigma_measured: float | None = None, sigma0: float | None = None,
                snoop: bool = False, levels: Levels | None = None) -> InteriorResult:
    """The interior orientation of one photo; ``ModelError`` naming file and line."""
    if photo.error is not None:
        raise ModelError(f"photo '{photo.photo}': {photo.error}", model=photo.photo,
                         source=photo.source, line=photo.error_line)
    if not camera.fiducials:
        raise InputError(f"has no 'fiducials'; expected the calibrated marks for interior "
                         f"orientation of {photo.source}", source=camera.source)
    for fid, line in zip(photo.points, photo.lines):
        if fid not in camera.fiducials:
            known = ", ".join(sorted(camera.fiducials))
            raise ModelError(f"photo '{photo.photo}': fiducial '{fid}' is not in the camera "
                             f"file {camera.source}; expected one of {known}",
                             model=photo.photo, source=photo.source, line=line)
    xy = np.array([camera.fiducials[f] for f in photo.points], float).reshape(-1, 2)
    why = spread_problem(xy[:, 0], xy[:, 1], transform)
    if why is not None and len(photo.points) >= needed(transform):
        fids = name_points(photo.points, [camera.fiducial_lines.get(f) for f in photo.points])
        raise ModelError(f"photo '{photo.photo}': the calibrated {fids} of the camera file "
                         f"{camera.source} {why}", model=photo.photo, source=photo.source,
                         line=photo.first_line)
    fit = snoop_interior if snoop else fit_interior
    return fit(photo.x, photo.y, xy[:, 0], xy[:, 1], transform=transform,
               fiducials=photo.points, photo=photo.photo, sigma_fiducial=camera.fiducial_sigma,
               sigma_measured=sigma_measured, sigma0=sigma0, levels=levels, source=photo.source,
               lines=photo.lines)


@dataclass(frozen=True)
class RefinedPhoto:
    """The refined points of one photo of an observations file."""

    photo: str
    source: str
    points: tuple[str, ...]
    lines: tuple[int, ...]
    refined: Refined
    interior: InteriorResult | None

    def rows(self) -> list[dict[str, Any]]:
        """One row per point: the columns of the ``roorient/refine/1`` record."""
        r = self.refined
        out = []
        for i, pt in enumerate(self.points):
            row: dict[str, Any] = {"photo": self.photo, "point": pt,
                                   "x_fiducial": float(r.x_fiducial[i]),
                                   "y_fiducial": float(r.y_fiducial[i])}
            for name in CORRECTIONS:
                row[f"dx_{name}"] = float(r.corrections[name][0][i])
                row[f"dy_{name}"] = float(r.corrections[name][1][i])
            row["x"], row["y"] = float(r.x[i]), float(r.y[i])
            out.append(row)
        return out


def refine_photos(camera: Camera, photos: list[PhotoRows],
                  interiors: dict[str, InteriorResult] | None = None,
                  marks_source: str | None = None) -> list[RefinedPhoto]:
    """Refine every photo of an observations file.  With ``interiors`` (from marks) each
    photo first goes through its interior orientation; without, the coordinates are
    taken to be in the fiducial system (mm).  ``InputError`` names file and line."""
    out = []
    for ph in photos:
        if ph.error is not None:
            raise InputError(f"photo '{ph.photo}': {ph.error}", source=ph.source,
                             line=ph.error_line)
        io = None
        x, y = ph.x, ph.y
        if interiors is not None:
            io = interiors.get(ph.photo)
            if io is None:
                raise InputError(f"photo '{ph.photo}' has no marks in {marks_source}; "
                                 f"expected its fiducials there as rows "
                                 f"'{ph.photo},FIDUCIAL,x,y'",
                                 source=ph.source, line=ph.first_line)
            x, y = io.to_fiducial(x, y)
        refined = refine(camera, x, y)
        _finite_or_refuse(ph, refined)
        out.append(RefinedPhoto(ph.photo, ph.source, ph.points, ph.lines, refined, io))
    return out


def _finite_or_refuse(ph: PhotoRows, r: Refined) -> None:
    """An ``InputError`` naming the first point whose refinement is not a finite number (a
    point on a projective transform's vanishing line, a camera made in code without the
    reader's ranges): no command writes inf or NaN."""
    parts = {"the fiducial-system coordinates": (r.x_fiducial, r.y_fiducial),
             **{f"the {name} correction": r.corrections[name] for name in CORRECTIONS},
             "the refined coordinates": (r.x, r.y)}
    for what, (x, y) in parts.items():
        bad = np.flatnonzero(~(np.isfinite(x) & np.isfinite(y)))
        if bad.size:
            i = int(bad[0])
            raise InputError(f"photo '{ph.photo}': {what} of point '{ph.points[i]}' come "
                             f"out as ({x[i]:g}, {y[i]:g}), not finite; expected a point "
                             "inside the format and a camera within its plausible ranges "
                             "(docs/interior.md)", source=ph.source, line=ph.lines[i])


def refined_observations(camera: Camera, photos: list[PhotoRows],
                         interiors: dict[str, InteriorResult] | None = None,
                         marks_source: str | None = None) -> Any:
    """A strip's observations (``roorient.io.observations.Observations``) after the raw chain:
    every photo through its interior orientation (with marks) and the refinement.  A
    sigma column in measured units is scaled to mm by each photo's transform (the square
    root of the area scale of its linear part, at the centre of its marks)."""
    from roorient.interior.transform import linear_part
    from roorient.io.observations import Observations

    refined = refine_photos(camera, photos, interiors, marks_source)
    sigma = None
    if photos and all(ph.sigma is not None for ph in photos):
        parts = []
        for ph, rp in zip(photos, refined):
            k = 1.0
            io = rp.interior
            if io is not None:
                j = linear_part(io.transform, io.params, float(np.mean(io.u)),
                                float(np.mean(io.v)))
                k = float(np.sqrt(abs(np.linalg.det(j))))
            parts.append(np.asarray(ph.sigma, float) * k)
        sigma = np.concatenate(parts)
    return Observations(
        photos[0].source, tuple(rp.photo for rp in refined for _ in rp.points),
        tuple(p for rp in refined for p in rp.points),
        np.concatenate([rp.refined.x for rp in refined]),
        np.concatenate([rp.refined.y for rp in refined]),
        sigma, tuple(line for rp in refined for line in rp.lines), dict(photos[0].meta))
