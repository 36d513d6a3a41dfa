"""The Monte Carlo of the bundle (issue 23): the spread of RUNS noisy blocks over the std
the adjustment reports, for a photo at the block's centre and at its corner (X, Y, Z,
omega, phi, kappa), a tie point near each, and the check points.  Should be 0.9 .. 1.1.

    python benchmarks/bundle_montecarlo.py [RUNS=100] [STRIPS=3] [PHOTOS=8]

The block of the issue: c = 152 mm, 1:10 000, 60 % / 30 % overlap, relief, perimeter
control held fixed, 5 µm image noise, sigma0 = 1 a priori; every run starts from the
automatic approximations.  Not a test (seconds per run); tests/test_bundle.py runs 30 of
a smaller block.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from roorient.bundle import run_bundle
from roorient.bundle.simulate import simulate_block

NOISE = 0.005  # mm


def main(runs: int = 100, strips: int = 3, photos: int = 8) -> int:
    sb = simulate_block(strips, photos)
    rng = np.random.default_rng(20261218)
    truth_pt = dict(zip(sb.points, sb.xyz))
    centre_photo = (strips // 2) * photos + photos // 2
    corner_photo = 0
    e_ph, e_pt, std_ph, std_pt = [], [], None, None
    pick: list[int] = []
    t0 = time.perf_counter()
    for _ in range(runs):
        obs = replace(sb.obs, x=sb.obs.x + rng.normal(0, NOISE, len(sb.obs.x)),
                      y=sb.obs.y + rng.normal(0, NOISE, len(sb.obs.y)))
        res = run_bundle(obs, sb.c, control=sb.control, sigma_image=NOISE, sigma0=1.0)
        sol = res.solution
        b = sol.block
        assert sol.converged
        if not pick:
            tie = [k for k, r in enumerate(b.roles) if r == "tie"]
            xy = sol.xyz[tie, :2]
            mid = np.array([sb.centres[:, 0].mean(), sb.centres[:, 1].mean()])
            near_mid = tie[int(np.argmin(np.linalg.norm(xy - mid, axis=1)))]
            near_corner = tie[int(np.argmin(np.linalg.norm(xy - sb.centres[0, :2], axis=1)))]
            check = [k for k, r in enumerate(b.roles) if r == "check"]
            pick = [near_mid, near_corner, *check]
        e_ph.append(np.column_stack([sol.centres - sb.centres, sol.angles - sb.angles]))
        e_pt.append(sol.xyz[pick] - np.array([truth_pt[b.points[k]] for k in pick]))
        std_ph, std_pt = sol.photo_std(), sol.point_std()[pick]
    dt = time.perf_counter() - t0
    assert std_ph is not None and std_pt is not None
    sp_ph = np.std(np.array(e_ph), axis=0)
    sp_pt = np.std(np.array(e_pt), axis=0)
    se = 1.0 / np.sqrt(2 * runs)
    print(f"{runs} runs of {strips} x {photos} photos, {len(sb.points)} points, "
          f"{dt / runs:.2f} s a run; spread / reported std (one MC standard error "
          f"{se:.3f}):")
    names = ("X", "Y", "Z", "omega", "phi", "kappa")
    for label, j in (("centre photo " + sb.photos[centre_photo], centre_photo),
                     ("corner photo " + sb.photos[corner_photo], corner_photo)):
        print(f"  {label:22s}" + "  ".join(f"{n} {sp_ph[j, i] / std_ph[j, i]:.3f}"
                                            for i, n in enumerate(names)))
    all_ratio = sp_ph / std_ph
    print(f"  every photo, every element: mean {all_ratio.mean():.3f}, "
          f"min {all_ratio.min():.3f}, max {all_ratio.max():.3f}")
    labels = ["tie point at the centre", "tie point at the corner"] + [
        "check point"] * (len(pick) - 2)
    for lab, k, r in zip(labels, pick, sp_pt / std_pt):
        print(f"  {lab} {sb.points[k] if k < len(sb.points) else k}: "
              + "  ".join(f"{n} {v:.3f}" for n, v in zip("XYZ", r)))
    return 0


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:])))
