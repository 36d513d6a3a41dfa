"""Start-up cost of one `roorient adjust` call against `python -c "import numpy"`.

    python benchmarks/startup.py [--runs 15]

Runs the two commands alternately (A B A B ...), so drift of the machine hits
both alike, and prints the median wall time of each and the median of the
pairwise ratios, and the same for their CPU time (user + sys of each process,
``os.wait4``: steadier than wall time on a loaded machine).  Target (issue 27):
ratio <= 1.35 for a 20-point file with JSON output, regular install.

It runs ``python -m roorient`` from the current directory: run it from elsewhere
(``cd /tmp && python /path/to/benchmarks/startup.py``) with a regular install
(``pip install .``) to measure the installed package rather than the checkout.

The package is byte-compiled first (``compileall``), as ``pip install .`` does;
without that, a checkout run with PYTHONDONTWRITEBYTECODE=1 recompiles every
roorient module on every call, while numpy's bytecode is always there.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def wall(cmd: list[str]) -> tuple[float, float]:
    """(wall seconds, CPU seconds) of one run of ``cmd`` as its own process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed")
    return time.perf_counter() - t0, usage.ru_utime + usage.ru_stime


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
    ta, tb, ratios, ca, cb, cpu = [], [], [], [], [], []
    for _ in range(args.runs):
        (x, cx), (y, cy) = wall(a), wall(b)
        ta.append(x)
        tb.append(y)
        ratios.append(x / y)
        ca.append(cx)
        cb.append(cy)
        cpu.append(cx / cy)
    med = statistics.median
    print(f"roorient adjust model20.csv --format json: median {med(ta):.3f} s "
          f"(CPU {med(ca):.3f} s)")
    print(f"python -c 'import numpy':                   median {med(tb):.3f} s "
          f"(CPU {med(cb):.3f} s)")
    print(f"ratio (median of {args.runs} pairs): wall {med(ratios):.2f}, CPU {med(cpu):.2f}  "
          "(target <= 1.35)")


if __name__ == "__main__":
    main()
