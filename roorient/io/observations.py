"""The one reader of image observations in long form: ``photo, point, x, y[, sigma]``.

One row per measured image point of a photo (``OBSERVATIONS`` of ``roorient.io.kinds``),
several photos per file (a pair, a strip, a block).  The rows may come in any order, by
photo or by point alike: row order is no information, and the rows of a photo are
gathered wherever they are.  Before the header, ``# key: value`` lines:

* ``focal`` (also ``c``, ``f``, ``focal_length``, ``principal_distance``): the principal
  distance c, in the unit of the coordinates;
* ``bx``: the base of the first pair (the first two photos in the order of their first
  rows), in the unit;
* ``unit``: the length unit of the coordinates, of c and of bx.

``sigma`` is the standard deviation of each image coordinate (x and y) of its row, in the
unit (a header ``sigma [µm]`` is converted).  Without it every coordinate has weight 1.

``read_observations`` is the entry point: an ``ObservationFile`` (frozen) with the photos
(``PhotoRows`` of ``roorient.io.marks``: points, x, y, sigma, lines, and the failure of a
photo with a bad row), the metadata and its numbers, checked here (a focal or bx that is
no positive number is an ``InputError`` naming FILE:LINE, exit 2).  Its
``observations()`` is the per-row form a strip is oriented from (``Observations``), and
``pick_pair`` chooses two photos that share at least ``MIN_SHARED`` points;
``Observations.pair`` is the ``ImagePair`` of two photos on the points they share.
``orient``, ``refine``, ``strip`` and every later command read the long form here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import IO

import numpy as np

from roorient.errors import InputError, shown
from roorient.io.images import FOCAL_KEYS, ImagePair
from roorient.io.kinds import OBSERVATIONS
from roorient.io.marks import PhotoRows, read_photos

#: the fewest points two photos must share to make a pair (five elements)
MIN_SHARED = 5


def meta_positive(meta: dict[str, str], key: str, source: str,
                  line: int | None = None) -> float | None:
    """The positive number of a ``# key: value`` line (None when there is none); ``90,5``
    is 90.5.  Anything else is an ``InputError`` naming the file and line."""
    if key not in meta:
        return None
    text = meta[key].strip()
    if text.count(",") == 1 and "." not in text:
        text = text.replace(",", ".")  # a decimal comma
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"metadata '{key}' is {shown(meta[key])}; expected a positive number",
                         source=source, line=line)
    return value


def focal_key(meta: dict[str, str]) -> str | None:
    """The metadata key that gives the principal distance (``FOCAL_KEYS``), or None."""
    return next((k for k in FOCAL_KEYS if k in meta), None)


@dataclass(frozen=True)
class Observations:
    """Image observations in long form, one entry per row: a strip's input.

    The rows of a photo are together, photos in the order of their first rows (as
    ``ObservationFile.observations`` makes them).  ``meta`` holds the ``# key: value``
    lines; ``focal``, ``bx`` and ``unit`` are read from it."""

    source: str
    photos: tuple[str, ...]  # per row
    points: tuple[str, ...]  # per row
    x: np.ndarray
    y: np.ndarray
    sigma: np.ndarray | None  # per row: the std of x and of y; None: weight 1
    lines: tuple[int, ...]
    meta: dict[str, str] = field(default_factory=dict)

    def photo_order(self) -> tuple[str, ...]:
        """The photos in the order of their first row."""
        return tuple(dict.fromkeys(self.photos))

    @property
    def focal(self) -> float | None:
        """c of a ``# focal:`` line (or an alias of ``FOCAL_KEYS``), else None."""
        key = focal_key(self.meta)
        return None if key is None else meta_positive(self.meta, key, self.source)

    @property
    def bx(self) -> float | None:
        """The first pair's base of a ``# bx:`` line, else None."""
        return meta_positive(self.meta, "bx", self.source)

    @property
    def unit(self) -> str:
        return self.meta.get("unit", "unspecified")

    @cached_property
    def rows_of(self) -> dict[str, dict[str, int]]:
        """photo -> point -> its row, built once (a strip asks for every pair)."""
        out: dict[str, dict[str, int]] = {}
        for i, (ph, pt) in enumerate(zip(self.photos, self.points)):
            out.setdefault(ph, {})[pt] = i
        return out

    def pair(self, left: str, right: str, *, focal: float | None = None) -> ImagePair:
        """The ``ImagePair`` of two photos on the points they share, in the order of the
        left photo's rows.  A point's sigma is sqrt((s_left² + s_right²) / 2), the std of
        a coordinate that gives its y-parallax the variance s_left² + s_right²; None
        without a sigma column.  No bx: the caller gives it (or the mean x-parallax)."""
        rows_l = self.rows_of.get(left, {})
        rows_r = self.rows_of.get(right, {})
        common = [p for p in rows_l if p in rows_r]
        i1 = np.array([rows_l[p] for p in common], int)
        i2 = np.array([rows_r[p] for p in common], int)
        sig = None
        if self.sigma is not None:
            sig = np.sqrt(0.5 * (self.sigma[i1] ** 2 + self.sigma[i2] ** 2))
        return ImagePair(name=f"{left}-{right}", source=self.source, points=tuple(common),
                         x1=self.x[i1], y1=self.y[i1], x2=self.x[i2], y2=self.y[i2],
                         sigma=sig, focal=focal, unit=self.unit,
                         lines=tuple(self.lines[i] for i in i1) if self.lines else (),
                         meta=dict(self.meta))


@dataclass(frozen=True)
class ObservationFile:
    """A long-form observations file as read: its photos, metadata and their numbers."""

    source: str
    photos: tuple[PhotoRows, ...]  # in the order of their first rows
    meta: dict[str, str] = field(default_factory=dict)
    meta_lines: dict[str, int] = field(default_factory=dict)
    focal: float | None = None  # '# focal:' (or an alias)
    bx: float | None = None  # '# bx:', the base of the first pair
    unit: str = "unspecified"  # '# unit:'

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(ph.photo for ph in self.photos)

    @cached_property
    def by_id(self) -> dict[str, PhotoRows]:
        return {ph.photo: ph for ph in self.photos}

    @cached_property
    def point_sets(self) -> dict[str, frozenset[str]]:
        """photo -> its point ids, built once (choosing a pair of a block asks often)."""
        return {ph.photo: frozenset(ph.points) for ph in self.photos}

    def photo(self, photo: str) -> PhotoRows | None:
        return self.by_id.get(photo)

    @property
    def has_sigma(self) -> bool:
        return bool(self.photos) and all(ph.sigma is not None for ph in self.photos)

    def shared(self, a: str, b: str) -> tuple[str, ...]:
        """The points of photo ``a`` that photo ``b`` has too, in ``a``'s order."""
        pa, other = self.photo(a), self.point_sets.get(b)
        if pa is None or other is None:
            return ()
        return tuple(p for p in dict.fromkeys(pa.points) if p in other)

    def pick_pair(self, left: str | None = None, right: str | None = None) -> tuple[str, str]:
        """Two photos that share at least ``MIN_SHARED`` points: ``left`` and ``right``
        when given; with ``left`` alone the first photo after it (in the order of first
        rows, then the nearest before it) that shares that many, with ``right`` alone the
        nearest one before it (then after); neither: the first two photos that do.
        ``InputError`` when the photos are unknown or share too few points."""
        order = self.ids
        for flag, pid in (("--left", left), ("--right", right)):
            if pid is not None and pid not in order:
                raise InputError(f"has no photo '{pid}' ({flag}); expected one of the photos "
                                 f"{', '.join(order)}", source=self.source)
        if left is not None and left == right:
            raise InputError(f"--left and --right are both '{left}'; expected two photos",
                             source=self.source)
        if len(order) < 2:
            raise InputError(f"has {len(order)} photo ({', '.join(order)}); expected at least "
                             "two photos that share 5 points", source=self.source)
        if left is not None and right is not None:
            n = len(self.shared(left, right))
            if n < MIN_SHARED:
                raise InputError(f"photos '{left}' and '{right}' share {n} point"
                                 f"{'' if n == 1 else 's'}; expected at least {MIN_SHARED} "
                                 "points measured in both", source=self.source)
            return left, right
        given = left if left is not None else right
        if given is not None:  # the next photo after a left one, the nearest before a right
            i = order.index(given)
            after, before = list(order[i + 1:]), list(order[:i])
            others = after + before[::-1] if left is not None else before[::-1] + after
            sets = self.point_sets
            for other in others:
                if len(sets[given] & sets[other]) >= MIN_SHARED:
                    return (given, other) if left is not None else (other, given)
            raise InputError(f"no photo shares {MIN_SHARED} points with photo '{given}'; "
                             f"expected a pair of photos with at least {MIN_SHARED} points "
                             "measured in both", source=self.source)
        sets = self.point_sets
        for i, a in enumerate(order):
            for b in order[i + 1:]:
                if len(sets[a] & sets[b]) >= MIN_SHARED:
                    return a, b
        raise InputError(f"no two photos share {MIN_SHARED} points; expected a pair of "
                         f"photos with at least {MIN_SHARED} points measured in both",
                         source=self.source)

    def left_out(self, left: str, right: str) -> str | None:
        """A note of the points of each photo that the pair leaves out (measured in one
        of the two only), or None when every point is in both."""
        n = len(self.shared(left, right))
        parts = []
        for pid in (left, right):
            ph = self.photo(pid)
            k = len(self.point_sets[pid]) - n if ph is not None else 0
            if k:
                parts.append(f"{k} point{'' if k == 1 else 's'} of photo '{pid}'")
        if not parts:
            return None
        return (f"pair {left}-{right}: {n} points measured in both photos; left out "
                f"{' and '.join(parts)} not measured in the other")

    def observations(self, photos: Iterable[str] | None = None) -> Observations:
        """The per-row form of the photos (all, or ``photos`` in that order), for a strip.
        A photo with a bad row stops it (``InputError`` naming FILE:LINE)."""
        chosen = list(self.photos) if photos is None else [
            ph for pid in photos for ph in (self.photo(pid),) if ph is not None]
        for ph in chosen:
            if ph.error is not None:
                raise InputError(ph.error, source=ph.source, line=ph.error_line)
        sigma = None
        if chosen and all(ph.sigma is not None for ph in chosen):
            sigma = np.concatenate([ph.sigma for ph in chosen if ph.sigma is not None])
        empty = np.empty(0)
        return Observations(
            self.source, tuple(ph.photo for ph in chosen for _ in ph.points),
            tuple(p for ph in chosen for p in ph.points),
            np.concatenate([ph.x for ph in chosen]) if chosen else empty,
            np.concatenate([ph.y for ph in chosen]) if chosen else empty,
            sigma, tuple(line for ph in chosen for line in ph.lines), dict(self.meta))


def read_observations(source: str | Path | IO[bytes] | IO[str], *, name: str | None = None,
                      warnings: list[str] | None = None) -> ObservationFile:
    """Read a long-form observations file (a path or a stream; see the module docstring).
    A file that cannot be read raises ``InputError`` (exit 2); a bad row fails its photo."""
    photos, pre, label = read_photos(OBSERVATIONS, source, name, warnings)
    key = focal_key(pre.meta)
    focal = None if key is None else meta_positive(pre.meta, key, label,
                                                   pre.meta_lines.get(key))
    bx = meta_positive(pre.meta, "bx", label, pre.meta_lines.get("bx"))
    return ObservationFile(label, tuple(photos), dict(pre.meta), dict(pre.meta_lines), focal,
                           bx, pre.meta.get("unit", "unspecified"))
