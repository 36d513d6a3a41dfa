"""`roorient interior` of many photos against one photo (issue 27), in one run.

    python benchmarks/interior_scaling.py [PHOTOS=1000] [REPEATS=3]

Writes a marks file of PHOTOS simulated scans (the synthetic camera of
``roorient.interior.synthetic``, 0.5 px noise; every photo its own scan affine; one in
three photos measures only the four corner marks, so two stacks of fiducials meet) and
one of its first photo, runs ``roorient interior FILE --camera camera.yaml --format json
-o out.json`` on each (a fresh process, so start-up counts as a user sees it) and prints
the CPU time of the child processes, the best of REPEATS, and the ratio.  Target: the
ratio PHOTOS / 1 photo <= 2 (it was 5.7 before the photos were stacked).  Run with
OPENBLAS_NUM_THREADS=1.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from roorient.interior.synthetic import FIDUCIALS, scan_affine, to_pixels

CAMERA = Path(__file__).resolve().parent.parent / "samples" / "raw" / "camera.yaml"


def marks_csv(photos: int, seed: int = 7, noise_px: float = 0.5) -> str:
    """The text of a marks file of ``photos`` simulated scans."""
    rng = np.random.default_rng(seed)
    ids = list(FIDUCIALS)
    fid = np.array([FIDUCIALS[f] for f in ids])
    lines = ["photo,fiducial,x,y"]
    for i in range(photos):
        aff = scan_affine(0.021 * (1 + rng.uniform(-0.01, 0.01)), rng.uniform(-0.01, 0.01),
                          rng.uniform(-5e-4, 5e-4), 11000.0)
        u, v = to_pixels(aff, fid[:, 0], fid[:, 1])
        u = u + rng.normal(0, noise_px, len(ids))
        v = v + rng.normal(0, noise_px, len(ids))
        use = range(4, 8) if i % 3 == 2 else range(8)
        lines += [f"P{i + 1:04d},{ids[j]},{float(u[j])!r},{float(v[j])!r}" for j in use]
    return "\n".join(lines) + "\n"


def _cpu(args: list[str]) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(args, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(photos: int = 1000, repeats: int = 3) -> int:
    exe = str(Path(sys.executable).with_name("roorient"))
    with tempfile.TemporaryDirectory() as tmp:
        many, one = Path(tmp, "many.csv"), Path(tmp, "one.csv")
        text = marks_csv(photos)
        many.write_text(text)
        one.write_text("\n".join(text.splitlines()[:9]) + "\n")
        times = {}
        for name, path in (("1 photo", one), (f"{photos} photos", many)):
            cmd = [exe, "interior", str(path), "--camera", str(CAMERA), "--format", "json",
                   "-o", str(Path(tmp, "out.json"))]
            times[name] = min(_cpu(cmd) for _ in range(repeats))
            print(f"{name:>12}: {times[name]:.3f} s CPU (best of {repeats})")
    ratio = times[f"{photos} photos"] / times["1 photo"]
    print(f"ratio {photos} photos / 1 photo: {ratio:.2f} (target <= 2)")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    sys.exit(main(*(int(a) for a in sys.argv[1:])))
