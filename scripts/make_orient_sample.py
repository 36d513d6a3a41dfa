"""Write samples/orient_pair.csv: a synthetic stereo pair with known orientation.

    python scripts/make_orient_sample.py [OUT.csv]

The truth (in the file's comments) is chosen as a photogrammetrist would meet
it: a 23 cm wide-angle camera (c = 152.0 mm), 60 % overlap (bx = 92 mm at
image scale), rotations of a few degrees, by and bz of a few mm, terrain
relief of +-10 % of the height, 15 points in a 3 x 5 grid around the six von
Gruber positions, image noise 5 um (seeded).  The coordinates are rounded to
1 um as a comparator would print them.  ``make_sample()`` returns the rows
and the truth for tests.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from roorient.relative.iterate import project_pair

FOCAL = 152.0
BX = 92.0
#: by, bz (mm at image scale), omega, phi, kappa (degrees)
TRUTH = {"by": 2.5, "bz": -1.8, "omega": 2.0, "phi": -1.5, "kappa": 3.0}
SIGMA = 0.005
SEED = 20261213


def true_points(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sample's model points X, Y, Z without noise (the first draws of ``rng``)."""
    xs = np.array([0.0, BX / 2, BX])
    ys = np.array([-85.0, -42.0, 0.0, 42.0, 85.0])
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    X = gx.ravel() + rng.uniform(-4, 4, gx.size)
    Y = gy.ravel() + rng.uniform(-4, 4, gy.size)
    Z = -FOCAL * (1 + rng.uniform(-0.1, 0.1, gx.size))
    return X, Y, Z


def make_sample(seed: int = SEED) -> tuple[list[tuple[str, float, float, float, float]],
                                           dict[str, float]]:
    rng = np.random.default_rng(seed)
    X, Y, Z = true_points(rng)
    t = np.array([TRUTH["by"], TRUTH["bz"], *np.radians([TRUTH["omega"], TRUTH["phi"],
                                                        TRUTH["kappa"]])])
    coords = project_pair(X, Y, Z, focal=FOCAL, bx=BX, totals=t)
    noisy = [np.round(c + rng.normal(0.0, SIGMA, c.shape), 3) for c in coords]
    rows = [(f"P{i + 1:02d}", *(float(c[i]) for c in noisy)) for i in range(X.size)]
    return rows, dict(TRUTH)  # type: ignore[return-value]


def main(argv: list[str]) -> None:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).parent.parent / "samples" / \
        "orient_pair.csv"
    rows, truth = make_sample()
    lines = [
        "# A synthetic stereo pair made by scripts/make_orient_sample.py (seed "
        f"{SEED}); image coordinates in mm",
        "# truth: " + ", ".join(f"{k} = {v}" for k, v in truth.items())
        + " (angles in degrees; by, bz in mm at bx = 92.0: with the default bx, the mean"
        " x-parallax, they scale by bx/92)",
        "# image noise "
        + f"{SIGMA} mm (rounded to 0.001 mm)",
        f"# focal: {FOCAL}",
        "# unit: mm",
        "point,x1,y1,x2,y2,sigma",
    ]
    lines += [f"{p},{x1:.3f},{y1:.3f},{x2:.3f},{y2:.3f},{SIGMA}" for p, x1, y1, x2, y2 in rows]
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out} ({len(rows)} points)", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv)
