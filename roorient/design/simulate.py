"""Synthetic y-parallaxes for a layout: known elements, normal noise, a strip.

The parallaxes follow eq. (1) exactly (``roorient.model.predicted_parallax``)
about the layout's diagonalising centre (``diagonal_centre``), which is the
centre ``roorient adjust`` uses by default, plus N(0, sigma^2) noise.

* ``truth`` is given about the centre (``frame="centre"``) or base-centred
  (``frame="base"``: rotation about the right projection centre, the usual
  elements).  Base-centred truth is turned into centred truth with the
  inverse of the general eq. (2), ``to_base_matrix``.  Both are written into
  the metadata, so a round trip can be checked in either frame.
* Conventions as in ``roorient.model``: p_y = y of the right ray minus y of
  the left ray; the elements are the right projector's departure, as the
  parallax they produce; lengths in the layout's unit (mm at model scale in
  the examples), angles in radians.
* ``relief``: terrain relief of amplitude R (same length unit): z of every
  point becomes z + R * f(x, y) with a smooth random surface f (sum of three
  cosines with random wave numbers and phases from the seed, scaled to
  max |f| = 1).  The centre then is the weighted mean of z + y^2/z.
* ``models`` = K > 1 writes a strip: K models with the same layout and truth
  and independent noise (and relief), model ids ``m001`` ... in a ``model``
  column.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import IO, Any

import numpy as np

from roorient.design.layouts import Layout
from roorient.elements import DEPENDENT, ElementSet, element_set, independent_to_base
from roorient.model import ELEMENTS, diagonal_centre, predicted_parallax, to_base_matrix

SCHEMA = "roorient/simulate/1"


@dataclass(frozen=True)
class SimulatedModel:
    name: str
    points: tuple[str, ...]
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    py: np.ndarray
    centre: tuple[float, float, float]
    truth_centre: np.ndarray  # (5,) about ``centre``
    truth_base: np.ndarray  # (5,) base-centred


@dataclass(frozen=True)
class Simulation:
    layout: Layout
    models: tuple[SimulatedModel, ...]
    sigma: float
    seed: int | None
    relief: float
    frame: str
    truth: dict[str, float]
    meta: dict[str, str] = field(default_factory=dict)
    sigma_per_point: bool = False
    #: the element set of ``truth`` (``roorient.elements``); the truth of the other set
    #: is written beside it (eq. (2i): exact for the parallaxes of eq. (1)/(1i))
    elements: ElementSet = DEPENDENT

    def metadata(self) -> dict[str, str]:
        """'# key: value' lines for the CSV (the reader keeps unknown keys)."""
        m0 = self.models[0]
        meta: dict[str, str] = {
            "base": f"{self.layout.base:.10g}",
            "unit": self.layout.unit,
            "generator": SCHEMA,
            "layout": self.layout.name,
            "sigma": f"{self.sigma:.10g}" + (" (rms of per-point sigmas)"
                                              if self.sigma_per_point else ""),
            "seed": "none" if self.seed is None else str(self.seed),
            "relief": f"{self.relief:.10g}",
            "models": str(len(self.models)),
            "truth_frame": self.frame,
            "angle_unit": "rad",
        }
        for i, name in enumerate(ELEMENTS):
            meta[f"truth_{name}"] = f"{m0.truth_base[i]:.10g}"
        for i, name in enumerate(ELEMENTS):
            meta[f"truth_centre_{name}"] = f"{m0.truth_centre[i]:.10g}"
        if not self.elements.centred:
            meta["truth_elements"] = self.elements.name
            for name in self.elements.names:
                meta[f"truth_{name}"] = f"{self.truth[name]:.10g}"
        if len(self.models) > 1:
            # with relief every model has its own centre, hence its own centred truth
            meta["truth_centre_of"] = m0.name
        if len(self.models) == 1:
            x_d, y_d, z_d = m0.centre
            meta["centre"] = f"{x_d:.10g},{y_d:.10g},{z_d:.10g}"
        meta.update(self.meta)
        return meta

    def write_csv(self, stream: IO[str], digits: int = 6) -> None:
        for k, v in self.metadata().items():
            stream.write(f"# {k}: {v}\n")
        strip = len(self.models) > 1
        stream.write(("model," if strip else "") + "point,x,y,z,py\n")
        fmt = f"{{:.{digits}f}}"
        pfmt = f"{{:.{digits + 2}f}}"
        for m in self.models:
            for i, p in enumerate(m.points):
                row = [p, fmt.format(m.x[i]), fmt.format(m.y[i]), fmt.format(m.z[i]),
                       pfmt.format(m.py[i])]
                if strip:
                    row.insert(0, m.name)
                stream.write(",".join(row) + "\n")


def parse_truth(text: str, angle_factor: float = 1.0,
                elements: str | ElementSet = "dependent") -> dict[str, float]:
    """'db_y=0.01,dphi=-2e-4' -> dict; angles divided by ``angle_factor`` (to rad).
    ``elements`` names the set ('independent': dkappa1=...,domega2=...)."""
    es = element_set(elements)
    names = es.names
    out = {name: 0.0 for name in names}
    if not text.strip():
        return out
    for part in text.split(","):
        if "=" not in part:
            raise ValueError(f"{part!r}; expected NAME=VALUE with NAME one of "
                             f"{', '.join(names)}")
        key, value = (s.strip() for s in part.split("=", 1))
        if key not in out:
            raise ValueError(f"unknown element {key!r}; expected one of {', '.join(names)}")
        try:
            v = float(value)
        except ValueError:
            raise ValueError(f"{key}={value!r}; expected a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{key}={value!r}; expected a finite number")
        out[key] = v / angle_factor if key in es.angles else v
    return out


def _relief_surface(rng: np.random.Generator, x: np.ndarray, y: np.ndarray,
                    b: float, k: float) -> np.ndarray:
    f = np.zeros_like(x)
    for _ in range(3):
        wx, wy = rng.uniform(0.5, 2.0, size=2) * math.pi
        ph = rng.uniform(0, 2 * math.pi)
        f += np.cos(wx * x / b + wy * y / max(k, 1e-12) + ph)
    m = float(np.max(np.abs(f)))
    return f / m if m > 0 else f


def simulate(
    layout: Layout,
    truth: Mapping[str, float],
    *,
    frame: str = "base",
    sigma: float | np.ndarray = 0.003,
    relief: float = 0.0,
    seed: int | None = None,
    models: int = 1,
    rng: np.random.Generator | None = None,
    elements: str = "dependent",
) -> Simulation:
    """Simulate ``models`` models of ``layout`` (module docstring).

    ``elements="independent"``: ``truth`` holds dkappa1, dphi1, dkappa2, dphi2, domega2
    (eq. 1i, about the projection centres; ``frame`` does not apply); they become the
    base-centred truth by eq. (2i), which gives the parallaxes of eq. (1i) exactly.

    ``sigma`` is one std for every reading or one per point; the noise is
    ``rng.standard_normal(N) * sigma``.  ``rng`` (a numpy Generator) replaces
    ``seed`` when a caller draws its own numbers from the same stream.
    """
    if frame not in ("centre", "base"):
        raise ValueError(f"frame {frame!r}; expected 'centre' or 'base'")
    sig = np.asarray(sigma, dtype=float)
    if sig.ndim > 1 or (sig.ndim == 1 and sig.shape[0] != layout.n):
        raise ValueError(f"sigma has shape {sig.shape}; expected a number or one per point")
    if not np.all(sig >= 0):
        raise ValueError(f"sigma = {sigma}; expected sigma >= 0")
    if models < 1:
        raise ValueError(f"models = {models}; expected at least 1")
    if not relief >= 0:
        raise ValueError(f"relief = {relief}; expected relief >= 0")
    es = element_set(elements)
    unknown = set(truth) - set(es.names)
    if unknown:
        raise ValueError(f"unknown elements {sorted(unknown)}; expected {', '.join(es.names)}")
    given = np.array([float(truth.get(name, 0.0)) for name in es.names])
    t = given
    if not es.centred:  # eq. (2i): the base-centred dependent truth
        t = independent_to_base(layout.base) @ given
        frame = "base"
    if rng is None:
        rng = np.random.default_rng(seed)
    k = float(np.max(np.abs(layout.y))) if layout.n else 1.0
    out = []
    width = max(3, len(str(models)))
    for i in range(models):
        z = np.array(layout.z, dtype=float)
        if relief > 0:
            z = z + relief * _relief_surface(rng, layout.x, layout.y, layout.base, k)
            if np.any(z <= 0):
                raise ValueError(f"relief {relief:g} lifts points above the cameras (z <= 0); "
                                 "expected relief < z")
        centre = diagonal_centre(layout.x, layout.y, z)
        tm = to_base_matrix(centre, layout.base)
        if frame == "base":
            t_base = t
            t_centre = np.linalg.solve(tm, t)
        else:
            t_centre = t
            t_base = tm @ t
        py = predicted_parallax(t_centre, layout.x, layout.y, z, centre)
        if np.any(sig > 0):
            py = py + rng.standard_normal(py.shape) * sig
        for arr in (z, py, t_centre, t_base):
            arr.setflags(write=False)
        name = f"m{i + 1:0{width}d}" if models > 1 else layout.name.replace(" ", "_")
        out.append(SimulatedModel(name, layout.points, layout.x, layout.y, z, py,
                                  (float(centre[0]), float(centre[1]), float(centre[2])),
                                  t_centre, t_base))
    sigma_meta = float(sig) if sig.ndim == 0 else float(np.sqrt(np.mean(sig**2)))
    return Simulation(layout, tuple(out), sigma_meta, seed, float(relief), frame,
                      {name: float(v) for name, v in zip(es.names, given)},
                      sigma_per_point=bool(sig.ndim == 1), elements=es)


def summary(sim: Simulation) -> dict[str, Any]:
    """A small JSON-ready description (for stderr or tests)."""
    from roorient.result import clean

    return clean({"schema": SCHEMA, "layout": sim.layout.name, "n": sim.layout.n,
                  "models": len(sim.models), "meta": sim.metadata()})
