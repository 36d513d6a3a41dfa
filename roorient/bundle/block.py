"""A block as the bundle adjusts it: photos, points, image observations, control and
measured camera centres, indexed once.

Pruning (the names go to the warnings): a point seen in one photo only is left out
(it adds two observations and three unknowns: nothing is checked), and so is a photo
with fewer than ``MIN_POINTS`` points that another photo sees too (its six elements
are not determined); the two rules are applied until neither removes anything.
A block whose photos fall apart into groups that share no point is refused
(``ModelError``): each group has its own datum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.errors import InputError, ModelError
from roorient.io.ground import PointTable
from roorient.io.observations import Observations

#: a photo needs at least this many points seen elsewhere too
MIN_POINTS = 3
#: the coordinates each control role observes
ROLE_USE = {"control": (True, True, True), "horizontal": (True, True, False),
            "vertical": (False, False, True), "check": (False, False, False)}


@dataclass(frozen=True)
class Block:
    photos: tuple[str, ...]
    points: tuple[str, ...]
    photo: np.ndarray  # (n,) photo index of each image observation
    point: np.ndarray  # (n,) point index
    xy: np.ndarray  # (n, 2) image coordinates, reduced to the principal point
    sigma: np.ndarray  # (n,) std of each image coordinate (x and y alike)
    lines: tuple[int, ...]  # (n,) the file line of each observation
    c: float  # principal distance, in the unit of x, y
    roles: tuple[str, ...]  # (P,) control role, or "tie"
    known: np.ndarray  # (P, 3) known coordinates (NaN where none)
    known_w: np.ndarray  # (P, 3) weights of the used control coordinates (0: not used)
    fixed: np.ndarray  # (P, 3) bool: control coordinates held fixed (no sigmas)
    centres: np.ndarray  # (K, 3) measured camera centres (NaN where none)
    centres_w: np.ndarray  # (K, 3) their weights (0: none)
    source: str
    unit: str
    #: (2 n, m) or None: the factor F of the interior orientation's part F F^T of the
    #: covariance of x, y of every observation (rows 2i, 2i + 1; ``Observations``)
    cov_factor: np.ndarray | None = None
    #: a free network's inner constraints: the minimum trace over "points" or "photos"
    #: (``roorient.bundle.DATUMS``)
    datum: str = "points"

    @property
    def n_rays(self) -> np.ndarray:
        return np.bincount(self.point, minlength=len(self.points))


def _prune(photos: list[str], points: list[str], warnings: list[str]
           ) -> np.ndarray:
    """A mask of the observations kept (see the module docstring)."""
    keep = np.ones(len(photos), bool)
    ph = np.array(photos, dtype=object)
    pt = np.array(points, dtype=object)
    while True:
        _, inv_pt, cnt = np.unique(pt[keep], return_inverse=True, return_counts=True)
        once = np.zeros(len(photos), bool)
        once[np.flatnonzero(keep)] = cnt[inv_pt] < 2
        shared = keep & ~once
        names, counts = np.unique(ph[shared], return_counts=True)
        have = dict(zip(names, counts))
        weak = sorted({p for p in ph[keep] if have.get(p, 0) < MIN_POINTS})
        if weak:
            for p in weak:
                warnings.append(f"photo {p} shares {have.get(p, 0)} point(s) with the other "
                                f"photos; expected at least {MIN_POINTS}: left out")
            keep &= ~np.isin(ph, weak)
            continue
        if once.any():
            alone = list(dict.fromkeys(pt[once]))
            warnings.append(f"{len(alone)} point(s) seen in one photo only, left out: "
                            + ", ".join(alone[:10]) + (" ..." if len(alone) > 10 else ""))
            keep &= ~once
        return keep


def components(photo: np.ndarray, point: np.ndarray, n_photos: int) -> list[list[int]]:
    """The groups of photos connected through shared points (union-find)."""
    parent = list(range(n_photos))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    first: dict[int, int] = {}
    for j, k in zip(photo.tolist(), point.tolist()):
        if k in first:
            ra, rb = root(first[k]), root(j)
            if ra != rb:
                parent[rb] = ra
        else:
            first[k] = j
    groups: dict[int, list[int]] = {}
    for j in range(n_photos):
        groups.setdefault(root(j), []).append(j)
    return list(groups.values())


def build_block(obs: Observations, c: float, control: PointTable | None = None,
                centres: PointTable | None = None, sigma_image: float | None = None,
                warnings: list[str] | None = None) -> Block:
    """Index the observations, prune them and attach the control and the centres.

    Image std: the observations' sigma column, else ``sigma_image``, else 1 (unit
    weights: m0 is then in the image unit).  Control with sigmas is observed with
    them; control without sigmas is held fixed.  ``centres`` (point = photo) needs
    sigmas."""
    warn = warnings if warnings is not None else []
    if not (c > 0 and np.isfinite(c)):
        raise InputError(f"the principal distance is {c}; expected a positive number",
                         source=obs.source)
    keep = _prune(list(obs.photos), list(obs.points), warn)
    if not keep.any():
        raise ModelError("no photo shares enough points with another; nothing to adjust")
    photos = tuple(dict.fromkeys(p for p, k in zip(obs.photos, keep) if k))
    points = tuple(dict.fromkeys(p for p, k in zip(obs.points, keep) if k))
    pi = {p: j for j, p in enumerate(photos)}
    ki = {p: j for j, p in enumerate(points)}
    idx = np.flatnonzero(keep)
    photo = np.array([pi[obs.photos[i]] for i in idx], int)
    point = np.array([ki[obs.points[i]] for i in idx], int)
    groups = components(photo, point, len(photos))
    if len(groups) > 1:
        names = ["{" + ", ".join(photos[j] for j in g[:4]) + (", ..." if len(g) > 4 else "")
                 + "}" for g in groups]
        raise ModelError(f"the block falls apart into {len(groups)} groups of photos that "
                         f"share no point: {'; '.join(names)}; expected tie points between "
                         "them")
    if obs.sigma is not None:
        sigma = np.asarray(obs.sigma, float)[idx]
    else:
        sigma = np.full(len(idx), 1.0 if sigma_image is None else float(sigma_image))
    n_pts = len(points)
    roles = ["tie"] * n_pts
    known = np.full((n_pts, 3), np.nan)
    known_w = np.zeros((n_pts, 3))
    fixed = np.zeros((n_pts, 3), bool)
    if control is not None:
        unmatched = [name for name in control.points if name not in ki]
        if len(unmatched) == len(control.points):
            raise ModelError(f"{control.source}: no control point is a point of the block "
                             f"({len(unmatched)} in the file, e.g. '{unmatched[0]}'); "
                             "expected the ids of the observation file")
        if unmatched:
            shown = ", ".join(unmatched[:8]) + (f" and {len(unmatched) - 8} more"
                                                if len(unmatched) > 8 else "")
            warn.append(f"{control.source}: {len(unmatched)} control point"
                        f"{'s are' if len(unmatched) > 1 else ' is'} not in the block "
                        f"and not used: {shown}")
        for j, name in enumerate(control.points):
            if name not in ki:
                continue
            k = ki[name]
            roles[k] = control.roles[j]
            known[k] = control.xyz[j]
            use = np.array(ROLE_USE[control.roles[j]])
            if control.sigma is None:
                fixed[k] = use
            else:
                known_w[k] = np.where(use, 1.0 / control.sigma[j] ** 2, 0.0)
        if control.sigma is not None and obs.sigma is None and sigma_image is None:
            raise InputError("the control has sigmas but the image coordinates have none; "
                             "expected a sigma column or --sigma-image to weigh them "
                             "against each other", source=obs.source)
    cen = np.full((len(photos), 3), np.nan)
    cen_w = np.zeros((len(photos), 3))
    if centres is not None:
        if centres.sigma is None:
            raise InputError("the camera centres have no sx, sy, sz; expected their std",
                             source=centres.source)
        for j, name in enumerate(centres.points):
            if name in pi:
                cen[pi[name]] = centres.xyz[j]
                cen_w[pi[name]] = 1.0 / centres.sigma[j] ** 2
    factor = None
    if obs.cov_factor is not None:  # the rows kept, x and y of each
        f = np.asarray(obs.cov_factor, float)
        factor = f.reshape(len(obs.x), 2, -1)[idx].reshape(2 * len(idx), -1)
    return Block(photos, points, photo, point,
                 np.column_stack([obs.x[idx], obs.y[idx]]), sigma,
                 tuple(obs.lines[i] for i in idx) if obs.lines else (), float(c),
                 tuple(roles), known, known_w, fixed, cen, cen_w, obs.source,
                 obs.meta.get("unit", "mm"), factor)
