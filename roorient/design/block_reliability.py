"""The reliability of a planned block, from the bundle's statistics (``Solution.stats``:
the redundancy numbers r and the MDBs of ``roorient.stats`` at sigma0 = 1 a priori).

* the smallest r of a tie point's image coordinate and of a control coordinate (and
  where: photo and point, or point and axis);
* the number of image coordinates whose blunders cannot be detected (r below
  ``UNCONTROLLED_R``: e.g. x on the two photos of a point seen twice);
* the largest MDB of a detectable image coordinate (mm), mapped to object space at the image
  scale (MDB * m_b / 1000, m: the ground displacement of a blunder that size), and the
  largest MDB of a control coordinate (m) and of a camera centre coordinate (m);
* whether a blunder in a control coordinate could be located: it is detectable when
  its r is not below the uncontrolled bound (``stats.UNCONTROLLED_R``) and located
  when, besides, its residual is not perfectly correlated (|rho| > ``TIE_RHO``) with
  that of another observation of the same point (its image coordinates, its other
  coordinates): Q_vv = P^-1 - A Q A^T, from the cofactor blocks ``Cofactors.points``
  and ``Cofactors.obs_cp``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.bundle.estimate import Solution
from roorient.collinearity import project, rotations
from roorient.stats import TIE_RHO, UNCONTROLLED_R

AXES = "XYZ"


def _located(sol: Solution) -> tuple[bool, str | None]:
    """Whether every control coordinate's blunder could be located, and the first that
    could not (point and axis)."""
    b, s = sol.block, sol.stats
    st_photo, st_point = b.photo[sol.active], b.point[sol.active]
    m, dm = rotations(sol.angles)
    pr = project(m[st_photo], dm[st_photo], sol.centres[st_photo], sol.xyz[st_point], b.c)
    free = ~(b.fixed)
    a_c, a_p = pr.d_photo, pr.d_point * free[st_point][:, None, :]
    ctrl = np.flatnonzero(sol.kinds == 2)
    qvv = s.qvv[0]
    for k in ctrl:
        i, c = (int(v) for v in sol.index[k])
        name = f"{b.points[i]} {AXES[c]}"
        if s.uncontrolled[0, k]:
            return False, name
        obs = np.flatnonzero(st_point == i)
        # -A Q A^T between control coordinate c of point i and each image coordinate
        hat = (np.einsum("nj,ndj->nd", sol.cof.obs_cp[obs][:, :, c], a_c[obs])
               + np.einsum("j,ndj->nd", sol.cof.points[i][c], a_p[obs]))
        for n_obs, row in enumerate(obs):  # image coordinate d of observation row: 2 row + d
            for d in (0, 1):
                kk = 2 * int(row) + d
                if s.uncontrolled[0, kk]:
                    continue
                rho = -hat[n_obs, d] / np.sqrt(qvv[k] * qvv[kk])
                if abs(rho) > TIE_RHO:
                    return False, name
        for k2 in ctrl:
            i2, c2 = (int(v) for v in sol.index[k2])
            if k2 == k or i2 != i or s.uncontrolled[0, k2]:
                continue
            rho = -sol.cof.points[i][c, c2] / np.sqrt(qvv[k] * qvv[k2])
            if abs(rho) > TIE_RHO:
                return False, name
    return True, None


def _first_min(r: np.ndarray) -> int:
    """The first of the smallest redundancy numbers (within 1e-9: r of a symmetric block
    ties, often at 0, and rounding must not choose)."""
    return int(np.flatnonzero(r <= np.nanmin(r) + 1e-9)[0])


def _first_max(v: np.ndarray) -> int:
    """The first of the largest values (within 1e-9 relative; NaN never)."""
    top = np.flatnonzero(v >= np.nanmax(v) * (1.0 - 1e-9))
    return int(top[0]) if len(top) else int(np.nanargmax(v))


def reliability(sol: Solution, scale: float) -> dict[str, Any]:
    b, s = sol.block, sol.stats
    r, mdb = s.r[0], s.mdb[0]
    kinds, index = sol.kinds, sol.index
    st_photo, st_point = b.photo[sol.active], b.point[sol.active]
    out: dict[str, Any] = {"uncontrolled_r": UNCONTROLLED_R}
    img = np.flatnonzero((kinds <= 1) & (np.array(b.roles)[st_point[index[:, 0] * (
        kinds <= 1)]] == "tie"))
    if len(img):
        k = img[_first_min(r[img])]
        j = int(index[k, 0])
        out["tie_min_r"] = {"r": float(r[k]), "photo": b.photos[st_photo[j]],
                            "point": b.points[st_point[j]], "coordinate": "xy"[index[k, 1]]}
    else:
        out["tie_min_r"] = None
    allimg = np.flatnonzero(kinds <= 1)
    out["image_uncontrolled"] = int(s.uncontrolled[0, allimg].sum())
    fin = allimg[~s.uncontrolled[0, allimg] & np.isfinite(mdb[allimg])]
    k = fin[_first_max(mdb[fin])] if len(fin) else allimg[0]
    out["image_max_mdb"] = {"mdb": float(mdb[k]), "object": float(mdb[k]) * scale / 1000.0,
                            "photo": b.photos[st_photo[index[k, 0]]],
                            "point": b.points[st_point[index[k, 0]]]}
    ctrl = np.flatnonzero(kinds == 2)
    if len(ctrl):
        k = ctrl[_first_min(r[ctrl])]
        out["control_min_r"] = {"r": float(r[k]), "point": b.points[index[k, 0]],
                                "coordinate": AXES[index[k, 1]]}
        k = ctrl[_first_max(mdb[ctrl])]
        out["control_max_mdb"] = {"mdb": float(mdb[k]), "point": b.points[index[k, 0]],
                                  "coordinate": AXES[index[k, 1]]}
        ok, which = _located(sol)
        out["control_blunder_located"] = ok
        out["control_not_located"] = which
    else:
        out["control_min_r"] = out["control_max_mdb"] = None
        out["control_blunder_located"] = None
        out["control_not_located"] = None
    cen = np.flatnonzero(kinds == 3)
    if len(cen):
        k = cen[_first_max(mdb[cen])]
        out["centres_max_mdb"] = {"mdb": float(mdb[k]), "photo": b.photos[index[k, 0]],
                                  "coordinate": AXES[index[k, 1]]}
        out["centres_min_r"] = float(r[cen].min())
    else:
        out["centres_max_mdb"] = None
        out["centres_min_r"] = None
    return out
