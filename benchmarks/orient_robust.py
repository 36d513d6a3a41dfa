"""Robust orient against gross mismatches: a Monte Carlo of matched-point pairs.

    python benchmarks/orient_robust.py [--pairs 100] [--n 500] [--outliers 0.2]
                                       [--robust huber] [--seed 1]

Each pair: N points over the overlap of a 23 cm pair (c = 153 mm, bx = 90 mm,
+-10 % relief), random elements (by, bz within +-5 mm, angles within +-4 deg),
image noise 5 um on all four coordinates; then a share of the points (default
20 %) are gross mismatches: the right image point is moved by 0.5 to 20 mm in a
random direction (a wrong match of a nearby feature).  For every pair it runs

* ``orient --robust METHOD`` on all N points, and
* the plain least-squares fit (parallax criterion) on the clean points alone,

and prints the rms error of each element over the pairs (by, bz in mm, angles
in mgon) and the ratio robust / clean.  The target (issue 13): every ratio
<= 1.10.  It also counts the mismatches rejected and the good points lost.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from roorient.io.images import ImagePair  # noqa: E402
from roorient.relative.iterate import orient_pair, project_pair  # noqa: E402

FOCAL, BX, SIGMA = 153.0, 90.0, 0.005


def simulate(rng: np.random.Generator, n: int, share: float
             ) -> tuple[np.ndarray, ImagePair, ImagePair, np.ndarray]:
    """(truth, pair with mismatches, clean-only pair, mismatch mask)."""
    truth = np.concatenate([rng.uniform(-5, 5, 2), np.radians(rng.uniform(-4, 4, 3))])
    X = rng.uniform(-0.1 * BX, 1.1 * BX, n)
    Y = rng.uniform(-90.0, 90.0, n)
    Z = -FOCAL * (1 + rng.uniform(-0.1, 0.1, n))
    x1, y1, x2, y2 = (c + rng.normal(0, SIGMA, n)
                      for c in project_pair(X, Y, Z, focal=FOCAL, bx=BX, totals=truth))
    bad = np.zeros(n, bool)
    bad[rng.choice(n, int(round(share * n)), replace=False)] = True
    size = rng.uniform(0.5, 20.0, bad.sum())
    angle = rng.uniform(0, 2 * np.pi, bad.sum())
    x2 = x2.copy()
    y2 = y2.copy()
    x2[bad] += size * np.cos(angle)
    y2[bad] += size * np.sin(angle)
    pts = tuple(f"P{i}" for i in range(n))

    def pair(keep: np.ndarray) -> ImagePair:
        return ImagePair(name="mc", source=None, points=tuple(p for p, k in zip(pts, keep) if k),
                         x1=x1[keep], y1=y1[keep], x2=x2[keep], y2=y2[keep], sigma=None,
                         focal=FOCAL)

    return truth, pair(np.ones(n, bool)), pair(~bad), bad


def run(pairs: int, n: int, share: float, method: str, seed: int) -> dict[str, object]:
    rng = np.random.default_rng(seed)
    err_r, err_c = [], []
    caught = lost = failed = 0
    for _ in range(pairs):
        truth, dirty, clean, bad = simulate(rng, n, share)
        r = orient_pair(dirty, bx=BX, robust=method, std=False)
        c = orient_pair(clean, bx=BX, std=False)
        if not r.converged:
            failed += 1
            continue
        err_r.append(r.totals - truth)
        err_c.append(c.totals - truth)
        acc = r.accepted if r.accepted is not None else np.ones(n, bool)
        caught += int(np.count_nonzero(bad & ~acc))
        lost += int(np.count_nonzero(~bad & ~acc))
    unit = np.array([1.0, 1.0, *[200.0 / np.pi * 1000] * 3])  # mm, mgon
    rms_r = np.sqrt(np.mean(np.square(err_r), axis=0)) * unit
    rms_c = np.sqrt(np.mean(np.square(err_c), axis=0)) * unit
    return {"rms_robust": rms_r, "rms_clean": rms_c, "ratio": rms_r / rms_c,
            "failed": failed, "caught": caught, "lost": lost,
            "mismatches": int(round(share * n)) * pairs}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, default=100)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--outliers", type=float, default=0.2)
    ap.add_argument("--robust", default="huber")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    t0 = time.perf_counter()
    out = run(a.pairs, a.n, a.outliers, a.robust, a.seed)
    print(f"{a.pairs} pairs of {a.n} points, {a.outliers:.0%} gross mismatches, "
          f"--robust {a.robust}, seed {a.seed} ({time.perf_counter() - t0:.0f} s)")
    print(f"{'element':8} {'rms robust':>12} {'rms clean LSQ':>14} {'ratio':>7}")
    for i, name in enumerate(("by mm", "bz mm", "ω mgon", "φ mgon", "κ mgon")):
        print(f"{name:8} {out['rms_robust'][i]:12.5f} {out['rms_clean'][i]:14.5f} "  # type: ignore[index]
              f"{out['ratio'][i]:7.3f}")  # type: ignore[index]
    ratio = np.asarray(out["ratio"])
    print(f"largest ratio {ratio.max():.3f} (target <= 1.10: "
          f"{'met' if ratio.max() <= 1.10 else 'NOT met'}); failed pairs {out['failed']}; "
          f"mismatches rejected {out['caught']} of {out['mismatches']}; good points rejected "
          f"{out['lost']}")


if __name__ == "__main__":
    main()
