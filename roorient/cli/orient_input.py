"""The input of ``roorient orient``: a pair file (x1, y1, x2, y2), or the long form of the
raw chain (photo, point, x, y) with ``--left/--right``, ``--camera`` and ``--marks``.

The long form is read when the header has a ``photo`` column, or when one of
``--left``, ``--right``, ``--camera``, ``--marks`` is given.  Without ``--camera`` its
coordinates are taken as already refined (reduced to the principal point, in the unit of
c); with ``--camera`` they are refined (``roorient refine``) and c is the camera's; with
``--marks`` each photo first goes through its interior orientation.  The two photos are
``--left`` and ``--right``, by default the first two photos in file order.  Every point
must be measured in both photos.
"""

from __future__ import annotations

import sys
from typing import Any

from roorient.errors import InputError, RoorientError
from roorient.io.images import ImagePair

LONG_FLAGS = ("left", "right", "camera", "marks")


def _has_photo_column(path: str) -> bool:
    import codecs

    from roorient.io.kinds import OBSERVATIONS
    from roorient.io.table import detect_delimiter, open_source, split_fields

    try:
        stream, _, _ = open_source(path)  # UTF-16 with a BOM decoded
    except RoorientError:
        return False  # the pair reader says what is wrong with the file
    try:
        with codecs.getreader("utf-8-sig")(stream, "replace") as fh:
            for _ in range(1000):
                text = fh.readline()
                if not text:
                    return False
                text = text.strip()
                if text and not text.startswith("#"):
                    names = split_fields(text, detect_delimiter(text))
                    return any(OBSERVATIONS.canonical(n.strip()) == "photo" for n in names)
    except OSError:
        return False  # the pair reader says what is wrong with the file
    return False


def read_pair(s: Any, warnings: list[str]) -> ImagePair:
    """The ``ImagePair`` that the existing orient code runs on."""
    from roorient.io.images import read_image_pair

    if "transform" in s.given and s["marks"] is None:
        import click

        raise click.UsageError("--transform cannot be used without --marks: it is the "
                               "interior orientation of the marks")
    file = s["file"]
    long_form = any(s[k] is not None for k in LONG_FLAGS) or (
        file != "-" and _has_photo_column(file))
    if not long_form:
        if file == "-":
            return read_image_pair(sys.stdin.buffer, name="<stdin>", warnings=warnings)
        return read_image_pair(file, warnings=warnings)
    return _long_pair(s, warnings)


def _long_pair(s: Any, warnings: list[str]) -> ImagePair:
    from roorient.interior.raw import image_pair, interior_of, refine_photos, single_points
    from roorient.io.camera import Camera, read_camera
    from roorient.io.marks import PhotoRows, read_marks, read_observations

    file = s["file"]
    photos = read_observations(sys.stdin.buffer if file == "-" else file,
                               name="<stdin>" if file == "-" else None, warnings=warnings)
    label = photos[0].source
    by_id: dict[str, PhotoRows] = {}
    for ph in photos:
        by_id.setdefault(ph.photo, ph)
    order = list(by_id)
    left_id = s["left"] if s["left"] is not None else order[0]
    right_id = s["right"] if s["right"] is not None else (order[1] if len(order) > 1 else None)
    for flag, pid in (("--left", left_id), ("--right", right_id)):
        if pid is None or pid not in by_id:
            what = f"photo '{pid}' ({flag})" if pid is not None else "a second photo"
            raise InputError(f"has no {what}; expected one of the photos {', '.join(order)}",
                             source=label)
    if left_id == right_id:
        raise InputError(f"--left and --right are both '{left_id}'; expected two photos",
                         source=label)
    if s["marks"] is not None and s["camera"] is None:
        raise InputError("--marks needs --camera: the calibrated fiducials are in it",
                         source=s["marks"])
    if s["camera"] is not None:
        from roorient.plausible import camera_warnings

        camera = read_camera(s["camera"])
        warnings += camera_warnings(camera)
    else:  # already refined: an identity camera (no corrections, principal point 0, 0)
        camera = Camera(focal=s["focal"] or 1.0)
    chosen = [by_id[str(left_id)], by_id[str(right_id)]]
    interiors = None
    if s["marks"] is not None:
        marks = {ph.photo: ph for ph in read_marks(s["marks"], warnings=warnings)}
        interiors = {ph.photo: interior_of(camera, marks[ph.photo], transform=s["transform"],
                                           sigma_measured=None)
                     for ph in chosen if ph.photo in marks}
    left, right = refine_photos(camera, chosen, interiors, marks_source=s["marks"])
    single = single_points(left, right)
    if single:
        point, photo, line = single[0]
        other = right_id if photo == left_id else left_id
        more = f" (and {len(single) - 1} more)" if len(single) > 1 else ""
        raise InputError(f"point '{point}' of photo '{photo}' is not measured in photo "
                         f"'{other}'{more}; expected every point in both photos",
                         source=label, line=line)
    focal = camera.focal if s["camera"] is not None else None
    pair = image_pair(left, right, focal=focal or 0.0, name=f"{left_id}-{right_id}")
    if focal is None:  # the pair has no focal: --focal or the error of check_pair
        from dataclasses import replace

        pair = replace(pair, focal=None, unit="unspecified")
    return pair
