"""Regenerate the sample files in samples/ (deterministic: fixed seeds).

    python scripts/make_samples.py

Magnitudes are those of an analytical-plotter model at about image scale
(wide-angle camera, c = 152 mm): base b = 90 mm, model half-width k = 80 mm,
projection distance z around 152 mm, y-parallaxes of some um to tens of um,
reading noise 2-4 um.  The true elements are base-centred (rotation about the
right projection centre, the usual elements) and written into the metadata.
The parallaxes and their noise come from ``roorient.design.simulate`` (eq. 1 about the
diagonalising centre, the base-centred truth converted by eq. 2); the script
keeps its own layouts, relief, per-point sigmas and seeds, so the files are
byte-identical to the earlier direct computation.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roorient.design.layouts import Layout
from roorient.model import ELEMENTS
from roorient.design.simulate import simulate

HERE = Path(__file__).resolve().parent.parent / "samples"

TRUTH = {"db_y": 0.012, "db_z": -0.018, "dkappa": 1.2e-4, "dphi": -2.1e-4, "domega": 1.6e-4}


def gruber6(b: float, k: float) -> tuple[np.ndarray, np.ndarray, list[str]]:
    x = np.array([0.0, b, 0.0, b, 0.0, b])
    y = np.array([0.0, 0.0, k, k, -k, -k])
    return x, y, ["1", "2", "3", "4", "5", "6"]


def twenty(b: float, k: float) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The paper's 20-point layout, case M: d = k/2, e = b/3 (section 2.7)."""
    d, e = k / 2, b / 3
    xs: list[float] = []
    ys: list[float] = []
    for xc, sx in ((0.0, 1.0), (b, -1.0)):
        for xx in (xc, xc + sx * e):
            ys.append(0.0)
            xs.append(xx)
            for yy in (k, k - d, -k, -(k - d)):
                xs.append(xx)
                ys.append(yy)
    names = [f"P{i + 1:02d}" for i in range(len(xs))]
    return np.array(xs), np.array(ys), names


def parallaxes(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, b: float, truth: np.ndarray,
    sigma: float | np.ndarray, rng: np.random.Generator,
) -> np.ndarray:
    """y-parallaxes of eq. (1) for base-centred ``truth`` plus noise, by roorient.design.simulate."""
    lay = Layout("sample", x, y, z, b, tuple(str(i) for i in range(len(x))))
    sim = simulate(lay, dict(zip(ELEMENTS, truth)), frame="base", sigma=sigma, rng=rng)
    return np.asarray(sim.models[0].py)


def write(path: Path, meta: dict[str, object], header: list[str], rows: list[list[object]]) -> None:
    with path.open("w", encoding="utf-8", newline="\n") as f:
        for k, v in meta.items():
            f.write(f"# {k}: {v}\n")
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(f"{v:.6f}" if isinstance(v, float) else str(v) for v in r) + "\n")


def truth_meta(truth: dict[str, float]) -> dict[str, object]:
    return {f"truth_{k}": f"{truth[k]:g}" for k in ELEMENTS}


def main() -> None:
    HERE.mkdir(exist_ok=True)
    b, k, c = 90.0, 80.0, 152.0
    tvec = np.array([TRUTH[e] for e in ELEMENTS])

    # 1. six von Gruber points, flat terrain, height from the metadata
    rng = np.random.default_rng(6)
    x, y, names = gruber6(b, k)
    z = np.full(6, c)
    py = parallaxes(x, y, z, b, tvec, 0.003, rng)
    meta = {"description": "six von Gruber points, flat terrain, reading noise 3 um",
            "base": b, "height": c, "unit": "mm", **truth_meta(TRUTH), "truth_frame": "base",
            "noise_sigma": 0.003}
    write(HERE / "gruber6.csv", meta, ["point", "x", "y", "py"],
          [[n, float(xx), float(yy), round(float(p), 4)] for n, xx, yy, p in zip(names, x, y, py)])

    # 2. twenty points with terrain relief and per-point sigma
    rng = np.random.default_rng(24)
    x, y, names = twenty(b, k)
    z = c + rng.uniform(-8.0, 8.0, x.size)  # +-8 mm relief at model scale
    sigma = np.where(np.abs(y) > 0.9 * k, 0.004, 0.002)  # corners read less well
    py = parallaxes(x, y, z, b, tvec, sigma, rng)
    meta = {"description": "20-point layout of section 2.3 (case M), terrain relief +-8 mm, "
            "per-point sigma", "base": b, "unit": "mm", **truth_meta(TRUTH),
            "truth_frame": "base"}
    write(HERE / "model20.csv", meta, ["point", "x", "y", "z", "py", "sigma"],
          [[n, float(a), float(bb), float(cc), round(float(p), 4), float(s)]
           for n, a, bb, cc, p, s in zip(names, x, y, z, py, sigma)])

    # 3. a strip of five models, 12 points each, with a base column
    rng = np.random.default_rng(5)
    rows: list[list[object]] = []
    for m in range(5):
        bm = 88.0 + 1.0 * m
        truth = tvec * rng.uniform(0.5, 1.5, 5) * rng.choice([-1, 1], 5)
        xs = np.array([0, bm / 3, 2 * bm / 3, bm] * 3, dtype=float)
        ys = np.repeat([k, 0.0, -k], 4)
        zs = c + rng.uniform(-5.0, 5.0, 12)
        py = parallaxes(xs, ys, zs, bm, truth, 0.003, rng)
        for i in range(12):
            rows.append([f"M{m + 1:02d}", f"{m + 1:02d}{i + 1:02d}", float(xs[i]), float(ys[i]),
                         float(zs[i]), round(float(py[i]), 4), bm])
    meta = {"description": "a strip of five models, 12 points each, reading noise 3 um",
            "unit": "mm"}
    write(HERE / "strip.csv", meta, ["model", "point", "x", "y", "z", "py", "base"], rows)


if __name__ == "__main__":
    main()
