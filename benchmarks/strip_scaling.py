"""How `roorient strip` and `roorient design --strip` grow with the length of the strip.

    python benchmarks/strip_scaling.py [--photos 6,20,50,100,200] [--criterion parallax]
                                       [--coplanarity 20,100] [--design 20,200]
                                       [--control 20,50,100,200]

Writes simulated strips (``roorient.strip.simulate.simulate_strip``: 152 mm, 1:10000,
60 % overlap, about 15 points per model, image noise 0.005 mm) to a temporary folder,
runs each command once as its own process, and prints its CPU time (user + sys) and
peak memory (maximum resident set) from the operating system's accounting of that
process (``os.wait4``), the log-log slope of CPU time against photos, and the ratios
of issue 27 (from this one run):

* strip 100 photos / 20 photos CPU <= 6 (parallax; the same for coplanarity)
* strip 100 photos peak memory <= 150 MB
* strip 200 photos / 20 photos CPU <= 12
* design --strip 200 peak memory <= 200 MB

``--control`` adds `roorient strip FILE --control CTRL --sigma0 1` at those lengths:
every 7th point of the strip is a ground point (two control for each check point,
0.02 m noise), so the control grows with the strip; CPU, peak memory and the slope.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from roorient.strip.simulate import simulate_strip


def write_strip(path: Path, photos: int, control: Path | None = None) -> None:
    obs, truth = simulate_strip(photos, seed=photos, noise=0.005)
    lines = ["# focal: 152.0", "# unit: mm", "photo,point,x,y,sigma"]
    lines += [f"{ph},{pt},{x:.4f},{y:.4f},0.005"
              for ph, pt, x, y in zip(obs.photos, obs.points, obs.x, obs.y)]
    path.write_text("\n".join(lines) + "\n")
    if control is not None:
        rng = np.random.default_rng(photos)
        rows = ["# unit: m", "point,X,Y,Z,sx,sy,sz,role"]
        for n, i in enumerate(range(0, len(truth.points), 7)):
            x, y, z = (truth.xyz[i] + rng.normal(0, 0.02, 3)).tolist()
            rows.append(f"{truth.points[i]},{x!r},{y!r},{z!r},0.02,0.02,0.02,"
                        f"{'control' if n % 3 else 'check'}")
        control.write_text("\n".join(rows) + "\n")


def measure(cmd: list[str]) -> tuple[float, float]:
    """(CPU seconds, peak MB) of one run of ``cmd`` as its own process."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read().decode() if proc.stderr else ""
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {err.strip()}")
    return usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def slope(xs: list[int], ys: list[float]) -> float:
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def strip_rows(folder: Path, photos: list[int], criterion: str) -> dict[int, tuple[float, float]]:
    rows = {}
    for k in photos:
        f = folder / f"strip{k}.csv"
        if not f.exists():
            write_strip(f, k)
        rows[k] = measure([sys.executable, "-m", "roorient", "strip", str(f), "--bx", "90",
                           "--criterion", criterion, "--format", "json",
                           "-o", str(folder / f"out{k}.json")])
        print(f"strip {criterion:12s} {k:4d} photos: CPU {rows[k][0]:7.2f} s, "
              f"peak {rows[k][1]:6.1f} MB", flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--photos", default="6,20,50,100,200")
    ap.add_argument("--coplanarity", default="20,100")
    ap.add_argument("--design", default="20,200")
    ap.add_argument("--control", default="")
    args = ap.parse_args()
    photos = [int(v) for v in args.photos.split(",") if v]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rows = strip_rows(folder, photos, "parallax")
        cop = strip_rows(folder, [int(v) for v in args.coplanarity.split(",") if v],
                         "coplanarity")
        design = {}
        for k in [int(v) for v in args.design.split(",") if v]:
            design[k] = measure([sys.executable, "-m", "roorient", "design", "--strip", str(k),
                                 "--layout", "20", "--sigma0", "0.005", "--unit", "mm",
                                 "--format", "json"])
            print(f"design --strip {k:4d}: CPU {design[k][0]:7.2f} s, "
                  f"peak {design[k][1]:6.1f} MB", flush=True)
        ctrl = {}
        for k in [int(v) for v in args.control.split(",") if v]:
            f, c = folder / f"ctrl-strip{k}.csv", folder / f"ctrl{k}.csv"
            write_strip(f, k, c)
            ctrl[k] = measure([sys.executable, "-m", "roorient", "strip", str(f), "--bx", "90",
                               "--control", str(c), "--sigma0", "1", "--format", "json",
                               "-o", str(folder / f"ctrl-out{k}.json")])
            print(f"strip --control {k:4d} photos: CPU {ctrl[k][0]:7.2f} s, "
                  f"peak {ctrl[k][1]:6.1f} MB", flush=True)
    print()
    print("| photos | CPU s | peak MB |")
    print("|---|---|---|")
    for k, (cpu, mb) in rows.items():
        print(f"| {k} | {cpu:.2f} | {mb:.1f} |")
    big = [k for k in rows if k >= 20]
    if len(big) >= 2:
        print(f"fitted exponent of CPU time, {big[0]} to {big[-1]} photos: "
              f"{slope(big, [rows[k][0] for k in big]):.2f}")
    if 20 in rows and 100 in rows:
        print(f"strip 100 / 20 CPU (parallax): {rows[100][0] / rows[20][0]:.2f}  (target <= 6)")
        print(f"strip 100 peak memory: {rows[100][1]:.1f} MB  (target <= 150)")
    if 20 in rows and 200 in rows:
        print(f"strip 200 / 20 CPU: {rows[200][0] / rows[20][0]:.2f}  (target <= 12)")
    if 20 in cop and 100 in cop:
        print(f"strip 100 / 20 CPU (coplanarity): {cop[100][0] / cop[20][0]:.2f}  "
              "(target <= 6)")
    if len(ctrl) >= 2:
        ks = sorted(ctrl)
        print(f"strip --control: fitted exponent of CPU time, {ks[0]} to {ks[-1]} photos: "
              f"{slope(ks, [ctrl[k][0] for k in ks]):.2f}")
    if 200 in design:
        print(f"design --strip 200 peak memory: {design[200][1]:.1f} MB  (target <= 200)")


if __name__ == "__main__":
    main()
