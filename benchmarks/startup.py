"""Start-up cost of one `roorient adjust` call against `python -c "import numpy"`.

    python benchmarks/startup.py [--runs 15]

Runs the two commands alternately (A B A B ...), so drift of the machine hits
both alike, and prints the median wall time of each and the median of the
pairwise ratios.  Target (issue 2): ratio <= 1.5 for a 20-point file with JSON
output.

The package is byte-compiled first (``compileall``), as ``pip install .`` does;
without that, a checkout run with PYTHONDONTWRITEBYTECODE=1 recompiles every
roorient module on every call, while numpy's bytecode is always there.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=15)
    args = ap.parse_args()
    a = [sys.executable, "-m", "roorient", "adjust", str(ROOT / "samples" / "model20.csv"),
         "--format", "json"]
    b = [sys.executable, "-c", "import numpy"]
    import compileall

    compileall.compile_dir(str(ROOT / "roorient"), quiet=1)
    wall(a), wall(b)  # warm the file cache
    ta, tb, ratios = [], [], []
    for _ in range(args.runs):
        x, y = wall(a), wall(b)
        ta.append(x)
        tb.append(y)
        ratios.append(x / y)
    print(f"roorient adjust model20.csv --format json: median {statistics.median(ta):.3f} s")
    print(f"python -c 'import numpy':                   median {statistics.median(tb):.3f} s")
    print(f"ratio (median of {args.runs} pairs): {statistics.median(ratios):.2f}  (target <= 1.5)")


if __name__ == "__main__":
    main()
