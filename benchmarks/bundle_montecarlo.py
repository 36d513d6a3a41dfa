"""The Monte Carlo of the bundle (issue 23): the spread of RUNS noisy blocks over the std
the adjustment reports, for a photo at the block's centre and at its corner (X, Y, Z,
omega, phi, kappa), a tie point near each, and the check points.  Should be 0.9 .. 1.1.

    python benchmarks/bundle_montecarlo.py [RUNS=100] [STRIPS=3] [PHOTOS=8]

The block of the issue: c = 152 mm, 1:10 000, 60 % / 30 % overlap, relief, perimeter
control held fixed, 5 µm image noise, sigma0 = 1 a priori; every run starts from the
automatic approximations.  Not a test (about a second per run); tests/test_bundle.py runs
30 of a smaller block.

Besides each quantity's ratio (one Monte Carlo standard error of a std ratio is
1 / sqrt(2 (RUNS - 1)): 7 % at 100 runs) it prints how far the ratios spread: the rms
of (ratio - 1) / SE over every photo's six elements is about 1 when the ratios differ
from 1 by Monte Carlo noise alone, and the pooled ratio of a kind (the rms of the errors
over the rms of the std, over every photo of the block for one element, or over the
tie points and the check points for one coordinate) has a smaller standard error.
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
    e_ph, e_pt, v_ph, v_pt, e_all, v_all = [], [], [], [], [], []
    pick: list[int] = []
    free = None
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
            free = [k for k, r in enumerate(b.roles) if r in ("tie", "check")]
        e_ph.append(np.column_stack([sol.centres - sb.centres, sol.angles - sb.angles]))
        e_pt.append(sol.xyz[pick] - np.array([truth_pt[b.points[k]] for k in pick]))
        e_all.append(sol.xyz[free] - np.array([truth_pt[b.points[k]] for k in free]))
        v_ph.append(sol.photo_std() ** 2)
        v_pt.append(sol.point_std()[pick] ** 2)
        v_all.append(sol.point_std()[free] ** 2)
    dt = time.perf_counter() - t0
    std_ph = np.sqrt(np.mean(v_ph, axis=0))  # the reported std (rms over the runs)
    std_pt = np.sqrt(np.mean(v_pt, axis=0))
    sp_ph = np.std(np.array(e_ph), axis=0, ddof=1)
    sp_pt = np.std(np.array(e_pt), axis=0, ddof=1)
    se = 1.0 / np.sqrt(2 * (runs - 1))
    print(f"{runs} runs of {strips} x {photos} photos, {len(sb.points)} points, "
          f"{dt / runs:.2f} s a run; spread / reported std (one MC standard error "
          f"{se:.3f}):")
    names = ("X", "Y", "Z", "omega", "phi", "kappa")
    for label, j in (("centre photo " + sb.photos[centre_photo], centre_photo),
                     ("corner photo " + sb.photos[corner_photo], corner_photo)):
        print(f"  {label:22s}" + "  ".join(f"{n} {sp_ph[j, i] / std_ph[j, i]:.3f}"
                                            for i, n in enumerate(names)))
    labels = ["tie point at the centre", "tie point at the corner"] + [
        "check point"] * (len(pick) - 2)
    for lab, k, r in zip(labels, pick, sp_pt / std_pt):
        print(f"  {lab} {sb.points[k]}: " + "  ".join(f"{n} {v:.3f}" for n, v in zip("XYZ", r)))
    chosen = np.concatenate([(sp_ph / std_ph)[[centre_photo, corner_photo]].ravel(),
                             (sp_pt / std_pt).ravel()])
    print(f"  the issue's {len(chosen)} quantities: min {chosen.min():.3f}, max "
          f"{chosen.max():.3f}; rms of (ratio - 1) / SE {_z(chosen, se):.2f} (1: noise)")
    all_ratio = sp_ph / std_ph
    print(f"  every photo, every element ({all_ratio.size}): mean {all_ratio.mean():.3f}, "
          f"min {all_ratio.min():.3f}, max {all_ratio.max():.3f}; rms of (ratio - 1) / SE "
          f"{_z(all_ratio.ravel(), se):.2f}; outside 3 SE: "
          f"{int(np.sum(np.abs(all_ratio - 1) > 3 * se))}")
    # pooled: the rms error over the rms reported std, over every photo for one element
    eph = np.array(e_ph)
    pooled_ph = np.sqrt(np.mean(eph ** 2, axis=(0, 1)) / np.mean(np.array(v_ph), axis=(0, 1)))
    print("  pooled over the photos: " + "  ".join(
        f"{n} {v:.3f}" for n, v in zip(names, pooled_ph)))
    ept, vpt = np.array(e_all), np.array(v_all)
    roles = np.array([sol.block.roles[k] for k in free])
    for role in ("tie", "check"):
        m = roles == role
        pooled = np.sqrt(np.mean(ept[:, m] ** 2, axis=(0, 1)) / np.mean(vpt[:, m], axis=(0, 1)))
        print(f"  pooled over the {int(m.sum())} {role} points: " + "  ".join(
            f"{n} {v:.3f}" for n, v in zip("XYZ", pooled)))
    return 0


def _z(ratio: np.ndarray, se: float) -> float:
    return float(np.sqrt(np.mean(((ratio - 1) / se) ** 2)))


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:])))
