"""The collinearity equations and their analytic derivatives, once for the whole chain.

Convention (``roorient.rotation``; docs/bundle.md says the same): a photo has its
projection centre C and the object-to-image rotation M = R3(kappa) R2(phi) R1(omega)
(``rotation_matrix(omega, phi, kappa)``); an object point P has the camera vector

    v = M (P - C)

and the image coordinates, reduced to the principal point, with the image plane at
z = -c (c the principal distance, in the unit of x and y)

    x = -c v_x / v_z,   y = -c v_y / v_z.

The pair's collinearity criterion (``roorient.relative.collinearity``) and the bundle
(``roorient.bundle``) use these functions; every array has a leading axis over the
observations (one row per image point), so nothing loops in Python over the points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.rotation import rotation_derivatives, rotation_matrix


def image_coordinates(v: np.ndarray, c: float) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) image coordinates of camera vectors v (N, 3) and d(x, y)/dv (N, 2, 3)."""
    xy = -c * v[:, :2] / v[:, 2:3]
    d = np.zeros((len(v), 2, 3))
    d[:, 0, 0] = d[:, 1, 1] = -c / v[:, 2]
    d[:, :, 2] = c * v[:, :2] / v[:, 2:3] ** 2
    return xy, d


def rotations(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M (K, 3, 3) and dM / d(omega, phi, kappa) (K, 3, 3, 3; the last axis the angle)
    of K photos' angles (K, 3)."""
    a = np.asarray(angles, float).reshape(-1, 3)
    m = np.zeros((len(a), 3, 3))
    dm = np.zeros((len(a), 3, 3, 3))
    for k, (om, ph, ka) in enumerate(a):
        m[k] = rotation_matrix(om, ph, ka)
        dm[k] = np.stack(rotation_derivatives(om, ph, ka), axis=-1)
    return m, dm


@dataclass(frozen=True)
class Projection:
    """The image coordinates of N observations and their derivatives."""

    xy: np.ndarray  # (N, 2)
    d_centre: np.ndarray  # (N, 2, 3): d(x, y) / d(X_C, Y_C, Z_C)
    d_angles: np.ndarray  # (N, 2, 3): d(x, y) / d(omega, phi, kappa)
    d_point: np.ndarray  # (N, 2, 3): d(x, y) / d(X, Y, Z) of the object point
    depth: np.ndarray  # (N,) v_z: negative for a point in front of the camera

    @property
    def d_photo(self) -> np.ndarray:
        """(N, 2, 6): d(x, y) / d(X_C, Y_C, Z_C, omega, phi, kappa)."""
        return np.concatenate([self.d_centre, self.d_angles], axis=2)


def project(m: np.ndarray, dm: np.ndarray, centre: np.ndarray, xyz: np.ndarray, c: float
            ) -> Projection:
    """The collinearity equations of N observations: ``m`` (N, 3, 3) and ``dm``
    (N, 3, 3, 3) the rotation of each observation's photo and its derivatives
    (``rotations``, indexed by photo), ``centre`` (N, 3) its projection centre, ``xyz``
    (N, 3) the object point."""
    rel = np.asarray(xyz, float) - np.asarray(centre, float)
    v = (m @ rel[:, :, None])[:, :, 0]
    xy, d = image_coordinates(v, c)
    d_point = d @ m
    # d (dM/da (P - C)): matmul, not einsum (a 3-operand einsum was the bundle's slowest step)
    d_angles = d @ (np.swapaxes(dm, 2, 3) @ rel[:, None, :, None])[..., 0]
    return Projection(xy, -d_point, d_angles, d_point, v[:, 2])
