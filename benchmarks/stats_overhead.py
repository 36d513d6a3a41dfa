"""What the statistics cost next to the stacked solve.

    python benchmarks/stats_overhead.py [M] [N]

Times ``solve_stack`` and ``stack_stats`` (redundancy numbers, w, t, MDB and
its effect, the global test) on M random N-point models and prints the ratio.
Best of 5 runs of each.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from roorient.model import design_matrix, diagonal_centre, to_base_matrix
from roorient.solve import solve_stack
from roorient.stats import stack_stats


def best(fn, repeat=5):  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    m = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 90, (m, n))
    y = rng.uniform(-80, 80, (m, n))
    z = 150 + rng.uniform(-10, 10, (m, n))
    p = 1 / rng.uniform(0.002, 0.005, (m, n)) ** 2
    c = diagonal_centre(x, y, z, p)
    a = design_matrix(x, y, z, c)
    l = rng.normal(0, 0.003, (m, n))
    t = to_base_matrix(c, 90.0)
    sol = solve_stack(a, l, p)
    ts = best(lambda: solve_stack(a, l, p))
    tst = best(lambda: stack_stats(a, p, sol.v, sol.Q, sol.vtpv, n - 5, base_t=t,
                                   sigma0_prior=1.0))
    print(f"M = {m} models of N = {n}: solve {ts * 1e3:.0f} ms, statistics {tst * 1e3:.0f} ms, "
          f"ratio statistics/solve = {tst / ts:.2f}")


if __name__ == "__main__":
    main()
