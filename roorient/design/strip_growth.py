"""Planning a strip: how the std grow along K models of one layout (``design --strip K``).

The strip is built from the per-model layout (paper system: x along the base b, y, z to
the nadir): K models of the normal case side by side, photo j at (j b, 0, 0) with M = I,
model j holding the layout's points shifted by j b (points with the same x + j b and y
are one point: the layout's points at x = 0 are the previous model's at x = b, the
triple overlap that carries the scale).  Photo i sees the points within one base of it.
Image coordinates (noise-free, focal c = the layout's median z, so image and model
scale agree) get the std sigma0 (the image-coordinate std, in the layout's unit); the
strip is then oriented and its std propagated exactly as ``roorient strip`` does
(``roorient.strip.orient``).  Object system: Kraus (X = x, Y = -y, Z = -z).

``target``: the smallest of the paper's layouts (N = 6, 12, 20, 42, 110 of the same case,
b, k, z) whose end-of-strip error, the largest std of the last projection centre's X,
Y, Z, is at most the target.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.design.layouts import Layout, paper_layout
from roorient.errors import GeometryError
from roorient.io.observations import Observations
from roorient.strip.orient import orient_strip

PAPER_NS = (6, 12, 20, 42, 110)


def strip_observations(layout: Layout, k_models: int, sigma0: float
                       ) -> tuple[Observations, float]:
    """The noise-free image observations of a strip of ``k_models`` of ``layout``.

    A point of the layout at the place where the next model's point is (x = b of one
    model, x = 0 of the next) is one ground point of the strip.  Several readings at
    one place (the paper's case A stacks N/6 of them at each von Gruber position) are
    one ground point whose image coordinates have the std sigma0/sqrt(n), the mean of
    its n readings.  A ground point keeps the layout's id in the first model; the
    models after it add the number of bases it is shifted by ('F+2': point F of the
    third model).  A plan has no file lines: messages name the points.
    """
    b = float(layout.base)
    c = float(np.median(layout.z))
    tol = 1e-9 * b
    readings: dict[tuple[int, int], int] = {}  # readings at each place of one model
    for x, y in zip(layout.x, layout.y):
        place = (round(x / tol), round(y / tol))
        readings[place] = readings.get(place, 0) + 1
    key: dict[tuple[int, int], int] = {}
    xyz: list[tuple[float, float, float]] = []
    count: list[int] = []
    names: list[str] = []  # the layout's id in the first model, 'id+j' shifted by j bases
    for j in range(k_models):
        for x, y, z, name in zip(layout.x, layout.y, layout.z, layout.points):
            k = (round((x + j * b) / tol), round(y / tol))
            n = readings[(round(x / tol), round(y / tol))]
            if k not in key:
                key[k] = len(xyz)
                xyz.append((x + j * b, -y, -z))
                names.append(name if j == 0 else f"{name}+{j}")
                count.append(n)
            else:
                count[key[k]] = max(count[key[k]], n)
    pts = np.array(xyz)
    photos, points, xs, ys, sig = [], [], [], [], []
    for i in range(k_models + 1):
        dx = pts[:, 0] - i * b
        for p in np.flatnonzero(np.abs(dx) <= b * (1 + 1e-9)):
            photos.append(str(i + 1))
            points.append(names[p])
            xs.append(-c * dx[p] / pts[p, 2])
            ys.append(-c * pts[p, 1] / pts[p, 2])
            sig.append(float(sigma0) / np.sqrt(count[p]))
    obs = Observations("<design>", tuple(photos), tuple(points), np.array(xs), np.array(ys),
                       np.array(sig), (), {"unit": layout.unit})  # no file lines: a plan
    return obs, c


@dataclass(frozen=True)
class StripGrowth:
    layout: str
    n: int
    k_models: int
    sigma0: float
    unit: str
    rows: tuple[dict[str, float], ...]  # per photo 2..K+1

    @property
    def end_error(self) -> float:
        r = self.rows[-1]
        return max(r["sX"], r["sY"], r["sZ"])

    def to_dict(self, angle_factor: float = 1.0, angle_unit: str = "rad") -> dict[str, Any]:
        rows = []
        for r in self.rows:
            rows.append({**r, **{k: r[k] * angle_factor for k in ("somega", "sphi", "skappa")}})
        return {"layout": self.layout, "n": self.n, "models": self.k_models,
                "sigma0": self.sigma0, "units": {"length": self.unit, "angle": angle_unit},
                "end_error": self.end_error, "photos": rows}


def strip_growth(layout: Layout, k_models: int, sigma0: float) -> StripGrowth:
    """The predicted std of every projection centre and of the points, model by model.

    The strip is oriented with image std 1 and every std multiplied by ``sigma0``: they
    are proportional to it (the observations are noise-free), and a sigma0 whose
    weights 1/sigma0^2 a float cannot hold (1e-300) then plans as well as any."""
    if not (np.isfinite(sigma0) and sigma0 > 0):
        raise ValueError(f"sigma0 is {sigma0:g}; expected a positive image std")
    obs, c = strip_observations(layout, k_models, 1.0)
    res = orient_strip(obs, focal=c, bx=float(layout.base), sigma0=1.0)
    if res.stopped is not None or res.std is None or res.chained is None:
        raise GeometryError(f"the strip of {layout.name} cannot be formed: {res.stopped}")
    k = len(res.models)
    sd = res.std
    off = k + 6 * (k + 1)
    pstd = sd[off:].reshape(-1, 3)
    index = {p: i for i, p in enumerate(res.chained.points)}
    rows = []
    for j in range(1, k + 1):
        s = sd[k + 6 * j:k + 6 * j + 6]
        g = res.geometry[j - 1]
        ps = pstd[[index[p] for p in g.points]]
        std = {"sX": s[0], "sY": s[1], "sZ": s[2], "somega": s[3], "sphi": s[4],
               "skappa": s[5], "scale_std": sd[j - 1], "points_sX": ps[:, 0].max(),
               "points_sY": ps[:, 1].max(), "points_sZ": ps[:, 2].max()}
        rows.append({"photo": j + 1, "models": j,
                     **{k2: float(v) * sigma0 for k2, v in std.items()}})
    return StripGrowth(layout.name, layout.n, k_models, sigma0, layout.unit, tuple(rows))


def points_for_target(case: str, b: float, k: float, z: float, k_models: int, sigma0: float,
                      target: float, unit: str = "unspecified"
                      ) -> tuple[int | None, list[StripGrowth]]:
    """The smallest paper layout N whose end error is <= target (None: none of them)."""
    tried = []
    for n in PAPER_NS:
        g = strip_growth(paper_layout(n, case, b, k, z, unit=unit), k_models, sigma0)
        tried.append(g)
        if g.end_error <= target:
            return n, tried
    return None, tried
