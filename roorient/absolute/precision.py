"""The object-space precision of an absolute orientation (docs/strips.md, "Object-space
precision").

The similarity r_o = lambda R r_m + t is fitted to the control coordinates l with the
model coordinates held fixed (``roorient.absolute.similarity``).  Its estimate is a
function of both, to first order (v = transformed - known, normal equations
A^T P (A dp + B dr_m - dl) = 0):

    dp = K (dl - B dr_m),  K = Q A^T P,  Q = (A^T P A)^-1,  B = d r_o / d r_m = lambda R

so Cov(p) = K Sigma_l K^T + K B Sigma_m B^T K^T: the control's covariance plus the
model's, carried through the fit (K Sigma_l K^T = sigma0^2 Q when the weights are the
control's own, 1 / s^2).  With a strip's covariance the weights are the inverse of the
full cofactor matrix diag(s^2) + B Sigma_m B^T / sigma0^2 of the control coordinates
(``model_cov_in_object``, B from a first fit with the control's own weights): the
model's precision and its correlations enter the fit, so that the control's sigmas can
be their own and the global test still holds.
Every object-space output y = g(p, z) -- a camera's
centre lambda R C_m + t and its angles (of M_m R^T), a point's lambda R r_m + t -- with z
the model (or strip) quantities, then has

    Cov(y) = G_p K Sigma_l K^T G_p^T + (G_z - G_p K B S) Sigma_z (G_z - G_p K B S)^T

(G = dg/dp, dg/dz; S picks the control points' model coordinates out of z; the control
and the image coordinates are independent).  Sigma_z is the strip's propagated
covariance (``roorient.strip.propagate``: photos' X, Y, Z, omega, phi, kappa, then the
points), correlations included; without it (a model from an orient record) the model is
taken as error-free and only the first term is given.  sigma0 is the fit's
(``Similarity.covariance``: a priori, else its m0).  The angle derivatives are central
differences (1e-7 rad); the rest is analytic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.absolute.model_cov import ModelCovariance
from roorient.absolute.similarity import Similarity, rotation_of
from roorient.rotation import angles_from_matrix, rotation_matrix

STEP = 1e-7  # rad, the central differences of the camera angles


@dataclass(frozen=True)
class ObjectPrecision:
    camera_std: np.ndarray  # (C, 6): X, Y, Z, omega, phi, kappa in object space
    point_std: np.ndarray  # (P, 3)
    params_cov: np.ndarray  # (7, 7) of the similarity, the model's covariance included
    with_model: bool  # False: the model coordinates taken as error-free
    camera_parts: np.ndarray | None = None  # (C, 2, 6): the control's part, the model's
    point_parts: np.ndarray | None = None  # (P, 2, 3): the control's part, the model's


def _object_angles(ang_m: np.ndarray, ang_p: np.ndarray, angles: str) -> np.ndarray:
    m_o = rotation_matrix(*(float(a) for a in ang_m)) @ rotation_of(ang_p, angles).T
    return np.array(angles_from_matrix(m_o))


def _angle_jacobians(ang_m: np.ndarray, ang_p: np.ndarray, angles: str
                     ) -> tuple[np.ndarray, np.ndarray]:
    """d angles(M_m R^T) / d angles_m and / d (omega, phi, kappa) of the similarity."""
    out = []
    for which in (0, 1):
        jac = np.empty((3, 3))
        for j in range(3):
            up = [ang_m.copy(), ang_p.copy()]
            dn = [ang_m.copy(), ang_p.copy()]
            up[which][j] += STEP
            dn[which][j] -= STEP
            jac[:, j] = (_object_angles(up[0], up[1], angles)
                         - _object_angles(dn[0], dn[1], angles)) / (2 * STEP)
        out.append(jac)
    return out[0], out[1]


def model_cov_in_object(sim: Similarity, model_cov: ModelCovariance,
                        control_rows: np.ndarray) -> np.ndarray:
    """(3N, 3N): the covariance of the control points' model coordinates at object scale
    and orientation, B Sigma_m B^T (B = lambda R per point), at the similarity ``sim``."""
    lr = float(sim.params[0]) * sim.rotation
    big = np.kron(np.eye(len(control_rows)), lr)
    out: np.ndarray = big @ model_cov.control_block(control_rows) @ big.T
    return out


def object_precision(sim: Similarity, control_rows: np.ndarray, centres: np.ndarray,
                     rotations: np.ndarray, xyz: np.ndarray,
                     model_cov: ModelCovariance | None = None,
                     control_sd: np.ndarray | None = None) -> ObjectPrecision:
    """The std in object space (see the module docstring).

    ``control_rows``: the model point index of each of ``sim.points``; z is laid out as
    the cameras' X, Y, Z, omega, phi, kappa (angles of their M_m), then the points'
    X, Y, Z (``model_cov``: its blocks, the control points tracked).  ``control_sd``
    (N, 3): the control's own std (times sigma0) when the fit's weights are not theirs
    alone (they hold the model's precision too): the control part is then
    K Sigma_l K^T instead of sigma0^2 Q.

    G_z is block-diagonal (each camera's and each point's own), and K B S is nonzero on
    the control points' coordinates only, so diag(J Sigma_z J^T), J = G_z - G_p K B S,
    needs Sigma_z's diagonal blocks and its columns of the control points: linear in
    the size of the model."""
    p = sim.params
    lam, r = float(p[0]), sim.rotation
    n_cam, n_pts = len(centres), len(xyz)
    used = sim.used.ravel()
    m_ctrl = xyz[control_rows]
    a = sim.design(m_ctrl).reshape(-1, 7)[used]
    k_mat = sim.cofactor @ a.T @ sim.p_used  # (7, n_used)
    # d (transformed control) / d (control points' model coordinates): lambda R each
    b_c = np.kron(np.eye(len(control_rows)), lam * r)[used]
    k_c = -k_mat @ b_c  # (7, 3N): dp / d (control points' model coordinates)
    o = 6 * n_cam
    n_y = o + 3 * n_pts
    g_p = np.zeros((n_y, 7))
    g_cam = np.zeros((n_cam, 6, 6))  # G_z's camera blocks; each point's is lambda R
    ang_p = np.asarray(p[1:4], float)
    for j in range(n_cam):
        g_p[6 * j:6 * j + 3] = sim.design(centres[j][None])[0]
        g_cam[j, :3, :3] = lam * r
        ang_m = np.array(angles_from_matrix(rotations[j]))
        d_m, d_p = _angle_jacobians(ang_m, ang_p, sim.angles)
        g_cam[j, 3:, 3:] = d_m
        g_p[6 * j + 3:6 * j + 6, 1:4] = d_p
    g_p[o:] = sim.design(xyz).reshape(-1, 7)
    c_l = sim.covariance
    if control_sd is not None:
        s0 = sim.sigma0 if sim.sigma0 is not None else (sim.m0 or float("nan"))
        var_l = (s0 * np.asarray(control_sd, float).ravel()[used]) ** 2
        c_l = (k_mat * var_l[None, :]) @ k_mat.T
    var_l = ((g_p @ c_l) * g_p).sum(axis=1)
    var_m = np.zeros_like(var_l)
    p_cov = c_l.copy()
    if model_cov is not None:
        c_cc = model_cov.control_block(control_rows)
        cross = model_cov.cross[:, model_cov.columns(control_rows)]  # (n_y, 3N)
        lr = lam * r
        own = np.concatenate([  # diag(G_z Sigma_z G_z^T), block by block
            np.einsum("jab,jbc,jac->ja", g_cam, model_cov.camera, g_cam).ravel(),
            np.einsum("ab,ibc,ac->ia", lr, model_cov.point, lr).ravel()])
        gz_cross = np.concatenate([
            np.einsum("jab,jbn->jan", g_cam, cross[:o].reshape(n_cam, 6, -1)).reshape(o, -1),
            np.einsum("ab,ibn->ian", lr, cross[o:].reshape(n_pts, 3, -1)).reshape(n_y - o,
                                                                                 -1)])
        gk = g_p @ k_c  # (n_y, 3N)
        var_m = own + 2.0 * (gz_cross * gk).sum(axis=1) + ((gk @ c_cc) * gk).sum(axis=1)
        p_cov = p_cov + k_c @ c_cc @ k_c.T
    sd = np.sqrt(np.clip(var_l + var_m, 0.0, None))
    parts = np.sqrt(np.clip(np.stack([var_l, var_m]), 0.0, None))  # (2, n_y)
    return ObjectPrecision(sd[:o].reshape(-1, 6), sd[o:].reshape(-1, 3), p_cov,
                           model_cov is not None,
                           parts[:, :o].reshape(2, -1, 6).transpose(1, 0, 2),
                           parts[:, o:].reshape(2, -1, 3).transpose(1, 0, 2))
