"""Batch speed and memory of `roorient adjust` (issue 5), with the baselines, as ratios.

    python benchmarks/batch.py [--models 50000] [--points 20] [--runs 3] [--big]
                               [--big-full] [--workdir DIR]

Generates a strip CSV of MODELS models of POINTS points (columns model, point,
x, y, z, py; a '# base:' and a '# unit:' line), then times, in the same run:

* numpy.loadtxt parsing the file's four numeric columns (in this process);
* roorient lean:  `roorient adjust FILE --format jsonl --no-residuals -o OUT`;
* roorient full:  `roorient adjust FILE --format jsonl -o OUT` (residuals, matrices;
  the MDB effects on the elements only with --effects, not timed here);
* the straightforward script (benchmarks/naive_adjust.py: csv module,
  numpy.linalg.lstsq per model, json.dumps per record, same fields);

each the median of RUNS wall times (time.perf_counter around subprocess.run;
the commands run in turn, A B C A B C ..., so drift hits all alike), and
prints each figure and the ratios against the targets:

    lean / loadtxt <= 4,   naive / lean >= 8,   full / lean <= 3.

Peak resident memory of the lean run comes from /usr/bin/time -v ("Maximum
resident set size") when it exists, else from resource.getrusage of the
child.  With --big it also generates a file of 10x the observations and
reports its peak memory (target < 150 MB, issue 15); --big-full adds the full records.
Also checks that the lean records have the naive script's fields and agree
with its numbers (to about 1e-9 relative), so the baseline is honest.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROORIENT = [sys.executable, "-m", "roorient"]


def generate(path: Path, models: int, points: int, seed: int = 1) -> int:
    """A strip of synthetic models with known elements and 3 um noise; returns bytes."""
    rng = np.random.default_rng(seed)
    b = 90.0
    with open(path, "w", encoding="ascii") as f:
        f.write("# base: 90.0\n# unit: mm\nmodel,point,x,y,z,py\n")
        step = 5000
        for start in range(0, models, step):
            m = min(step, models - start)
            x = rng.uniform(-5, b + 5, (m, points))
            y = rng.uniform(-85, 85, (m, points))
            z = 150 + rng.normal(0, 5, (m, points))
            el = rng.normal(0, [0.05, 0.05, 1e-3, 1e-3, 1e-3], (m, 5))
            xd = x.mean(1, keepdims=True)
            zd = (z + y * y / z).mean(1, keepdims=True)
            py = (el[:, :1] - y / z * el[:, 1:2] + (x - xd) * el[:, 2:3]
                  + y * (x - xd) / z * el[:, 3:4] + ((z - zd) + y * y / z) * el[:, 4:5])
            py += rng.normal(0, 0.003, py.shape)
            rows = []
            for i in range(m):
                mid = f"M{start + i:07d}"
                for j in range(points):
                    rows.append(f"{mid},P{j + 1:02d},{x[i, j]:.4f},{y[i, j]:.4f},"
                                f"{z[i, j]:.4f},{py[i, j]:.5f}\n")
            f.write("".join(rows))
    return path.stat().st_size


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def loadtxt_time(path: Path) -> float:
    t0 = time.perf_counter()
    a = np.loadtxt(path, delimiter=",", skiprows=3, usecols=(2, 3, 4, 5))
    dt = time.perf_counter() - t0
    assert a.shape[1] == 4
    return dt


def peak_rss_mb(cmd: list[str]) -> float:
    """Peak resident set size of a command, in MB."""
    gnu_time = shutil.which("time") or ("/usr/bin/time" if os.path.exists("/usr/bin/time")
                                        else None)
    if gnu_time:
        r = subprocess.run([gnu_time, "-v", *cmd], check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
        for line in r.stderr.splitlines():
            if "Maximum resident set size" in line:
                return int(line.split(":")[1]) / 1024
    # fallback: a fresh child measured alone
    code = ("import resource,subprocess,sys;subprocess.run(sys.argv[1:],check=True,"
            "stdout=subprocess.DEVNULL);"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    r = subprocess.run([sys.executable, "-c", code, *cmd], check=True, capture_output=True,
                       text=True)
    return int(r.stdout.strip()) / 1024


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{os.cpu_count()} CPUs (nproc {len(os.sched_getaffinity(0))}), {cpu}; "
            f"Python {platform.python_version()}, numpy {np.__version__}; "
            f"{platform.system()} {platform.release()}")


def agree(lean: Path, naive: Path, limit: int = 2000) -> float:
    """Largest relative difference of the elements between roorient and the naive script."""
    worst = 0.0
    with open(lean) as a, open(naive) as b:
        for k, (la, lb) in enumerate(zip(a, b)):
            if k >= limit:
                break
            ra, rb = json.loads(la), json.loads(lb)
            assert ra["model"] == rb["model"] and list(ra) == list(rb), "fields differ"
            for key in ("elements", "base_elements"):
                for name, e in ra[key].items():
                    for q in ("value", "std"):
                        u, v = e[q], rb[key][name][q]
                        worst = max(worst, abs(u - v) / max(abs(u), abs(v), 1e-12))
            worst = max(worst, abs(ra["m0"] - rb["m0"]) / ra["m0"])
            sa, sb = ra["statistics"], rb["statistics"]
            assert (sa["largest"], sa["outliers"], sa["locatable"]) == \
                (sb["largest"], sb["outliers"], sb["locatable"]), "statistics differ"
            assert ra["verdict"]["status"] == rb["verdict"]["status"], "verdicts differ"
            for name, c in ra["corrections"].items():
                worst = max(worst, abs(c - rb["corrections"][name])
                            / max(abs(c), 1e-12))
            worst = max(worst, abs(sa["largest_value"] - sb["largest_value"])
                        / abs(sa["largest_value"]))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", type=int, default=50_000)
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--big", action="store_true", help="also the 10x file's peak memory")
    ap.add_argument("--big-full", action="store_true",
                    help="with --big: also the full records' peak memory (slow)")
    ap.add_argument("--workdir", default=None)
    args = ap.parse_args()
    work = Path(args.workdir or tempfile.mkdtemp(prefix="roorient-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    data = work / "strip.csv"
    n_obs = args.models * args.points
    size = generate(data, args.models, args.points)
    print(f"machine: {machine()}")
    print(f"data: {data} ({n_obs:,} observations in {args.models:,} models of {args.points} "
          f"points, {size / 1e6:.1f} MB)")
    lean_out, full_out, naive_out = work / "lean.jsonl", work / "full.jsonl", work / "naive.jsonl"
    lean_cmd = [*ROORIENT, "adjust", str(data), "--format", "jsonl", "--no-residuals",
                "-o", str(lean_out)]
    full_cmd = [*ROORIENT, "adjust", str(data), "--format", "jsonl", "-o", str(full_out)]
    naive_cmd = [sys.executable, str(HERE / "naive_adjust.py"), str(data), str(naive_out)]
    times: dict[str, list[float]] = {"loadtxt": [], "lean": [], "full": [], "naive": []}
    for _ in range(args.runs):
        times["loadtxt"].append(loadtxt_time(data))
        times["lean"].append(wall(lean_cmd))
        times["full"].append(wall(full_cmd))
        times["naive"].append(wall(naive_cmd))
    med = {k: statistics.median(v) for k, v in times.items()}
    for k, v in times.items():
        print(f"{k:8s} median {med[k]:7.3f} s   runs: " + ", ".join(f"{t:.3f}" for t in v))
    diff = agree(lean_out, naive_out)
    print(f"lean records vs naive script: largest relative difference {diff:.1e}")
    print(f"ratio lean / loadtxt  = {med['lean'] / med['loadtxt']:5.2f}   (target <= 4)")
    print(f"ratio naive / lean    = {med['naive'] / med['lean']:5.2f}   (target >= 8)")
    print(f"ratio full / lean     = {med['full'] / med['lean']:5.2f}   (target <= 3)")
    print(f"peak RSS lean, {n_obs:,} observations: {peak_rss_mb(lean_cmd):6.1f} MB")
    if args.big:
        big = work / "strip10x.csv"
        generate(big, args.models * 10, args.points, seed=2)
        big_cmd = [*ROORIENT, "adjust", str(big), "--format", "jsonl", "--no-residuals",
                   "-o", str(work / "big.jsonl")]
        print(f"peak RSS lean, {10 * n_obs:,} observations: {peak_rss_mb(big_cmd):6.1f} MB "
              "(target < 150)")
        if args.big_full:
            big_full = [*ROORIENT, "adjust", str(big), "--format", "jsonl",
                        "-o", str(work / "big_full.jsonl")]
            print(f"peak RSS full, {10 * n_obs:,} observations: "
                  f"{peak_rss_mb(big_full):6.1f} MB")
        for p in (big, work / "big.jsonl", work / "big_full.jsonl"):
            p.unlink(missing_ok=True)


if __name__ == "__main__":
    main()
