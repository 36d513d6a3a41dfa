"""The input of ``roorient orient``: a pair file (x1, y1, x2, y2), or the long form of the
raw chain (photo, point, x, y) with ``--left/--right``, ``--camera`` and ``--marks``.

The long form is read when the header has a ``photo`` column, or when one of
``--left``, ``--right``, ``--camera``, ``--marks`` is given.  Without ``--camera`` its
coordinates are taken as already refined (reduced to the principal point, in the unit of
c); with ``--camera`` they are refined (``roorient refine``) and c is the camera's; with
``--marks`` each photo first goes through its interior orientation.  The file is read by
the one reader of the long form (``roorient.io.observations``: its sigma column and its
``# focal:``, ``# bx:``, ``# unit:`` lines, rows in any order).  The two photos are
``--left`` and ``--right``; a missing one is the first photo that shares at least 5 points
with the other, neither the first two photos that do.  The pair is the points the two
share; how many of each photo are left out is a warning (stderr and the record).
"""

from __future__ import annotations

import io
from typing import IO, Any

from roorient.errors import InputError, RoorientError
from roorient.io.images import ImagePair

LONG_FLAGS = ("left", "right", "camera", "marks")


def _has_photo_column(path: str | IO[bytes]) -> bool:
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
    stdin = None
    if file == "-":  # its header decides the reader as a file's does
        from roorient.cli.stdin import with_head

        head, stdin = with_head()
    long_form = any(s[k] is not None for k in LONG_FLAGS) or (
        _has_photo_column(io.BytesIO(head) if stdin is not None else file))
    if not long_form:
        if stdin is not None:
            return read_image_pair(stdin, name="<stdin>", warnings=warnings)
        return read_image_pair(file, warnings=warnings)
    return _long_pair(s, warnings, stdin)


def _long_pair(s: Any, warnings: list[str], stdin: IO[bytes] | None = None) -> ImagePair:
    from dataclasses import replace

    from roorient.cli.stdin import once, source
    from roorient.interior.raw import interior_of, refined_observations
    from roorient.io.camera import read_camera
    from roorient.io.marks import read_marks
    from roorient.io.observations import read_observations

    once(FILE=s["file"], **{"--marks": s["marks"]})
    src, name = (stdin, "<stdin>") if stdin is not None else source(s["file"])
    read = read_observations(src, name=name, warnings=warnings)
    left, right = read.pick_pair(s["left"], s["right"])
    note = read.left_out(left, right)
    if note is not None:
        warnings.append(note)
    if s["marks"] is not None and s["camera"] is None:
        raise InputError("--marks needs --camera: the calibrated fiducials are in it",
                         source=s["marks"])
    chosen = [ph for ph in read.photos if ph.photo in (left, right)]
    if s["camera"] is not None:  # refined here: c is the camera's, the unit mm
        camera = read_camera(s["camera"])
        interiors = None
        if s["marks"] is not None:
            msrc, mname = source(s["marks"])
            marks = {ph.photo: ph for ph in read_marks(msrc, name=mname, warnings=warnings)}
            interiors = {ph.photo: interior_of(camera, marks[ph.photo],
                                               transform=s["transform"], sigma_measured=None)
                         for ph in chosen if ph.photo in marks}
        obs = refined_observations(camera, chosen, interiors, marks_source=s["marks"])
        pair = replace(obs.pair(left, right, focal=camera.focal), unit="mm")
    else:  # already refined: c and the unit from the file (or --focal)
        pair = read.observations((left, right)).pair(left, right, focal=read.focal)
    if read.bx is not None:  # '# bx:' is the base of the file's first pair
        first = read.ids[:2]
        if (left, right) == first:
            pair = replace(pair, bx=read.bx)
        elif s["bx"] is None:
            warnings.append(f"the file's '# bx: {read.meta['bx']}' is the base of its first "
                            f"pair {first[0]}-{first[1]}; pair {left}-{right} takes its mean "
                            "x-parallax (give --bx for another base)")
    return pair
