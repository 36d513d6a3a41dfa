"""The raw chain: measured marks and points -> interior orientation -> refined coordinates.

``interior_of`` fits one photo's interior orientation from its marks (``PhotoRows`` of a
marks file) and the camera's calibrated fiducials; ``refine_photos`` takes the photos of
an observations file through their interior orientation (when there are marks) and the
refinement of ``roorient.interior.refine``; ``refined_observations`` makes them the
long form again (``roorient.io.observations.Observations``, whose ``pair`` is the
``ImagePair`` of two photos for ``roorient.relative.iterate``).  Each refined photo carries
the factor of its interior orientation's covariance (``roorient.interior.precision``): the
refined coordinates of one photo are correlated through its transform; the observations
(``cov_factor``) and their pairs take the factors along, so that the orientation's std
hold the interior orientation's part.  Errors name the file and the line:
``ModelError`` (exit 1) for a photo that cannot be oriented, ``InputError`` (exit 2) for
observations that cannot be refined.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.errors import InputError, ModelError
from roorient.interior.geometry import name_points, spread_problem
from roorient.interior.precision import factor_std, interior_factor
from roorient.interior.refine import CORRECTIONS, Refined, refine
from roorient.interior.snoop import snoop_stack
from roorient.interior.transform import (
    DEFAULT_TRANSFORM,
    InteriorResult,
    PhotoMarks,
    fit_stack,
    needed,
    photo_marks,
)
from roorient.io.camera import Camera
from roorient.io.marks import PhotoRows
from roorient.stats import Levels


def interior_of(camera: Camera, photo: PhotoRows, *, transform: str = DEFAULT_TRANSFORM,
                sigma_measured: float | None = None, sigma0: float | None = None,
                snoop: bool = False, levels: Levels | None = None) -> InteriorResult:
    """The interior orientation of one photo (a stack of one, ``interiors_of``);
    ``ModelError`` naming file and line."""
    res = interiors_of(camera, [photo], transform=transform, sigma_measured=sigma_measured,
                       sigma0=sigma0, snoop=snoop, levels=levels)[0]
    if isinstance(res, ModelError):
        raise res
    return res


def interiors_of(camera: Camera, photos: list[PhotoRows], *,
                 transform: str = DEFAULT_TRANSFORM, sigma_measured: float | None = None,
                 sigma0: float | None = None, snoop: bool = False,
                 levels: Levels | None = None) -> list[InteriorResult | ModelError]:
    """The interior orientation of every photo, fitted as stacks (``fit_stack``): per photo
    its result or the ``ModelError`` naming file and line; ``InputError`` for a camera
    without fiducials."""
    out: list[InteriorResult | ModelError | None] = [None] * len(photos)
    todo: list[int] = []
    marks: list[PhotoMarks] = []
    checked: dict[tuple[str, ...], str | None] = {}  # the camera's sets of fiducials
    for i, photo in enumerate(photos):
        try:
            marks.append(_marks_of(camera, photo, transform, checked))
            todo.append(i)
        except ModelError as exc:
            out[i] = exc
    fit = snoop_stack if snoop else fit_stack
    for i, res in zip(todo, fit(marks, transform=transform,
                                sigma_fiducial=camera.fiducial_sigma,
                                sigma_measured=sigma_measured, sigma0=sigma0, levels=levels)):
        out[i] = res
    return [r for r in out if r is not None]


def _marks_of(camera: Camera, photo: PhotoRows, transform: str,
              checked: dict[tuple[str, ...], str | None]) -> PhotoMarks:
    """A photo's marks with their calibrated fiducials; ``ModelError`` naming file and line."""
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
    key = tuple(photo.points)
    if key not in checked:
        checked[key] = spread_problem(xy[:, 0], xy[:, 1], transform)
    why = checked[key]
    if why is not None and len(photo.points) >= needed(transform):
        fids = name_points(photo.points, [camera.fiducial_lines.get(f) for f in photo.points])
        raise ModelError(f"photo '{photo.photo}': the calibrated {fids} of the camera file "
                         f"{camera.source} {why}", model=photo.photo, source=photo.source,
                         line=photo.first_line)
    return photo_marks(photo.x, photo.y, xy[:, 0], xy[:, 1], fiducials=photo.points,
                       photo=photo.photo, source=photo.source, lines=photo.lines)


@dataclass(frozen=True)
class RefinedPhoto:
    """The refined points of one photo of an observations file."""

    photo: str
    source: str
    points: tuple[str, ...]
    lines: tuple[int, ...]
    refined: Refined
    interior: InteriorResult | None
    #: (n, 2, k): the factor of the interior part of the covariance of the refined x, y
    #: (``roorient.interior.precision``); None without marks or without a covariance
    factor: np.ndarray | None = None

    def rows(self) -> list[dict[str, Any]]:
        """One row per point: the columns of the ``roorient/refine/1`` record."""
        r = self.refined
        std = None if self.factor is None else factor_std(self.factor)
        out = []
        for i, pt in enumerate(self.points):
            row: dict[str, Any] = {"photo": self.photo, "point": pt,
                                   "x_fiducial": float(r.x_fiducial[i]),
                                   "y_fiducial": float(r.y_fiducial[i])}
            for name in CORRECTIONS:
                row[f"dx_{name}"] = float(r.corrections[name][0][i])
                row[f"dy_{name}"] = float(r.corrections[name][1][i])
            row["x"], row["y"] = float(r.x[i]), float(r.y[i])
            if std is not None and self.factor is not None:
                row["sx_interior"], row["sy_interior"] = float(std[i, 0]), float(std[i, 1])
                row["interior_factor"] = self.factor[i].tolist()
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
        factor = None
        x, y = ph.x, ph.y
        if interiors is not None:
            io = interiors.get(ph.photo)
            if io is None:
                raise InputError(f"photo '{ph.photo}' has no marks in {marks_source}; "
                                 f"expected its fiducials there as rows "
                                 f"'{ph.photo},FIDUCIAL,x,y'",
                                 source=ph.source, line=ph.first_line)
            factor = interior_factor(camera, io, x, y)
            x, y = io.to_fiducial(x, y)
        refined = refine(camera, x, y)
        _finite_or_refuse(ph, refined)
        out.append(RefinedPhoto(ph.photo, ph.source, ph.points, ph.lines, refined, io, factor))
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
    every photo through its interior orientation (with marks) and the refinement, with the
    factor (2 N, m) of the interior part of their covariance as ``cov_factor`` (rows x, y
    of every row, a block of columns per photo; None without one).  A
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
    factor = None
    ks = [0 if rp.factor is None else rp.factor.shape[2] for rp in refined]
    if any(ks):
        factor = np.zeros((2 * sum(len(rp.points) for rp in refined), sum(ks)))
        row = col = 0
        for rp, k in zip(refined, ks):
            n = len(rp.points)
            if rp.factor is not None:
                factor[row:row + 2 * n, col:col + k] = rp.factor.reshape(2 * n, k)
            row += 2 * n
            col += k
    return Observations(
        photos[0].source, tuple(rp.photo for rp in refined for _ in rp.points),
        tuple(p for rp in refined for p in rp.points),
        np.concatenate([rp.refined.x for rp in refined]),
        np.concatenate([rp.refined.y for rp in refined]),
        sigma, tuple(line for rp in refined for line in rp.lines), dict(photos[0].meta),
        cov_factor=factor)
