"""A simulated strip with known truth (tests, benchmarks, samples).

Object space: X along the flight line, Z up, metres.  Photos of a 230 mm format with
focal c (mm) at height H above the datum, base B = (1 - overlap) * format * H / c; each
photo has small random attitudes and position wobbles.  Points: for every photo a column
of three at its nadir (Y = -d, 0, d: the triple-overlap points that carry the scale) and
``extra`` random points per base, with relief; a point is measured on every photo whose
format holds it.  Image coordinates in mm, u ~ M (P - C), image plane z = -c.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roorient.io.observations import Observations
from roorient.rotation import rotation_matrix


@dataclass(frozen=True)
class StripTruth:
    centres: np.ndarray  # (K+1, 3) object space
    rotations: np.ndarray  # (K+1, 3, 3)
    points: tuple[str, ...]
    xyz: np.ndarray  # (P, 3) object space

    def in_strip_system(self, bx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centres, rotations and points in the strip datum (photo 1 at 0 with M = I, the
        first base's X component = bx)."""
        m0, c0 = self.rotations[0], self.centres[0]
        scale = bx / float((m0 @ (self.centres[1] - c0))[0])
        cen = scale * (self.centres - c0) @ m0.T
        rot = np.array([m @ m0.T for m in self.rotations])
        pts = scale * (self.xyz - c0) @ m0.T
        return cen, rot, pts


def simulate_strip(n_photos: int = 6, *, seed: int = 1, noise: float = 0.0,
                   focal: float = 152.0, height: float = 1520.0, overlap: float = 0.6,
                   extra: int = 6, relief: float = 0.08, attitude_deg: float = 1.5,
                   fmt: float = 230.0) -> tuple[Observations, StripTruth]:
    """Simulate (see the module docstring); noise is the image std in mm."""
    rng = np.random.default_rng(seed)
    scale = height / focal
    base = (1.0 - overlap) * fmt * scale
    half = 0.5 * fmt * scale
    d = 0.75 * half
    centres = np.column_stack([base * np.arange(n_photos),
                               rng.normal(0, 0.01 * base, n_photos),
                               height + rng.normal(0, 0.01 * height, n_photos)])
    angles = np.radians(rng.uniform(-attitude_deg, attitude_deg, (n_photos, 3)))
    rots = np.array([rotation_matrix(*a) for a in angles])
    pts: list[tuple[float, float]] = []
    for j in range(n_photos):
        for y in (-d, 0.0, d):
            pts.append((base * j + rng.uniform(-0.05, 0.05) * base, y))
    lo, hi = -0.4 * base, base * (n_photos - 1) + 0.4 * base
    for _ in range(extra * (n_photos - 1)):
        pts.append((rng.uniform(lo, hi), rng.uniform(-0.9 * half, 0.9 * half)))
    xy = np.array(pts)
    z = height * rng.uniform(-relief, relief, len(xy))
    xyz = np.column_stack([xy, z])
    names = tuple(f"P{i + 1:03d}" for i in range(len(xyz)))
    photos, points, xs, ys = [], [], [], []
    limit = 0.5 * fmt * 0.98
    for j in range(n_photos):
        u = (xyz - centres[j]) @ rots[j].T
        x = -focal * u[:, 0] / u[:, 2]
        y = -focal * u[:, 1] / u[:, 2]
        for i in np.flatnonzero((np.abs(x) < limit) & (np.abs(y) < limit)):
            photos.append(str(j + 1))
            points.append(names[i])
            xs.append(x[i])
            ys.append(y[i])
    x_arr = np.array(xs) + rng.normal(0, noise, len(xs)) if noise > 0 else np.array(xs)
    y_arr = np.array(ys) + rng.normal(0, noise, len(ys)) if noise > 0 else np.array(ys)
    sig = np.full(len(xs), noise) if noise > 0 else None
    obs = Observations("<simulated>", tuple(photos), tuple(points), x_arr, y_arr, sig,
                       tuple(range(2, len(xs) + 2)), {"focal": str(focal), "unit": "mm"})
    return obs, StripTruth(centres, rots, names, xyz)
