"""The bundle's normal equations formed densely, the reference of the sparse ones
(tests/test_bundle.py, tests/test_bundle_sparse.py): a perturbed simulated block, its
design matrix of every unknown, N^-1 and the step."""

from __future__ import annotations

import numpy as np

from roorient.bundle import normals as nm
from roorient.bundle.block import build_block
from roorient.bundle.estimate import _extra, _residuals
from roorient.bundle.simulate import simulate_block


def true_points(sb, b):
    """The true coordinates of the block's points (its order)."""
    idx = {p: i for i, p in enumerate(sb.points)}
    return sb.xyz[[idx[p] for p in b.points]]


def dense_system(strips, photos, datum):
    """The reduced system of a perturbed block and the dense N^-1 of every unknown."""
    sb = simulate_block(strips, photos, spacing=400.0)
    b = build_block(sb.obs, sb.c, sb.control if datum == "control" else None)
    rng = np.random.default_rng(0)
    ang = sb.angles + rng.normal(0, 0.01, sb.angles.shape)
    cen = sb.centres + rng.normal(0, 5, sb.centres.shape)
    x = true_points(sb, b) + rng.normal(0, 5, (len(b.points), 3))
    st = nm.structure(b.photo, b.point, len(b.photos), len(b.points))
    pr, v = _residuals(b, st, ang, cen, x, np.ones(len(b.photo), bool))
    p = np.ones_like(v)
    ex = _extra(b, x, cen, b.known_w, datum != "control",
                datum=datum if datum != "control" else "points")
    red = nm.reduce(st, pr.d_photo, pr.d_point, v, p, ex)
    k, n_p, n = len(b.photos), len(b.points), len(st.photo)
    a = np.zeros((2 * n, 6 * k + 3 * n_p))
    for i in range(n):
        a[2 * i:2 * i + 2, 6 * st.photo[i]:6 * st.photo[i] + 6] = pr.d_photo[i]
        c0 = 6 * k + 3 * st.point[i]
        a[2 * i:2 * i + 2, c0:c0 + 3] = pr.d_point[i] * ~ex.fixed[st.point[i]]
    big = a.T @ a
    rhs = -a.T @ v.ravel()
    for j in np.flatnonzero(ex.fixed.ravel()):
        big[6 * k + j, 6 * k + j] = 1.0
    u = 6 * k + 3 * n_p
    if datum != "control":
        e = np.zeros((u, 7))
        if datum == "points":
            e[6 * k:] = ex.datum.reshape(-1, 7)
        else:
            e[:6 * k] = ex.photo_datum.reshape(-1, 7)
        full = np.block([[big, e], [e.T, np.zeros((7, 7))]])
        x_dense = np.linalg.solve(full, np.concatenate([rhs, np.zeros(7)]))[:u]
        q = np.linalg.inv(full)[:u, :u]
    else:
        x_dense = np.linalg.solve(big, rhs)
        q = np.linalg.inv(big)
    return b, st, red, ex, x_dense, q
