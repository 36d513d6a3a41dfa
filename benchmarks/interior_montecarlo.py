"""The raw chain's Monte Carlo (issue 22): noisy fiducial marks and points, pixels ->
interior orientation -> refinement -> orient, as ``orient --camera --marks`` runs it
(unweighted fiducial fits, their std from s0; the orientation's from m0).  Every run
reports its own std; the spread of the elements over RUNS runs is compared with the rms
of the reported std: the total (image + interior part) and the image part alone.

    python benchmarks/interior_montecarlo.py [RUNS=1000] [POINTS=30] [FIDUCIALS=4]
                                             [CRITERION=parallax]

FIDUCIALS 4 takes the corner marks, 8 every mark of the synthetic camera.  Not a test
(about 0.15 s per run); tests/test_interior_propagation.py runs 250 with the std of the
noise-free pair.  Target: spread / total std within 0.9 .. 1.1 for every element.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from roorient.interior.raw import interior_of, refined_observations
from roorient.interior.synthetic import FIDUCIALS, raw_pair
from roorient.io.marks import PhotoRows
from roorient.relative.iterate import orient_pair

NOISE = 0.5  # px, marks and points alike
NAMES = ("by", "bz", "omega", "phi", "kappa")


def _rows(photo: str, ids: tuple[str, ...], uv: tuple[np.ndarray, np.ndarray]) -> PhotoRows:
    u, v = uv
    return PhotoRows(photo, "sim.csv", ids, np.asarray(u), np.asarray(v),
                     tuple(range(2, len(u) + 2)), 2)


def main(runs: int = 1000, points: int = 30, fiducials: int = 4,
         criterion: str = "parallax") -> int:
    ids = tuple(FIDUCIALS)[4:] if fiducials == 4 else tuple(FIDUCIALS)
    at = [list(FIDUCIALS).index(f) for f in ids]
    raw = raw_pair(seed=1, n=points)
    rng = np.random.default_rng(20261218)
    est, var, var_image = [], [], []
    t0 = time.perf_counter()
    for _ in range(runs):
        def noisy(u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return u + rng.normal(0, NOISE, u.shape), v + rng.normal(0, NOISE, v.shape)
        ios = {p: interior_of(raw.camera, _rows(p, ids, noisy(raw.marks[p][0][at],
                                                               raw.marks[p][1][at])))
               for p in "LR"}
        photos = [_rows(p, raw.points, noisy(*raw.pixels[p])) for p in "LR"]
        pair = refined_observations(raw.camera, photos, ios, "m").pair(
            "L", "R", focal=raw.camera.focal)
        res = orient_pair(pair, bx=raw.bx, criterion=criterion)
        assert res.converged and res.std is not None and res.std_image is not None
        est.append(res.totals)
        var.append(res.std ** 2)
        var_image.append(res.std_image ** 2)
    dt = (time.perf_counter() - t0) / runs
    spread = np.std(est, axis=0, ddof=1)
    total = spread / np.sqrt(np.mean(var, axis=0))
    image = spread / np.sqrt(np.mean(var_image, axis=0))
    se = 1.0 / np.sqrt(2 * (runs - 1))
    print(f"{runs} runs, {points} points, {fiducials} fiducials, {NOISE} px, {criterion}: "
          f"{dt:.3f} s per run; Monte Carlo standard error of a ratio {se:.3f}")
    print(f"{'element':8s} {'spread/std':>11s} {'spread/std_image':>17s}")
    for i, name in enumerate(NAMES):
        print(f"{name:8s} {total[i]:11.3f} {image[i]:17.3f}")
    ok = bool(np.all(np.abs(total - 1.0) < 0.1))
    print("target 0.9 .. 1.1 for every element:", "met" if ok else "NOT MET")
    return 0 if ok else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(main(*(int(a) for a in args[:3]), *args[3:4]))
