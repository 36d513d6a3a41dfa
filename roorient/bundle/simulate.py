"""A simulated block of aerial photos, for the tests, the benchmarks and the sample.

Layout (docs/bundle.md): ``strips`` strips of ``photos`` photos flown along +X, all in
the same direction; principal distance ``c`` (mm), image format ``size`` (mm square),
photo scale 1 : ``scale`` (flying height H = c * scale / 1000 m above the datum), forward
overlap ``forward`` and side overlap ``side``; small random omega, phi, kappa; ground
points on a grid of ``spacing`` m with relief ``relief`` m (a smooth surface); a point
is observed on every photo whose image it falls in (with a margin of 5 % of the format).
Perimeter control: the points within one grid step of the block's edge, every
``control_every``-th of them; check points: a few inside.  Object units m, image mm.

With ``layout`` 6, 9, 12 or 20 (``roorient design --block``, ``roorient simulate
--block``) the points are instead those of the paper's layouts in every model
(``roorient.bundle.plan``: the lattice, its ids and the control patterns), on a surface
Z = relief sin(X / 700) cos(Y / 900); ``control`` names the pattern (or is a table
whose ids and roles are used, its sigmas too when it has them), ``sigma_control`` the std of
each control coordinate (None: held fixed), ``sigma_centres`` adds measured camera
centres (GNSS) with that std, ``cross_strips`` two strips flown along +Y over the two
ends of the block (photos ``X1jj`` at the first end, ``X2jj`` at the last; kappa = pi / 2).
With ``noise`` > 0 every observation gets its noise: the image coordinates N(0, noise),
the control coordinates N(0, sigma), the centres N(0, sigma_centres).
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
    centres_obs: PointTable | None = None  # measured camera centres (GNSS), or None
    base: float = 0.0  # b, m
    gap: float = 0.0  # the strip spacing a, m
    scale: float = 0.0  # m_b of 1 : m_b


def _photos(strips: int, photos: int, base: float, gap: float, h: float,
            cross: bool) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The ids, centres and nominal angles of the strips' photos (and the cross strips)."""
    names = [f"{i + 1}{j + 1:02d}" for i in range(strips) for j in range(photos)]
    cen = [[j * base, i * gap, h] for i in range(strips) for j in range(photos)]
    ang = [[0.0, 0.0, 0.0]] * len(names)
    if cross:
        width = (strips - 1) * gap
        n = max(2, int(np.ceil(width / base - 1e-9)) + 1)
        for e, x in enumerate((0.0, (photos - 1) * base)):
            for j in range(n):
                names.append(f"X{e + 1}{j + 1:02d}")
                cen.append([x, width * j / (n - 1), h])
                ang.append([0.0, 0.0, np.pi / 2])
    return names, np.array(cen, float), np.array(ang, float)


def simulate_block(strips: int = 3, photos: int = 8, *, c: float = 152.0,
                   scale: float = 10000.0, size: float = 230.0, forward: float = 0.6,
                   side: float = 0.3, spacing: float = 200.0, relief: float = 60.0,
                   control_every: int = 2, noise: float = 0.0, seed: int = 1,
                   attitude: float = 0.01, layout: str | int = "grid",
                   control: str | PointTable = "perimeter:4",
                   sigma_control: float | None = None, sigma_centres: float | None = None,
                   cross_strips: bool = False, height_jitter: float = 0.01) -> SimBlock:
    if layout != "grid":
        return _planned(strips, photos, c, scale, size, forward, side, relief, noise, seed,
                        attitude, int(layout), control, sigma_control, sigma_centres,
                        cross_strips, height_jitter)
    rng = np.random.default_rng(seed)
    h = c * scale / 1000.0
    g = size * scale / 1000.0  # ground cover of one photo, m
    base, gap = g * (1.0 - forward), g * (1.0 - side)
    name_list, centres, level = _photos(strips, photos, base, gap, h, False)
    names = tuple(name_list)
    k = len(names)
    centres[:, 2] += rng.normal(0.0, 0.01 * h, k)
    angles = level + rng.normal(0.0, attitude, (k, 3))
    x0, x1 = -0.45 * g, (photos - 1) * base + 0.45 * g
    y0, y1 = -0.45 * g, (strips - 1) * gap + 0.45 * g
    gx = np.arange(x0, x1 + 1e-9, spacing)
    gy = np.arange(y0, y1 + 1e-9, spacing)
    xx, yy = np.meshgrid(gx, gy)
    xy = np.column_stack([xx.ravel(), yy.ravel()]) + rng.uniform(-0.2, 0.2, (xx.size, 2)) * spacing
    z = relief * np.sin(xy[:, 0] / 700.0) * np.cos(xy[:, 1] / 900.0)
    xyz = np.column_stack([xy, z])
    ph, pt, xs = _observe(list(names), angles, centres, xyz, c, size)
    obs_xy = xs + rng.normal(0.0, noise, (len(pt), 2))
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


def _observe(names: list[str], angles: np.ndarray, centres: np.ndarray, xyz: np.ndarray,
             c: float, size: float) -> tuple[list[int], list[int], np.ndarray]:
    """Every point on every photo whose image it falls in (a margin of 5 % of the format)."""
    m, dm = rotations(angles)
    ph: list[int] = []
    pt: list[int] = []
    xs = []
    n = len(xyz)
    for j in range(len(names)):
        pr = project(np.repeat(m[j:j + 1], n, 0), np.repeat(dm[j:j + 1], n, 0),
                     np.broadcast_to(centres[j], (n, 3)), xyz, c)
        inside = np.flatnonzero((np.abs(pr.xy) < 0.45 * size).all(axis=1) & (pr.depth < 0))
        ph += [j] * len(inside)
        pt += inside.tolist()
        xs.append(pr.xy[inside])
    return ph, pt, np.concatenate(xs)


def _planned(strips: int, photos: int, c: float, scale: float, size: float, forward: float,
             side: float, relief: float, noise: float, seed: int, attitude: float,
             layout: int, control: str | PointTable, sigma_control: float | None,
             sigma_centres: float | None, cross: bool, height_jitter: float) -> SimBlock:
    """The block of a layout per model (the module docstring; ``roorient.bundle.plan``)."""
    from roorient.bundle.plan import control_pattern, lattice

    if strips < 1 or photos < 2:
        raise ValueError(f"{strips}x{photos}; expected at least 1 strip of 2 photos")
    rng = np.random.default_rng(seed)
    h = c * scale / 1000.0
    g = size * scale / 1000.0
    base, gap = g * (1.0 - forward), g * (1.0 - side)
    names, centres, angles = _photos(strips, photos, base, gap, h, cross)
    k = len(names)
    centres[:, 2] += rng.normal(0.0, height_jitter * h, k)
    angles = angles + rng.normal(0.0, attitude, (k, 3))
    pnames, xy, rc = lattice(strips, photos, base, gap, layout)
    z = relief * np.sin(xy[:, 0] / 700.0) * np.cos(xy[:, 1] / 900.0) + 0.0  # no -0.0
    xyz = np.column_stack([xy, z])
    ph, pt, oxy = _observe(names, angles, centres, xyz, c, size)
    oxy = oxy + rng.normal(0.0, noise, oxy.shape)
    if isinstance(control, PointTable):
        where = {p: i for i, p in enumerate(pnames)}
        unknown = [p for p in control.points if p not in where]
        if unknown:
            raise ValueError(f"{control.source}: point {unknown[0]} is not a point of the "
                             f"block (ids P01001..{pnames[-1]}, docs/design.md)")
        cp = np.array([where[p] for p in control.points], int)
        roles = control.roles or ("control",) * len(cp)
        sig = control.sigma
        if sig is None and sigma_control is not None:
            sig = np.full((len(cp), 3), float(sigma_control))
    else:
        cp, roles = control_pattern(control, xy, rc, base, gap)
        sig = None if sigma_control is None else np.full((len(cp), 3), float(sigma_control))
    cxyz = xyz[cp].copy()
    if noise > 0 and sig is not None:
        cxyz += rng.normal(0.0, 1.0, cxyz.shape) * sig
    ctrl = PointTable("control.csv", tuple(pnames[i] for i in cp), cxyz,
                      None if sig is None else np.array(sig, float), tuple(roles),
                      tuple(range(2, 2 + len(cp))))
    gnss = None
    if sigma_centres is not None:
        cobs = centres.copy()
        if noise > 0:
            cobs += rng.normal(0.0, sigma_centres, cobs.shape)
        gnss = PointTable("centres.csv", tuple(names), cobs, np.full((k, 3), sigma_centres),
                          (), tuple(range(2, 2 + k)))
    obs = Observations("observations.csv", tuple(names[i] for i in ph),
                       tuple(pnames[i] for i in pt), oxy[:, 0].copy(), oxy[:, 1].copy(), None,
                       tuple(range(2, 2 + len(ph))), {"focal": str(c), "unit": "mm"})
    return SimBlock(obs, ctrl, tuple(names), angles, centres, pnames, xyz, c, gnss, base,
                    gap, scale)
