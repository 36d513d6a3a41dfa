"""`roorient design --strip K`'s predicted std of the last projection centre against the
spread of RUNS noisy strips of the same layout (issue 14: planning agrees with the Monte
Carlo).

    python benchmarks/design_strip_montecarlo.py [N] [K] [RUNS]

N the paper layout (case M, b = 90, k = 80, z = 152 mm), K models, image noise 5 µm on
x and y of every photo; default 20 6 200.  Prints the predicted sX, sY, sZ and the
ratios spread / predicted with the standard error of a std from RUNS runs.
"""
import sys
import time
from dataclasses import replace

import numpy as np

from roorient.design.layouts import paper_layout
from roorient.design.strip_growth import strip_growth, strip_observations
from roorient.strip.orient import orient_strip
from roorient.strip.propagate import outputs

args = [int(a) for a in sys.argv[1:4]] + [20, 6, 200][len(sys.argv[1:4]):]
n, k, runs = args
lay = paper_layout(n, "M", 90.0, 80.0, 152.0)
g = strip_growth(lay, k, 0.005)
obs, c = strip_observations(lay, k, 0.005)
rng = np.random.default_rng(15)
last = []
t = time.time()
for _ in range(runs):
    o = replace(obs, x=obs.x + rng.normal(0, 0.005, len(obs.x)),
                y=obs.y + rng.normal(0, 0.005, len(obs.x)))
    r = orient_strip(o, focal=c, bx=90.0, sigma0=1.0, std=False)
    last.append(outputs(r.geometry, r.q)[7 * k:7 * k + 3])  # k scales, then 6 per photo
spread = np.std(np.array(last), axis=0, ddof=1)
pred = np.array([g.rows[-1][key] for key in ("sX", "sY", "sZ")])
print(f"N = {n}, {k} models, {runs} runs ({time.time() - t:.0f} s): predicted sX sY sZ",
      np.round(pred, 5), "spread/predicted", np.round(spread / pred, 3),
      f"(standard error of a std from {runs} runs: {1 / np.sqrt(2 * (runs - 1)):.3f})")
