"""Planning a block before it is flown: the precision and the reliability the bundle
will have, from the geometry alone (``roorient design --block``).

The block (``BlockPlan``) is the one ``roorient simulate --block`` writes with the same
options (``roorient.bundle.simulate.simulate_block``: its ids, its conventions): photos
flown vertically at the nominal height, the points of the layout per model, the control
pattern.  The prediction is the bundle's own: the block built from the noise-free image
coordinates (``roorient.bundle.block.build_block``), adjusted with no iteration from the
truth (``adjust_bundle(..., max_iter=0)``: the normal equations at v0 = 0, their
cofactors and the statistics of ``roorient bundle``) with sigma0 = 1 a priori, so
that the std are sigma_image's (image coordinates) and the control's and centres'
sigmas.  Nothing of it depends on measurements.

Lengths in metres (object), the image std in mm; angles in radians.  "Image scale"
units: sigma / (m_b sigma_image), sigma_image in metres at the image (the form of the
classic tables).  Where a point lies: strip = the nearest strip axis (1..S), model =
the model whose base its X falls on (1..P-1; a point at a photo's nadir goes to the
model that starts there, the last one to the last model).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from roorient.bundle.block import Block, build_block
from roorient.bundle.estimate import Solution, adjust_bundle
from roorient.bundle.simulate import SimBlock, simulate_block
from roorient.design.block_reliability import extreme
from roorient.io.ground import PointTable

SCHEMA = "roorient/design-block/1"
#: a block whose points' std exceed this many image-scale units (or whose cofactors are
#: negative: a singular system) is "not held": a mode the control does not fix (e.g.
#: strips turning about their side-overlap rows)
HELD = 1000.0


@dataclass(frozen=True)
class BlockPlan:
    """The options of ``design --block`` and ``simulate --block``: one block."""

    strips: int
    photos: int
    c: float = 152.0  # principal distance, mm
    size: float = 230.0  # image format, mm (square)
    scale: float = 10000.0  # m_b of 1 : m_b
    forward: float = 0.6
    side: float = 0.3
    layout: int = 6  # points per model
    relief: float = 0.0  # m
    cross_strips: bool = False
    control: str | PointTable = "perimeter:4"
    sigma_control: float | None = 0.01  # m; None: held fixed
    sigma_centres: float | None = None  # m; None: no GNSS centres
    sigma_image: float = 0.005  # mm

    @property
    def height(self) -> float:
        """The flying height above the datum Z = 0, m."""
        return self.c * self.scale / 1000.0

    def simulate(self, noise: float = 0.0, seed: int = 1) -> SimBlock:
        return simulate_block(self.strips, self.photos, c=self.c, scale=self.scale,
                              size=self.size, forward=self.forward, side=self.side,
                              relief=self.relief, noise=noise, seed=seed, attitude=0.0,
                              layout=self.layout, control=self.control,
                              sigma_control=self.sigma_control,
                              sigma_centres=self.sigma_centres,
                              cross_strips=self.cross_strips, height_jitter=0.0)

    def build(self, sim: SimBlock) -> Block:
        return build_block(sim.obs, sim.c, sim.control if len(sim.control.points) else None,
                           sim.centres_obs, self.sigma_image)

    def describe(self) -> dict[str, Any]:
        ctrl = self.control if isinstance(self.control, str) else self.control.source
        return {"strips": self.strips, "photos_per_strip": self.photos, "focal": self.c,
                "format_size": self.size, "scale": self.scale, "height": self.height,
                "overlap": self.forward, "sidelap": self.side,
                "points_per_model": self.layout, "relief": self.relief,
                "cross_strips": self.cross_strips, "control": ctrl,
                "sigma_control": self.sigma_control, "sigma_centres": self.sigma_centres,
                "sigma_image": self.sigma_image}


@dataclass(frozen=True)
class Prediction:
    plan: BlockPlan
    sim: SimBlock
    block: Block
    sol: Solution
    point_std: np.ndarray  # (P, 3) m, in the block's point order
    photo_std: np.ndarray  # (K, 6) X, Y, Z (m), omega, phi, kappa (rad)
    strip: np.ndarray  # (P,) 1..S
    model: np.ndarray  # (P,) 1..P-1
    reliability: dict[str, Any]

    def summary(self) -> dict[str, Any]:
        """rms and max of sX, sY, sZ of the points (and where the max is), the same in
        image-scale units, and the photos' rms and max std."""
        unit = self.plan.scale * self.plan.sigma_image / 1000.0
        d = np.diagonal(self.sol.cof.points, axis1=1, axis2=2)  # negative: singular
        held = bool(np.all(np.isfinite(d)) and d.min() >= -(1e-6 * unit) ** 2
                    and self.point_std.max() <= HELD * unit)
        out: dict[str, Any] = {"image_scale_unit": unit, "held": held}
        for j, a in enumerate("XYZ"):
            s = self.point_std[:, j]
            k = extreme(s)
            out["s" + a] = {"rms": _rms(s), "max": float(s[k]),
                            "rms_image_scale": _rms(s) / unit,
                            "max_image_scale": float(s[k]) / unit,
                            "at": {"point": self.block.points[k], "strip": int(self.strip[k]),
                                   "model": int(self.model[k])}}
        names = ("sX", "sY", "sZ", "somega", "sphi", "skappa")
        out["photos"] = {n: {"rms": _rms(self.photo_std[:, j]),
                             "max": float(self.photo_std[:, j].max())}
                         for j, n in enumerate(names)}
        return out

    def to_dict(self) -> dict[str, Any]:
        from roorient.record import clean

        b, sim = self.block, self.sim
        where = {p: i for i, p in enumerate(sim.points)}
        pts = []
        for k, name in enumerate(b.points):
            x, y, z = sim.xyz[where[name]]
            pts.append({"point": name, "role": b.roles[k], "n_rays": int(b.n_rays[k]),
                        "strip": int(self.strip[k]), "model": int(self.model[k]),
                        "X": x, "Y": y, "Z": z, "sX": self.point_std[k, 0],
                        "sY": self.point_std[k, 1], "sZ": self.point_std[k, 2]})
        pw = {p: i for i, p in enumerate(sim.photos)}
        photos = []
        for j, name in enumerate(b.photos):
            cx, cy, cz = sim.centres[pw[name]]
            photos.append({"photo": name, "X": cx, "Y": cy, "Z": cz,
                           **{n: self.photo_std[j, i] for i, n in enumerate(
                               ("sX", "sY", "sZ", "somega", "sphi", "skappa"))}})
        return clean({"schema": SCHEMA, "block": self.plan.describe(),
                      "units": {"length": "m", "image": "mm", "angle": "rad"},
                      "base": sim.base, "strip_spacing": sim.gap,
                      "points": pts, "photos": photos, "summary": self.summary(),
                      "reliability": self.reliability})


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a)))) if len(a) else float("nan")


def predict(plan: BlockPlan) -> Prediction:
    """The precision and reliability of the block (see the module docstring)."""
    sim = plan.simulate()
    b = plan.build(sim)
    pw = {p: i for i, p in enumerate(sim.photos)}
    kw = {p: i for i, p in enumerate(sim.points)}
    rows = np.array([pw[p] for p in b.photos], int)
    xyz = sim.xyz[[kw[p] for p in b.points]]
    with np.errstate(divide="ignore", invalid="ignore"):  # untestable observations: r = 0
        sol = adjust_bundle(b, sim.angles[rows], sim.centres[rows], xyz, sigma0=1.0,
                            max_iter=0)
    strip = np.clip(np.rint(xyz[:, 1] / sim.gap).astype(int) + 1, 1, plan.strips)
    model = np.clip(np.floor(xyz[:, 0] / sim.base + 1e-9).astype(int) + 1, 1, plan.photos - 1)
    from roorient.design.block_reliability import reliability

    # a negative cofactor is a singular system's rounding (a block not held): its std is
    # undetermined (inf, null in JSON), never the 0 that sqrt(clip(d)) would print
    pd = np.diagonal(sol.cof.points, axis1=1, axis2=2)
    cd = np.diagonal(sol.cof.photo_diag, axis1=1, axis2=2)
    point_std = np.where(pd < 0, np.inf, sol.point_std())
    photo_std = np.where(cd < 0, np.inf, sol.photo_std())
    return Prediction(plan, sim, b, sol, point_std, photo_std, strip, model,
                      reliability(sol, plan.scale))


def _with_perimeter(control: str, spacing: float) -> str:
    """The pattern with its perimeter spacing replaced (a height-chains part is kept)."""
    parts = [p for p in control.split(",") if not p.strip().startswith("perimeter")]
    return ",".join([f"perimeter:{spacing:g}", *parts])


@dataclass(frozen=True)
class SweepRow:
    spacing: float
    prediction: Prediction


def sweep(plan: BlockPlan, spacings: list[float]) -> list[SweepRow]:
    """The prediction for each perimeter spacing (bases), the rest of the plan kept."""
    base = plan.control if isinstance(plan.control, str) else "perimeter:1"
    if not base.strip().startswith("perimeter"):
        base = "perimeter:1"
    return [SweepRow(s, predict(replace(plan, control=_with_perimeter(base, s))))
            for s in spacings]


def widest(rows: list[SweepRow], target_z: float | None, target_xy: float | None
           ) -> SweepRow | None:
    """The widest spacing whose max sZ (and max of sX, sY) meets the targets."""
    ok = []
    for r in rows:
        s = r.prediction.point_std
        if target_z is not None and not s[:, 2].max() <= target_z:
            continue
        if target_xy is not None and not s[:, :2].max() <= target_xy:
            continue
        ok.append(r)
    return max(ok, key=lambda r: r.spacing) if ok else None


def monte_carlo(plan: BlockPlan, runs: int, seed0: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """``runs`` noisy blocks (``plan.simulate`` with seeds seed0, seed0 + 1, ...)
    adjusted by the bundle from the truth: per axis X, Y, Z the ratio spread / predicted
    std over the tie points (sqrt of the mean squared error over the mean predicted
    variance) and its Monte Carlo standard error (from the runs' ratios)."""
    pred = predict(plan)
    var = pred.point_std ** 2
    tie = np.array([r == "tie" for r in pred.block.roles])
    per_run = []
    for n in range(runs):
        sim = plan.simulate(noise=plan.sigma_image, seed=seed0 + n)
        b = plan.build(sim)
        if b.points != pred.block.points or b.photos != pred.block.photos:
            raise AssertionError("the simulated block is not the predicted one")
        rows = [sim.photos.index(p) for p in b.photos]
        kw = {p: i for i, p in enumerate(sim.points)}
        truth = sim.xyz[[kw[p] for p in b.points]]
        with np.errstate(divide="ignore", invalid="ignore"):
            sol = adjust_bundle(b, sim.angles[rows], sim.centres[rows], truth, sigma0=1.0)
        if not sol.converged:
            raise AssertionError(f"run {n} did not converge")
        err = sol.xyz - truth
        per_run.append((err[tie] ** 2).mean(axis=0) / var[tie].mean(axis=0))
    q = np.array(per_run)  # (runs, 3): mean 1 when the prediction is true
    ratio = np.sqrt(q.mean(axis=0))
    se = q.std(axis=0, ddof=1) / np.sqrt(runs) / (2 * ratio)
    return ratio, se
