"""How the bundle's time and memory grow with the block (issue 23).

    OPENBLAS_NUM_THREADS=1 python benchmarks/bundle.py [STRIPS,PHOTOS ...]

Default blocks 3,8 5,20 10,20 (24, 100 and 200 photos of roorient.bundle.simulate:
c = 152 mm, 1:10 000, 60 % / 30 %, perimeter control held fixed, 5 µm noise).  For each:
the automatic approximations, the adjustment with every statistic (wall time), the
numpy peak memory (tracemalloc) and the sizes.  One BLAS thread: on a shared machine
OpenBLAS's threads make the small solves 30 times slower.

pycolmap 4.2.1 installs here (pip install pycolmap), but the comparison with its bundle
adjuster on the same block (control held fixed) is not written yet: see docs/bundle.md.
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from dataclasses import replace

import numpy as np

from roorient.bundle.approximations import approximate
from roorient.bundle.block import build_block
from roorient.bundle.estimate import adjust_bundle
from roorient.bundle.simulate import simulate_block


def one(strips: int, photos: int) -> None:
    sb = simulate_block(strips, photos)
    rng = np.random.default_rng(1)
    obs = replace(sb.obs, x=sb.obs.x + rng.normal(0, 0.005, len(sb.obs.x)),
                  y=sb.obs.y + rng.normal(0, 0.005, len(sb.obs.y)))
    t0 = time.perf_counter()
    b = build_block(obs, sb.c, sb.control, sigma_image=0.005)
    ap = approximate(b)
    t1 = time.perf_counter()
    sol = adjust_bundle(b, ap.angles, ap.centres, ap.xyz, sigma0=1.0)
    t2 = time.perf_counter()
    tracemalloc.start()  # a second adjustment, for its memory only (tracing is slow)
    adjust_bundle(b, ap.angles, ap.centres, ap.xyz, sigma0=1.0)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"{strips:3d} x {photos:3d} = {len(b.photos):5d} photos, {len(b.points):6d} points, "
          f"{len(b.photo):7d} image points: approximations {t1 - t0:7.2f} s, adjustment "
          f"{t2 - t1:7.2f} s ({sol.iterations} iterations), peak {peak / 2**20:7.1f} MB, "
          f"m0 {sol.m0:.3f}")


def main(args: list[str]) -> int:
    blocks = [tuple(int(v) for v in a.split(",")) for a in args] or [(3, 8), (5, 20),
                                                                      (10, 20)]
    for s, p in blocks:
        one(s, p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
