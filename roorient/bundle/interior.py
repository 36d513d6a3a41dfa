"""The interior orientation's part of the bundle's precision: first-order propagation,
as ``orient`` and ``strip`` do it.

With ``--marks`` the image coordinates are the refined ones of every photo's interior
orientation (``roorient.interior.raw.refined_observations``), and they carry, besides
their own measuring error, the error of that orientation: an extra covariance F F^T
(``Observations.cov_factor``, (2N, m): rows x, y of every observation row, a block of
columns per photo, the photos' transforms independent).  The weights stay those of the
image measurements (as in orient and strip: the published solutions are reproduced
unchanged); the adjustment x = -N^-1 A^T P v0 moves to first order with the
observations as dx = S d(obs), S = N^-1 A^T P, so

    Cov(x) = s0^2 Q  +  (S F) (S F)^T,

the two parts independent.  S F is the solution of the bundle's own normal equations
(``normals.reduce`` / ``normals.solve_step``, the reduced system of the photos and the
back-substitution of the points) with the right-hand side A^T P f_j for every column
f_j of F: the step the adjustment would take if the observations moved by f_j (one
``reduce`` per column: the normal matrix is formed again each time, a cost that only
runs with ``--marks``).  Only the variances are kept: of every photo's six elements
(K, 6) and of every point's coordinates (P, 3).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from roorient.bundle.normals import Extra, Structure, reduce, solve_step


def interior_variances(st: Structure, a_c: np.ndarray, a_p: np.ndarray, p: np.ndarray,
                       ex: Extra, factor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The interior part of the photos' (K, 6) and the points' (P, 3) variances, from the
    design ``a_c`` (n, 2, 6), ``a_p`` (n, 2, 3), the weights ``p`` (n, 2) and ``factor``
    (2 n, m) of the adjusted observations (see the module docstring)."""
    n = len(st.photo)
    none = replace(ex, point_v0=np.zeros_like(ex.point_v0),
                   photo_v0=np.zeros_like(ex.photo_v0))
    var_c = np.zeros((st.n_photos, 6))
    var_p = np.zeros((st.n_points, 3))
    cols = np.flatnonzero(np.any(factor != 0.0, axis=0))
    if not len(cols):
        return var_c, var_p
    for j in cols:  # v0 = -f: computed - observed moves by -f
        red = reduce(st, a_c, a_p, -factor[:, j].reshape(n, 2), p, none)
        dc, dp = solve_step(st, red)
        var_c += dc ** 2
        var_p += dp ** 2
    return var_c, var_p
