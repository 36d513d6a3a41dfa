"""Successive model connection: the chaining function of a strip.

Convention (docs/strips.md says the same):

* strip system = the model system of the first model (Kraus: X along the first base,
  Z up); the first photo is at (0, 0, 0) with M = I, the first base is the first
  model's bx (``--bx``, default its mean x-parallax), so the first scale is 1;
* model k (photos k, k+1; 0-based) has its left camera at the origin with M = I and its
  right camera at B_k = (bx_k, by_k, bz_k) with M2_k = M(omega_k, phi_k, kappa_k)
  (``roorient.rotation``: u ~ M (P - C));
* a model point P_m goes to the strip as P = s_k M_k^T P_m + C_k (M_k, C_k: photo k in
  the strip), so photo k+1 is at C_{k+1} = C_k + s_k M_k^T B_k with
  M_{k+1} = M2_k M_k: the common projection centre joins the models;
* the scale s_k (k >= 1) is transferred through the points that models k-1 and k share
  (the triple overlap): a_i = P_i(model k-1) - C_k and b_i = M_k^T P_m,i(model k) are the
  same vector up to the scale, and s_k = sum w_i a_i.b_i / sum w_i b_i.b_i (least
  squares of a_i = s_k b_i, w_i = 1 / sigma_i^2 of the point's image coordinates);
* a point's strip coordinates are the mean of its models' determinations; the
  discrepancies are P(model k) - P(model k-1) of the transfer points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.rotation import rotation_matrix


@dataclass(frozen=True)
class ModelGeometry:
    """One relatively oriented model of the strip, as the chain uses it."""

    left: str
    right: str
    bx: float
    points: tuple[str, ...]
    weights: np.ndarray  # (n,) for the scale transfer

    @property
    def size(self) -> int:
        """Length of this model's slice of the stacked parameter vector."""
        return 5 + 3 * len(self.points)


@dataclass(frozen=True)
class Chained:
    centres: np.ndarray  # (K+1, 3)
    rotations: np.ndarray  # (K+1, 3, 3) u ~ M (P - C)
    scales: np.ndarray  # (K,)
    points: tuple[str, ...]  # every point of the strip, first seen first
    xyz: np.ndarray  # (P, 3) mean over the models
    per_model: tuple[np.ndarray, ...]  # (n_k, 3) each model's points in the strip
    transfer: tuple[tuple[str, ...], ...]  # transfer points of model k (k >= 1; () for 0)


def unstack(models: tuple[ModelGeometry, ...], q: np.ndarray
            ) -> list[tuple[np.ndarray, np.ndarray]]:
    """The stacked vector [theta_0, X_0, theta_1, X_1, ...] as (theta_k, X_k (n, 3))."""
    out, i = [], 0
    for m in models:
        theta = q[i:i + 5]
        xyz = q[i + 5:i + m.size].reshape(-1, 3)
        out.append((theta, xyz))
        i += m.size
    return out


def transfer_points(a: ModelGeometry, b: ModelGeometry) -> tuple[str, ...]:
    """The points both models share, in the order of the later model."""
    seen = set(a.points)
    return tuple(p for p in b.points if p in seen)


def chain(models: tuple[ModelGeometry, ...], q: np.ndarray) -> Chained:
    """Join the models (see the module docstring); q is the stacked parameter vector."""
    parts = unstack(models, q)
    k_models = len(models)
    centres = np.zeros((k_models + 1, 3))
    rots = np.zeros((k_models + 1, 3, 3))
    rots[0] = np.eye(3)
    scales = np.ones(k_models)
    per_model: list[np.ndarray] = []
    transfer: list[tuple[str, ...]] = []
    for k, (m, (theta, xyz)) in enumerate(zip(models, parts)):
        mk = rots[k]
        b = xyz @ mk  # rows: (M_k^T P_m)^T
        tp: tuple[str, ...]
        if k == 0:
            s, tp = 1.0, ()
        else:
            tp = transfer_points(models[k - 1], m)
            prev = dict(zip(models[k - 1].points, per_model[k - 1]))
            here = {p: i for i, p in enumerate(m.points)}
            a_vec = np.array([prev[p] for p in tp]) - centres[k]
            b_vec = b[[here[p] for p in tp]]
            w = m.weights[[here[p] for p in tp]]
            s = float(np.sum(w * np.sum(a_vec * b_vec, axis=1)) /
                      np.sum(w * np.sum(b_vec * b_vec, axis=1)))
        scales[k] = s
        transfer.append(tp)
        per_model.append(s * b + centres[k])
        base = np.array([m.bx, theta[0], theta[1]])
        centres[k + 1] = centres[k] + s * (mk.T @ base)
        rots[k + 1] = rotation_matrix(float(theta[2]), float(theta[3]), float(theta[4])) @ mk
    pts, index, counts = point_index(models)
    sums = np.zeros((len(pts), 3))
    for idx, pm in zip(index, per_model):
        np.add.at(sums, idx, pm)
    xyz_all = sums / counts[:, None]
    return Chained(centres, rots, scales, pts, xyz_all, tuple(per_model), tuple(transfer))


def point_index(models: tuple[ModelGeometry, ...]
                ) -> tuple[tuple[str, ...], list[np.ndarray], np.ndarray]:
    """Every point of the strip (first seen first), each model's rows in that list, and
    the number of models that determine each point (its strip coordinates are their mean)."""
    where: dict[str, int] = {}
    index = []
    for m in models:
        index.append(np.array([where.setdefault(p, len(where)) for p in m.points], int))
    counts = np.zeros(len(where))
    for idx in index:
        np.add.at(counts, idx, 1.0)
    return tuple(where), index, counts
