"""Rotation matrices of the photogrammetric convention (Wolf & Dewitt, Kraus).

Convention, used everywhere in ``roorient.relative.iterate`` and ``roorient.relative.coplanarity``:

* image coordinates are right-handed with the image plane at z = -c, so a
  measured point (x, y) has the image vector u = (x, y, -c);
* omega is about x, phi about y, kappa about z;
* M = M_kappa @ M_phi @ M_omega is the *object-to-image* rotation: the image
  vector of an object point P seen from the projection centre C is
  u ~ M (P - C); the ray in object (model) space is r = M^T u.

Each elementary matrix rotates the *axes* (a passive rotation)::

    M_omega = [[1, 0, 0], [0, cos w, sin w], [0, -sin w, cos w]]
    M_phi   = [[cos p, 0, -sin p], [0, 1, 0], [sin p, 0, cos p]]
    M_kappa = [[cos k, sin k, 0], [-sin k, cos k, 0], [0, 0, 1]]

so increasing omega turns the bundle (r = M^T u) actively and right-handedly
about the model X axis; phi turns it about the once-rotated y axis and kappa
about the camera's own z axis.  Angles in radians.
"""

from __future__ import annotations

import numpy as np


def m_omega(w: float) -> np.ndarray:
    c, s = np.cos(w), np.sin(w)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def m_phi(p: float) -> np.ndarray:
    c, s = np.cos(p), np.sin(p)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def m_kappa(k: float) -> np.ndarray:
    c, s = np.cos(k), np.sin(k)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_matrix(omega: float, phi: float, kappa: float) -> np.ndarray:
    """M = M_kappa M_phi M_omega (object to image)."""
    return m_kappa(kappa) @ m_phi(phi) @ m_omega(omega)


def rotation_derivatives(omega: float, phi: float, kappa: float) -> tuple[np.ndarray, ...]:
    """dM/domega, dM/dphi, dM/dkappa (analytic)."""
    mw, mp, mk = m_omega(omega), m_phi(phi), m_kappa(kappa)
    cw, sw = np.cos(omega), np.sin(omega)
    cp, sp = np.cos(phi), np.sin(phi)
    ck, sk = np.cos(kappa), np.sin(kappa)
    dmw = np.array([[0.0, 0.0, 0.0], [0.0, -sw, cw], [0.0, -cw, -sw]])
    dmp = np.array([[-sp, 0.0, -cp], [0.0, 0.0, 0.0], [cp, 0.0, -sp]])
    dmk = np.array([[-sk, ck, 0.0], [-ck, -sk, 0.0], [0.0, 0.0, 0.0]])
    return mk @ mp @ dmw, mk @ dmp @ mw, dmk @ mp @ mw


def angles_from_matrix(m: np.ndarray) -> tuple[float, float, float]:
    """(omega, phi, kappa) of M = M_kappa M_phi M_omega, with |phi| <= pi/2.

    m31 = sin phi, m32 = -sin omega cos phi, m33 = cos omega cos phi,
    m21 = -cos phi sin kappa, m11 = cos phi cos kappa.
    """
    m = np.asarray(m, float)
    phi = float(np.arcsin(np.clip(m[2, 0], -1.0, 1.0)))
    omega = float(np.arctan2(-m[2, 1], m[2, 2]))
    kappa = float(np.arctan2(-m[1, 0], m[0, 0]))
    return omega, phi, kappa


def small_rotation(axis_angle: np.ndarray) -> np.ndarray:
    """The active rotation exp([t]x) by the rotation vector t (Rodrigues)."""
    t = np.asarray(axis_angle, float)
    angle = float(np.linalg.norm(t))
    k = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    if angle < 1e-300:
        return np.eye(3)
    s = np.sin(angle) / angle
    c = (1.0 - np.cos(angle)) / angle**2
    return np.eye(3) + s * k + c * (k @ k)
