"""How fast design --block sweeps (issue 26: "seconds, not minutes"): the prediction of
a 10 x 30 block (300 photos, 6 points per model) for perimeter control every 2, 4, 6, 8
bases, through the library, and the share of it spent in the bundle's normal equations
and their cofactors (``adjust_bundle(max_iter=0)``) against the building of the block.

    OPENBLAS_NUM_THREADS=1 python benchmarks/design_block.py [STRIPS=10] [PHOTOS=30]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from roorient.design.block import BlockPlan, predict, sweep


def main(strips: int = 10, photos: int = 30) -> int:
    plan = BlockPlan(strips, photos)
    t0 = time.perf_counter()
    rows = sweep(plan, [2, 4, 6, 8])
    total = time.perf_counter() - t0
    t1 = time.perf_counter()
    sim = plan.simulate()
    plan.build(sim)
    build = time.perf_counter() - t1
    t2 = time.perf_counter()
    predict(plan)
    one = time.perf_counter() - t2
    print(f"design --block {strips}x{photos} --sweep perimeter:2,4,6,8: {total:.2f} s "
          f"({len(rows[0].prediction.block.photos)} photos, "
          f"{len(rows[0].prediction.block.points)} points)")
    print(f"  one prediction {one:.2f} s, of which building the block {build:.2f} s "
          f"({build / one:.0%})")
    for r in rows:
        s = r.prediction.point_std
        print(f"  perimeter:{r.spacing:g}  rms sZ {np.sqrt(np.mean(s[:, 2] ** 2)):.3f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:3])))
