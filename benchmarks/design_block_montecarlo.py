"""The Monte Carlo of design --block (issue 26): RUNS noisy blocks of simulate --block
adjusted by the bundle (the library, from the truth), the spread of the tie points'
coordinates over design --block's predicted std (rms over the points).  Should be
0.9 .. 1.1 for X, Y, Z.

    python benchmarks/design_block_montecarlo.py [RUNS=100]

The blocks: 4 x 10 photos, c = 152 mm, 1:10 000, 60 % / 30 % overlap, 6 points per
model, 5 µm image noise, control sigma 0.01 m: perimeter control every 4 bases (flat),
perimeter every 6 bases with height chains every 3 (relief 40 m), and corners with GNSS
centres of 0.1 m.  tests/test_design_block.py runs 30 of each; docs/design.md quotes
this script's figures.
"""

from __future__ import annotations

import sys
import time

from roorient.design.block import BlockPlan, monte_carlo

PLANS = {
    "perimeter:4": BlockPlan(4, 10, control="perimeter:4"),
    "perimeter:6,height-chains:3, relief 40 m": BlockPlan(
        4, 10, control="perimeter:6,height-chains:3", relief=40.0),
    "corners, GNSS centres 0.1 m": BlockPlan(4, 10, control="corners", sigma_centres=0.1),
}


def main(runs: int = 100) -> int:
    print(f"{runs} runs of simulate --block | bundle, 4 x 10 photos; spread / predicted std "
          "(rms over the tie points) +- one MC standard error")
    bad = 0
    for name, plan in PLANS.items():
        t0 = time.perf_counter()
        ratio, se = monte_carlo(plan, runs, seed0=1000)
        dt = (time.perf_counter() - t0) / runs
        cells = "  ".join(f"{a} {r:.3f} +- {s:.3f}" for a, r, s in zip("XYZ", ratio, se))
        print(f"  {name:<42} {cells}   ({dt:.2f} s a run)")
        bad += int(any(not 0.9 <= r <= 1.1 for r in ratio))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:2])))
