"""Equation (1)/(3) of Jochmann: the linearised y-parallax observation equation.

Conventions (the paper's, kept exactly):

* Model coordinates x, y, z have their origin at the left projection centre.
  x runs along the base towards the right projection centre at (b, 0, 0);
  z points towards the nadir, so points below the cameras have z > 0;
  y completes a right-handed system (with x along the flight and z down,
  +y is to the right of the flight direction).
* ``p_y`` is the y-parallax of a model point: the y of the right ray minus the
  y of the left ray, at the height of the point.
* The five elements describe the right projector's departure from a
  parallax-free orientation, as the parallax they produce:

      p_y = db_y - (y/z) db_z + (x - x_d) dkappa + y (x - x_d)/z dphi
            + ((z - z_d) + y (y - y_d)/z) domega                              (1)

  db_y, db_z are lengths (the unit of the coordinates); dkappa, dphi, domega
  are radians.  Rotations are about the centre (x_d, y_d, z_d).  To clear the
  parallax the operator applies the *negative* of the solved elements.
* Eq. (3) is (1) as an observation equation: v = A x - p_y, so v is the
  correction that makes the observation fit (p_y + v = A x).

The five columns of A are a1 .. a5 of eq. (3), in the order
db_y, db_z, dkappa, dphi, domega (``ELEMENTS``).  Every function here
broadcasts over leading axes, so the same code serves one model of shape (N,)
and a stack of models of shape (M, N).
"""

from __future__ import annotations

import numpy as np

#: element names, in the order of the columns of A (eq. 3)
ELEMENTS: tuple[str, ...] = ("db_y", "db_z", "dkappa", "dphi", "domega")
#: elements that are angles (radians); the others are lengths
ANGLES: frozenset[str] = frozenset({"dkappa", "dphi", "domega"})


def design_matrix(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, centre: np.ndarray
) -> np.ndarray:
    """Coefficients a1..a5 of eq. (3) for points (x, y, z) about ``centre``.

    ``x, y, z`` have shape (..., N); ``centre`` has shape (..., 3) holding
    (x_d, y_d, z_d).  Returns shape (..., N, 5).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    c = np.asarray(centre, dtype=float)
    x_d = c[..., 0:1]
    y_d = c[..., 1:2]
    z_d = c[..., 2:3]
    a = np.empty(x.shape + (5,), dtype=float)
    a[..., 0] = 1.0
    a[..., 1] = -y / z
    a[..., 2] = x - x_d
    a[..., 3] = y * (x - x_d) / z
    a[..., 4] = (z - z_d) + y * (y - y_d) / z
    return a


def diagonal_centre(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, p: np.ndarray | None = None
) -> np.ndarray:
    """The rotation centre that makes the first row of A^T P A vanish in a3, a5.

    With y_d = 0 (the paper's choice), sum p*a3 = 0 and sum p*a5 = 0 give

        x_d = sum(p x) / sum(p)                 -> eq. (9)  x_d = b/2
        z_d = sum(p (z + y^2/z)) / sum(p)       -> eq. (11)

    on the paper's symmetric layouts.  Returns shape (..., 3).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    if p is None:
        p = np.ones_like(x)
    sp = p.sum(axis=-1)
    out = np.empty(x.shape[:-1] + (3,), dtype=float)
    out[..., 0] = (p * x).sum(axis=-1) / sp
    out[..., 1] = 0.0
    out[..., 2] = (p * (z + y * y / z)).sum(axis=-1) / sp
    return out


def base_centre(base: np.ndarray | float) -> np.ndarray:
    """The right projection centre (b, 0, 0): the centre of the usual elements."""
    b = np.asarray(base, dtype=float)
    out = np.zeros(b.shape + (3,), dtype=float)
    out[..., 0] = b
    return out


def to_base_matrix(centre: np.ndarray, base: np.ndarray | float) -> np.ndarray:
    """Matrix T of the general eq. (2): x_base = T @ x_centre.

    Comparing eq. (1) for two centres (the constant and the -y/z terms must
    agree) gives

        db_y' = db_y + (b - x_d) dkappa - z_d domega
        db_z' = db_z - (b - x_d) dphi   + y_d domega

    with the angles unchanged.  The printed eq. (2) is the case x_d = b/2
    (then b - x_d = x_d) and y_d = 0.  Returns shape (..., 5, 5).
    """
    c = np.asarray(centre, dtype=float)
    b = np.asarray(base, dtype=float)
    t = np.zeros(c.shape[:-1] + (5, 5), dtype=float)
    idx = np.arange(5)
    t[..., idx, idx] = 1.0
    t[..., 0, 2] = b - c[..., 0]
    t[..., 0, 4] = -c[..., 2]
    t[..., 1, 3] = -(b - c[..., 0])
    t[..., 1, 4] = c[..., 1]
    return t


def predicted_parallax(
    elements: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, centre: np.ndarray
) -> np.ndarray:
    """p_y that the elements (db_y, db_z, dkappa, dphi, domega) produce, eq. (1)."""
    a = design_matrix(x, y, z, centre)
    return np.einsum("...nk,...k->...n", a, np.asarray(elements, dtype=float))


def reference_scale(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, p: np.ndarray | None = None
) -> np.ndarray:
    """The size each column of sqrt(P) A would have on a layout that fills the model.

    With L the extent of the points in plan (the larger of the x and y ranges)
    and Z their mean depth, the columns a1..a5 scale as 1, L/Z, L, L^2/Z, L^2/Z,
    times sqrt(sum p).  A column far smaller than this (say 1e-6 of it) means an
    element the points cannot determine, even when scaling the columns to unit
    length would hide it (points 1 nm off the base line still make a
    well-conditioned column-scaled matrix).  Shape (..., 5).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    if p is None:
        p = np.ones_like(x)
    big = np.maximum(np.ptp(x, axis=-1), np.ptp(y, axis=-1))
    depth = np.abs(z).mean(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(depth > 0, big / depth, 0.0)
    root = np.sqrt(np.asarray(p, dtype=float).sum(axis=-1))
    out = np.empty(x.shape[:-1] + (5,), dtype=float)
    out[..., 0] = root
    out[..., 1] = root * ratio
    out[..., 2] = root * big
    out[..., 3] = root * big * ratio
    out[..., 4] = root * big * ratio
    return out
