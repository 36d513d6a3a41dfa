"""The chain's joint from a pair to ground control (issue 22, item 3): the check points'
object-space std of `absolute` (the control's and the model's covariance, the model's
rebuilt from its orient record) against the spread of RUNS noisy chains (noisy images ->
orient -> its record -> absolute with noisy control).  Every check coordinate's ratio
spread / std must be 0.9-1.1.

    python benchmarks/absolute_montecarlo.py [RUNS=300]

Not a test (about 0.15 s per run); tests/test_absolute_model_cov.py runs 60 and pools.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from roorient.absolute.result import orient_absolute
from roorient.io.ground import PointTable
from roorient.io.model_input import model_of_record
from roorient.relative.iterate import orient

sys.path.insert(0, "tests")
from test_absolute_model_cov import (  # noqa: E402  (the test's own pair and control)
    CONTROL,
    CTRL,
    NOISE,
    POINTS,
    ROLES,
    N,
    _pair,
)


def main(runs: int = 300) -> int:
    u0, obj = _pair()
    chk = [i for i in range(N) if i not in CONTROL]
    rng = np.random.default_rng(2026)
    errs, sds = [], []
    t0 = time.perf_counter()
    for _ in range(runs):
        rec = orient(*(u0 + rng.normal(0, NOISE, u0.shape)), focal=152.0, bx=92.0,
                     sigma=NOISE, sigma0=1.0, points=POINTS).to_dict()
        known = obj + rng.normal(0, CTRL, obj.shape)
        known[chk] = obj[chk]
        res = orient_absolute(model_of_record(rec, "<mc>"),
                              PointTable("<c>", POINTS, known, np.full((N, 3), CTRL), ROLES),
                              sigma0=1.0)
        assert res.precision is not None and res.precision.point_parts is not None
        errs.append(res.check_errors)
        sds.append(res.precision.point_std[chk])
    dt = time.perf_counter() - t0
    ratio = np.std(errs, axis=0, ddof=1) / np.mean(sds, axis=0)
    se = 1 / np.sqrt(2 * (runs - 1))
    print(f"{runs} runs, {dt / runs * 1e3:.0f} ms a run; standard error of a ratio {se:.3f}")
    for p, r in zip((POINTS[i] for i in chk), ratio):
        print(f"  {p}: X {r[0]:.3f}  Y {r[1]:.3f}  Z {r[2]:.3f}")
    ok = bool(np.all((ratio >= 0.9) & (ratio <= 1.1)))
    print(f"ratios {ratio.min():.3f} to {ratio.max():.3f}: {'ok' if ok else 'OUTSIDE 0.9-1.1'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:])))
