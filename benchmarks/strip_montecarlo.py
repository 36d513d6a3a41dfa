"""The full Monte Carlo of a strip (issue 14): the predicted std of every photo's position
and angles (first-order propagation of every model's covariance, roorient.strip.propagate)
against the spread of RUNS noisy strips; the last photo must agree within 15 %.

    python benchmarks/strip_montecarlo.py [RUNS=150] [PHOTOS=6] [CRITERION=parallax]

Not a test (it takes about 0.15 s per run); tests/test_strip.py runs 30.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from roorient.strip.orient import orient_strip
from roorient.strip.propagate import outputs
from roorient.strip.simulate import simulate_strip

NOISE = 0.005  # mm
BX = 92.0


def main(runs: int = 150, photos: int = 6, criterion: str = "parallax") -> int:
    obs0, _ = simulate_strip(photos, seed=1)
    first = replace(obs0, sigma=np.full(len(obs0.x), NOISE))
    pred = orient_strip(first, focal=152.0, bx=BX, sigma0=1.0, criterion=criterion)
    assert pred.std is not None
    k = len(pred.models)
    sd = pred.std
    rng = np.random.default_rng(20261215)
    t0 = time.perf_counter()
    out = []
    for _ in range(runs):
        o = replace(first, x=obs0.x + rng.normal(0, NOISE, len(obs0.x)),
                    y=obs0.y + rng.normal(0, NOISE, len(obs0.x)))
        r = orient_strip(o, focal=152.0, bx=BX, sigma0=1.0, std=False, criterion=criterion)
        out.append(outputs(r.geometry, r.q))
    spread = np.std(np.array(out), axis=0, ddof=1)
    took = time.perf_counter() - t0
    print(f"{criterion}: {runs} runs of a strip of {photos} photos in {took:.1f} s; "
          f"standard error of a std: {100 / np.sqrt(2 * (runs - 1)):.1f} %")
    print("photo   predicted std: X Y Z omega phi kappa  |  spread / predicted")
    ok = True
    for j in range(1, k + 1):
        s = slice(k + 6 * j, k + 6 * j + 6)
        with np.errstate(invalid="ignore"):  # photo 2's X is the datum: 0 / 0
            ratio = spread[s] / sd[s]
        print(f"{j + 1:5d}  " + " ".join(f"{v:.3g}" for v in sd[s]) + "  |  "
              + " ".join(f"{v:.3f}" for v in ratio))
        if j == k:
            ok = bool(np.all(np.abs(ratio - 1) < 0.15))
    print("scales: spread / predicted " + " ".join(f"{v:.3f}" for v in spread[1:k] / sd[1:k]))
    print("last photo within 15 %:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(main(*(int(a) for a in args[:2]), *args[2:3]))
