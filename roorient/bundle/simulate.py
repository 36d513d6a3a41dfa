"""A simulated block of aerial photos, for the tests, the benchmarks and the sample.

Layout (docs/bundle.md): ``strips`` strips of ``photos`` photos flown along +X, all in
the same direction; principal distance ``c`` (mm), image format ``size`` (mm square),
photo scale 1 : ``scale`` (flying height H = c * scale / 1000 m above the datum), forward
overlap ``forward`` and side overlap ``side``; small random omega, phi, kappa; ground
points on a grid of ``spacing`` m with relief ``relief`` m (a smooth surface); a point
is observed on every photo whose image it falls in (with a margin of 5 % of the format).
Perimeter control: the points within one grid step of the block's edge, every
``control_every``-th of them; check points: a few inside.  Object units m, image mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.collinearity import project, rotations
from roorient.io.ground import PointTable
from roorient.io.observations import Observations


@dataclass(frozen=True)
class SimBlock:
    obs: Observations
    control: PointTable
    photos: tuple[str, ...]
    angles: np.ndarray  # (K, 3) true omega, phi, kappa
    centres: np.ndarray  # (K, 3) true
    points: tuple[str, ...]
    xyz: np.ndarray  # (P, 3) true
    c: float


def simulate_block(strips: int = 3, photos: int = 8, *, c: float = 152.0,
                   scale: float = 10000.0, size: float = 230.0, forward: float = 0.6,
                   side: float = 0.3, spacing: float = 200.0, relief: float = 60.0,
                   control_every: int = 2, noise: float = 0.0, seed: int = 1,
                   attitude: float = 0.01) -> SimBlock:
    rng = np.random.default_rng(seed)
    h = c * scale / 1000.0
    g = size * scale / 1000.0  # ground cover of one photo, m
    base, gap = g * (1.0 - forward), g * (1.0 - side)
    k = strips * photos
    centres = np.array([[j * base, i * gap, h] for i in range(strips) for j in range(photos)],
                       float)
    centres[:, 2] += rng.normal(0.0, 0.01 * h, k)
    angles = rng.normal(0.0, attitude, (k, 3))
    names = tuple(f"{i + 1}{j + 1:02d}" for i in range(strips) for j in range(photos))
    x0, x1 = -0.45 * g, (photos - 1) * base + 0.45 * g
    y0, y1 = -0.45 * g, (strips - 1) * gap + 0.45 * g
    gx = np.arange(x0, x1 + 1e-9, spacing)
    gy = np.arange(y0, y1 + 1e-9, spacing)
    xx, yy = np.meshgrid(gx, gy)
    xy = np.column_stack([xx.ravel(), yy.ravel()]) + rng.uniform(-0.2, 0.2, (xx.size, 2)) * spacing
    z = relief * np.sin(xy[:, 0] / 700.0) * np.cos(xy[:, 1] / 900.0)
    xyz = np.column_stack([xy, z])
    m, dm = rotations(angles)
    ph, pt, xs = [], [], []
    half = 0.45 * size
    for j in range(k):
        n = len(xyz)
        pr = project(np.repeat(m[j:j + 1], n, 0), np.repeat(dm[j:j + 1], n, 0),
                     np.broadcast_to(centres[j], (n, 3)), xyz, c)
        inside = np.flatnonzero((np.abs(pr.xy) < half).all(axis=1))
        ph += [j] * len(inside)
        pt += inside.tolist()
        xs.append(pr.xy[inside])
    obs_xy = np.concatenate(xs) + rng.normal(0.0, noise, (len(pt), 2))
    seen = np.bincount(pt, minlength=len(xyz))
    use = np.flatnonzero(seen >= 2)
    renum = {int(p): i for i, p in enumerate(use)}
    keep = np.array([p in renum for p in pt])
    point_names = tuple(f"P{i + 1:04d}" for i in range(len(use)))
    xyz = xyz[use]
    rows_ph = [names[ph[i]] for i in np.flatnonzero(keep)]
    rows_pt = [point_names[renum[pt[i]]] for i in np.flatnonzero(keep)]
    oxy = obs_xy[keep]
    edge = ((xyz[:, 0] < x0 + spacing) | (xyz[:, 0] > x1 - spacing) |
            (xyz[:, 1] < y0 + spacing) | (xyz[:, 1] > y1 - spacing))
    ctrl = np.flatnonzero(edge)[::control_every]
    inner = np.flatnonzero(~edge)
    check = inner[:: max(1, len(inner) // 4)][:4]
    cp = np.concatenate([ctrl, check])
    roles = ("control",) * len(ctrl) + ("check",) * len(check)
    control = PointTable("control.csv", tuple(point_names[i] for i in cp), xyz[cp].copy(),
                         None, roles, tuple(range(2, 2 + len(cp))))
    obs = Observations("obs.csv", tuple(rows_ph), tuple(rows_pt), oxy[:, 0].copy(),
                       oxy[:, 1].copy(), None, tuple(range(2, 2 + len(rows_ph))),
                       {"focal": str(c), "unit": "mm"})
    return SimBlock(obs, control, names, angles, centres, point_names, xyz, c)
