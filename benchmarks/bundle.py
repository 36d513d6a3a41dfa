"""How the bundle's time and memory grow with the block, against pycolmap's bundle
adjustment of the same block in the same run (issue 23).

    pip install pycolmap      # 4.2.1 here; a benchmark-only dependency
    OPENBLAS_NUM_THREADS=1 python benchmarks/bundle.py [STRIPS,PHOTOS ...]

Default blocks 2,50 5,40 10,100 (100, 200 and 1000 photos of roorient.bundle.simulate:
c = 152 mm, 1:10 000, 60 % / 30 %, relief, ground points every SPACING = 250 m: the
10 x 100 block has about 24 000 points and 67 000 image points, near the issue's 16 000
and 50 000 (at 300 m the automatic approximations find too few shared points between
neighbours), perimeter control held fixed, 5 µm noise).
For each block the files are written (obs.csv with the image points, control.csv) and
the command

    roorient bundle obs.csv --control control.csv --sigma-image 0.005 --sigma0 1
        --format json -o out.json

runs as a subprocess: reading, the automatic approximations, the adjustment with every
statistic (r, w, MDB of every image coordinate in the record) and writing the record.
Its wall time and its peak memory (the child's maximum resident set, os.wait4) are
printed, then pycolmap's bundle adjustment of the same block (``bundle_colmap``: the
same conversion, the control points constant, started from roorient's solution
perturbed by 1 mrad and 1 m) and the ratio of the two times, and pycolmap's agreement
with roorient's solution.  Last, the exponents of time ~ K^a and memory ~ K^b fitted
over the blocks (least squares in logs).  One BLAS thread: on a shared machine
OpenBLAS's threads make the small solves many times slower.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from bundle_colmap import colmap_solve

from roorient.bundle.block import build_block
from roorient.bundle.simulate import simulate_block

SIGMA = 0.005  # mm
SPACING = 250.0  # m between the ground points


def write_block(folder: Path, strips: int, photos: int):  # noqa: ANN201
    """obs.csv and control.csv of the simulated block (5 µm noise, seed 1)."""
    sb = simulate_block(strips, photos, spacing=SPACING)
    rng = np.random.default_rng(1)
    obs = replace(sb.obs, x=sb.obs.x + rng.normal(0, SIGMA, len(sb.obs.x)),
                  y=sb.obs.y + rng.normal(0, SIGMA, len(sb.obs.y)))
    with open(folder / "obs.csv", "w", encoding="utf-8") as f:
        f.write(f"# focal: {sb.c!r}\n# unit: mm\nphoto,point,x,y\n")
        f.writelines(f"{ph},{pt},{x!r},{y!r}\n"
                     for ph, pt, x, y in zip(obs.photos, obs.points, obs.x.tolist(),
                                             obs.y.tolist()))
    c = sb.control
    with open(folder / "control.csv", "w", encoding="utf-8") as f:
        f.write("point,X,Y,Z,role\n")
        f.writelines(f"{pt},{x!r},{y!r},{z!r},{role}\n"
                     for pt, (x, y, z), role in zip(c.points, c.xyz.tolist(), c.roles))
    return sb, obs


def run_command(folder: Path) -> tuple[float, float]:
    """Wall time (s) and peak resident memory (MB) of ``roorient bundle``."""
    cmd = [sys.executable, "-m", "roorient", "bundle", str(folder / "obs.csv"), "--control",
           str(folder / "control.csv"), "--sigma-image", str(SIGMA), "--sigma0", "1",
           "--format", "json", "-o", str(folder / "out.json")]
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    dt = time.perf_counter() - t
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"roorient bundle exited {proc.returncode}")
    return dt, usage.ru_maxrss / 1024.0  # kB on Linux


def one(strips: int, photos: int) -> tuple[int, float, float, float]:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        sb, obs = write_block(folder, strips, photos)
        dt, mb = run_command(folder)
        rec = json.loads((folder / "out.json").read_text(encoding="utf-8"))
    b = build_block(obs, sb.c, sb.control, sigma_image=SIGMA)
    ph = {r["photo"]: r for r in rec["photos"]}
    pt = {r["point"]: r for r in rec["points"]}
    cen = np.array([[ph[p][a] for a in "XYZ"] for p in b.photos])
    ang = np.array([[ph[p][a] for a in ("omega", "phi", "kappa")] for p in b.photos])
    xyz = np.array([[pt[p][a] for a in "XYZ"] for p in b.points])
    r = np.random.default_rng(2)
    fixed = b.fixed.all(axis=1)
    xyz0 = xyz + r.normal(0, 1.0, xyz.shape)
    xyz0[fixed] = b.known[fixed]
    c_cen, c_ang, c_pts, t_colmap = colmap_solve(
        b, sb.c, ang + r.normal(0, 1e-3, ang.shape), cen + r.normal(0, 1.0, cen.shape), xyz0)
    st = rec["statistics"]
    print(f"{strips:3d} x {photos:3d} = {len(b.photos):5d} photos, {len(b.points):6d} points, "
          f"{st['n_image'] // 2:6d} image points: roorient bundle {dt:6.2f} s, peak "
          f"{mb:6.1f} MB ({st['iterations']} iterations, m0 {st['m0']:.3f}); pycolmap "
          f"{t_colmap:5.2f} s: ratio {dt / t_colmap:5.1f}; max |dC| "
          f"{np.abs(c_cen - cen).max():.1e} m, |dP| {np.abs(c_pts - xyz).max():.1e} m",
          flush=True)
    return len(b.photos), dt, mb, t_colmap


def main(args: list[str]) -> int:
    blocks = [tuple(int(v) for v in a.split(",")) for a in args] or [(2, 50), (5, 40),
                                                                      (10, 100)]
    rows = [one(s, p) for s, p in blocks]
    if len(rows) > 1:
        k = np.log([r[0] for r in rows])
        for name, col in (("time", 1), ("peak memory", 2), ("pycolmap's time", 3)):
            a = np.polyfit(k, np.log([r[col] for r in rows]), 1)[0]
            print(f"{name} grows like K^{a:.2f} from {rows[0][0]} to {rows[-1][0]} photos")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
