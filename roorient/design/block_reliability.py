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

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from roorient.bundle.estimate import Solution
from roorient.collinearity import project, rotations
from roorient.stats import TIE_RHO, UNCONTROLLED_R

AXES = "XYZ"


@dataclass(frozen=True)
class TieR:
    """The smallest redundancy number of a tie point's image coordinate ("x" or "y")."""

    r: float
    photo: str
    point: str
    coordinate: str


@dataclass(frozen=True)
class ImageMdb:
    """The largest MDB of a detectable image coordinate (mm) and its ground size (m)."""

    mdb: float
    object: float
    photo: str
    point: str


@dataclass(frozen=True)
class ControlR:
    """The smallest redundancy number of a control coordinate ("X", "Y" or "Z")."""

    r: float
    point: str
    coordinate: str


@dataclass(frozen=True)
class ControlMdb:
    """The largest MDB of a control coordinate (m)."""

    mdb: float
    point: str
    coordinate: str


@dataclass(frozen=True)
class CentreMdb:
    """The largest MDB of a measured camera centre's coordinate (m)."""

    mdb: float
    photo: str
    coordinate: str


@dataclass(frozen=True)
class Reliability:
    """The reliability of a planned block (the module docstring); None where the block
    has none of that kind (no tie points, no control, no measured centres).  The fields
    in the order of the record's ``reliability``."""

    uncontrolled_r: float
    tie_min_r: TieR | None
    image_uncontrolled: int
    image_max_mdb: ImageMdb
    control_min_r: ControlR | None
    control_max_mdb: ControlMdb | None
    control_blunder_located: bool | None
    control_not_located: str | None
    centres_max_mdb: CentreMdb | None
    centres_min_r: float | None

    def to_dict(self) -> dict[str, Any]:
        """The record's ``reliability`` (docs/design.md)."""
        return asdict(self)


def extreme(values: np.ndarray, largest: bool = True, rtol: float = 1e-9,
            atol: float = 0.0) -> int:
    """The index of the largest (smallest) value, ties going to the first: values
    within ``rtol`` of the extreme's magnitude (+ ``atol``) count as equal.  A
    symmetric block has points whose std differ only by rounding, and which of them
    np.argmax picks depends on the processor's last bits; this picks the same one
    on every machine."""
    v = np.asarray(values, float)
    e = float(np.nanmax(v) if largest else np.nanmin(v))
    if not np.isfinite(e):  # an unheld block: the first infinite one
        return int(np.flatnonzero(v == e)[0])
    near = np.flatnonzero(np.abs(v - e) <= rtol * abs(e) + atol)
    return int(near[0])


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


def reliability(sol: Solution, scale: float) -> Reliability:
    """The reliability of the planned block ``sol`` at photo scale 1 : ``scale``."""
    b, s = sol.block, sol.stats
    r, mdb = s.r[0], s.mdb[0]
    kinds, index = sol.kinds, sol.index
    st_photo, st_point = b.photo[sol.active], b.point[sol.active]
    img = np.flatnonzero((kinds <= 1) & (np.array(b.roles)[st_point[index[:, 0] * (
        kinds <= 1)]] == "tie"))
    tie = None
    if len(img):
        k = img[extreme(r[img], largest=False, atol=1e-12)]
        j = int(index[k, 0])
        tie = TieR(float(r[k]), b.photos[st_photo[j]], b.points[st_point[j]],
                   "xy"[index[k, 1]])
    allimg = np.flatnonzero(kinds <= 1)
    fin = allimg[~s.uncontrolled[0, allimg] & np.isfinite(mdb[allimg])]
    k = fin[extreme(mdb[fin])] if len(fin) else allimg[0]
    image_mdb = ImageMdb(float(mdb[k]), float(mdb[k]) * scale / 1000.0,
                         b.photos[st_photo[index[k, 0]]], b.points[st_point[index[k, 0]]])
    ctrl = np.flatnonzero(kinds == 2)
    c_r = c_mdb = located = not_located = None
    if len(ctrl):
        k = ctrl[extreme(r[ctrl], largest=False, atol=1e-12)]
        c_r = ControlR(float(r[k]), b.points[index[k, 0]], AXES[index[k, 1]])
        k = ctrl[extreme(mdb[ctrl])]
        c_mdb = ControlMdb(float(mdb[k]), b.points[index[k, 0]], AXES[index[k, 1]])
        located, not_located = _located(sol)
    cen = np.flatnonzero(kinds == 3)
    g_mdb, g_r = None, None
    if len(cen):
        k = cen[extreme(mdb[cen])]
        g_mdb = CentreMdb(float(mdb[k]), b.photos[index[k, 0]], AXES[index[k, 1]])
        g_r = float(r[cen].min())
    return Reliability(UNCONTROLLED_R, tie, int(s.uncontrolled[0, allimg].sum()), image_mdb,
                       c_r, c_mdb, located, not_located, g_mdb, g_r)
