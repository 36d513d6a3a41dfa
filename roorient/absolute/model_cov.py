"""The covariance of a model read from an orient record (docs/strips.md, "The model's
precision").

An orient record carries the std and correlation of its elements theta = (by, bz, omega,
phi, kappa) and every point's sX, sY, sZ, which ``roorient.relative.precision`` found as

    C_P = J_theta C_theta J_theta^T + sigma_u^2 J_u J_u^T

(J = d P / d theta and d P / d u of the rays' intersection ``roorient.relative.rays``,
u = the point's four image coordinates).  The part through theta is shared by every
point and by the right camera, so the points are correlated; the part through u is each
point's own.  This module rebuilds the full covariance of the model's cameras and points
from the record:

* the image coordinates u of each point are its projection into the two cameras (left at
  the origin with M = I, right at (bx, by, bz) with M2(omega, phi, kappa); image plane at
  z = -c), the model point being the intersection of those rays;
* J_theta and J_u are ``roorient.relative.precision.point_jacobians`` (central
  differences of the intersection, the one function the pair's point std use);
* sigma_u^2 of each point is the least-squares fit of sX^2, sY^2, sZ^2 minus the theta
  part to the diagonal of J_u J_u^T (clipped at 0);
* Sigma_z = J C_theta J^T + blockdiag(sigma_u^2 J_u J_u^T), z = the cameras' X, Y, Z,
  omega, phi, kappa (the left camera fixed: its rows are zero; the right one's Y, Z are
  by, bz and its angles are theta's), then the points' X, Y, Z.

As in ``roorient.relative.precision`` the small correlation between theta and a point's
own image coordinates is neglected.  For the collinearity criterion, whose point std come
from its bundle, the same rebuild is a first-order approximation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.io.model_input import OrientPrecision
from roorient.relative.precision import point_jacobians
from roorient.rotation import rotation_matrix

HOW = ("rebuilt from the orient record: the elements' covariance (std and correlation) "
       "carried to the cameras and every point (shared, so the points are correlated), "
       "plus each point's own part from its image coordinates, fitted to its sX, sY, sZ "
       "(roorient.absolute.model_cov)")


def image_coordinates(prec: OrientPrecision, xyz: np.ndarray) -> list[np.ndarray]:
    """x1, y1, x2, y2 of the model points projected into the two cameras."""
    c, th = prec.focal, prec.theta
    xyz = np.asarray(xyz, float)
    u2 = (xyz - np.array([prec.bx, th[0], th[1]])) @ rotation_matrix(*th[2:]).T
    with np.errstate(divide="ignore", invalid="ignore"):
        return [-c * xyz[:, 0] / xyz[:, 2], -c * xyz[:, 1] / xyz[:, 2],
                -c * u2[:, 0] / u2[:, 2], -c * u2[:, 1] / u2[:, 2]]


def orient_model_cov(prec: OrientPrecision, xyz: np.ndarray) -> np.ndarray | None:
    """(12 + 3N, 12 + 3N): Sigma_z of the two cameras and the N points (see the module
    docstring); None when the points cannot be projected into both cameras."""
    xyz = np.asarray(xyz, float)
    n = len(xyz)
    u = image_coordinates(prec, xyz)
    if not all(np.isfinite(a).all() for a in u):
        return None
    j_t, j_u = point_jacobians(u, prec.focal, prec.bx, prec.theta)
    assert j_t is not None
    if not (np.isfinite(j_t).all() and np.isfinite(j_u).all()):
        return None
    shared = np.einsum("nij,jk,nik->ni", j_t, prec.theta_cov, j_t)  # diag of the theta part
    own = np.einsum("nij,nij->ni", j_u, j_u)  # diag of J_u J_u^T
    rest = prec.point_sd**2 - shared
    var_u = np.clip(np.sum(own * rest, axis=1) / np.maximum(np.sum(own * own, axis=1),
                                                             1e-300), 0.0, None)
    jac = np.zeros((12 + 3 * n, 5))
    jac[7, 0] = jac[8, 1] = 1.0  # the right camera's Y = by, Z = bz
    jac[9:12, 2:5] = np.eye(3)  # its angles
    jac[12:] = j_t.reshape(3 * n, 5)
    cov: np.ndarray = jac @ prec.theta_cov @ jac.T
    blocks = var_u[:, None, None] * (j_u @ np.swapaxes(j_u, 1, 2))
    for i in range(n):
        cov[12 + 3 * i:15 + 3 * i, 12 + 3 * i:15 + 3 * i] += blocks[i]
    return cov


@dataclass(frozen=True)
class ModelCovariance:
    """Sigma_z of a model in the blocks the absolute orientation reads
    (``roorient.absolute.precision``): z = the cameras' X, Y, Z, omega, phi, kappa, then
    the points' X, Y, Z.  Each camera's 6 x 6 and each point's 3 x 3 block, and the
    covariance of every z with the coordinates of the ``tracked`` points (the control:
    model point rows).  A strip gives these in linear time
    (``roorient.strip.propagate``'s ``track``); a whole matrix is cut into them
    (``of_matrix``)."""

    camera: np.ndarray  # (C, 6, 6)
    point: np.ndarray  # (P, 3, 3)
    tracked: tuple[int, ...]  # model point rows
    cross: np.ndarray  # (6 C + 3 P, 3 T): Cov(z, X, Y, Z of each tracked point)

    @classmethod
    def of_matrix(cls, cov: np.ndarray, n_cam: int, rows: Any) -> ModelCovariance:
        """The blocks of a whole (6 C + 3 P)^2 matrix, tracking the point ``rows``."""
        cov = np.asarray(cov, float)
        n_pts = (len(cov) - 6 * n_cam) // 3
        cam = np.array([cov[6 * j:6 * j + 6, 6 * j:6 * j + 6] for j in range(n_cam)])
        o = 6 * n_cam
        pts = np.array([cov[o + 3 * i:o + 3 * i + 3, o + 3 * i:o + 3 * i + 3]
                        for i in range(n_pts)]).reshape(n_pts, 3, 3)
        tracked = tuple(dict.fromkeys(int(r) for r in rows))
        cols = (o + 3 * np.array(tracked, int)[:, None] + np.arange(3)).ravel()
        return cls(cam.reshape(n_cam, 6, 6), pts, tracked, cov[:, cols])

    def columns(self, rows: Any) -> np.ndarray:
        """The columns of ``cross`` that hold the points ``rows`` (each tracked)."""
        at = {r: i for i, r in enumerate(self.tracked)}
        missing = [int(r) for r in rows if int(r) not in at]
        if missing:
            raise ValueError(f"model point rows {missing} are not tracked by this "
                             "covariance; expected the control points among its tracked")
        return (3 * np.array([at[int(r)] for r in rows], int)[:, None]
                + np.arange(3)).ravel()

    def control_block(self, rows: Any) -> np.ndarray:
        """(3N, 3N): the covariance of the points ``rows``' coordinates."""
        o = 6 * len(self.camera)
        z = (o + 3 * np.asarray(rows, int)[:, None] + np.arange(3)).ravel()
        return np.asarray(self.cross[np.ix_(z, self.columns(rows))])
