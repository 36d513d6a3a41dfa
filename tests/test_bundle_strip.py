"""The bundle against the strip (issue 23): on one strip of 8 photos with the same
control, read from the same files, the bundle's std of the last photo are smaller than
``strip --control``'s, and both are true by a seeded Monte Carlo (a short version of
benchmarks/bundle_strip.py, which runs 150 and whose figures are in docs/bundle.md)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

from bundle_strip import ELEMENTS, monte_carlo  # noqa: E402

RUNS = 40


def test_the_bundle_beats_the_strip_and_both_std_are_true():
    mc = monte_carlo(RUNS, seed=7)
    se = 1.0 / np.sqrt(2 * (RUNS - 1))  # of a std ratio: 0.113
    std = {}
    for name in ("bundle", "strip"):
        s = np.sqrt(np.mean(mc[name + "_s"] ** 2, axis=0))
        spread = np.sqrt(np.mean(mc[name + "_e"] ** 2, axis=0))
        ratio = spread / s
        for k, r in zip(ELEMENTS, ratio):
            assert abs(r - 1) < 3 * se, (name, k, r)
        std[name] = s
    # every element of the last photo: the bundle's std are smaller, by far (about a
    # quarter or less of the strip's; benchmarks/bundle_strip.py)
    for k, b, s in zip(ELEMENTS, std["bundle"], std["strip"]):
        assert b < 0.6 * s, (k, b, s)
