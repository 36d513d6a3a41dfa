"""``--sigma-image S``: the std of every image coordinate, given once (issue 24).

Each criterion derives the std of its own observations from S, as from a sigma
column (``roorient.relative.iterate``, ``coplanarity``, ``collinearity``):

* parallax: the y-parallax p_Y = Y1 - Y2 of eq. (1), sigma(p_Y) = S |d p_Y / d(x1, y1,
  x2, y2)|, about sqrt(2) S times the image-to-model scale for a near-normal pair;
* coplanarity: the determinant f = B . (r1 x r2), sigma(f) = S |grad f|;
* collinearity: the four image coordinates, each with sigma S.

m0 is then a ratio to these std, and sigma0 the a priori std of unit weight: 1 unless
``--sigma0`` says otherwise.  Without S (and without a sigma column) the weights are 1 and
sigma0 is in the unit of each criterion's own observation (docs/orient.md#weights).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, TypeVar, cast

import numpy as np

from roorient.errors import InputError

T = TypeVar("T")


def with_sigma_image(data: T, sigma_image: float | None) -> T:
    """``data`` (an ``ImagePair`` or the strip's ``Observations``) with every image
    coordinate's std S; unchanged when S is None.  A file with its own sigma column and
    S as well is an error: one of the two gives the weights."""
    if sigma_image is None:
        return data
    if not (math.isfinite(sigma_image) and sigma_image > 0):
        raise InputError(f"--sigma-image {sigma_image}; expected a positive std of an image "
                         "coordinate")
    d: Any = data
    if d.sigma is not None:
        raise InputError("the file has a sigma column and --sigma-image is given; expected "
                         "one of the two (both are the std of the image coordinates)",
                         source=d.source)
    n = len(d.x1 if hasattr(d, "x1") else d.x)
    return cast(T, replace(d, sigma=np.full(n, float(sigma_image))))


def sigma0_for(sigma0: float | None, sigma_image: float | None) -> float | None:
    """The a priori sigma0: as given, else 1 when the image std are known (S)."""
    return 1.0 if sigma0 is None and sigma_image is not None else sigma0


def sigma0_hint(sigma0: float | None, sigma_image: float | None, weighted: bool,
                criterion: str, passed: bool | None) -> str | None:
    """The likely slip behind a failed global test: ``--sigma0 S`` given as an image
    coordinate's std to a criterion whose unit-weight observation is something else
    (the y-parallax, the coplanarity determinant).  None when nothing suggests it."""
    if sigma0 is None or sigma_image is not None or weighted or passed is not False:
        return None
    if criterion == "collinearity":
        return None  # its observations are the image coordinates: sigma0 is theirs
    what = ("a y-parallax (about sqrt(2) times an image coordinate's)"
            if criterion == "parallax" else "the coplanarity determinant")
    return (f"--sigma0 {sigma0:g} is the a priori std of {what} with unit weights; "
            f"for the image coordinates' std give --sigma-image {sigma0:g}")
