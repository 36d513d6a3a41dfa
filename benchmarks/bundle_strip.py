"""The bundle against the strip (issue 23, "Beats the strip"): one strip of 8 photos with
the same control, ``roorient bundle`` and ``roorient strip --control`` on the same files,
RUNS times with fresh noise: the last photo's reported std of both, and each one's
spread over its reported std (should be 1 within the Monte Carlo's reach: one standard
error of a std ratio is 1 / sqrt(2 (RUNS - 1))).

    OPENBLAS_NUM_THREADS=1 python benchmarks/bundle_strip.py [RUNS=100]

The strip: ``roorient.bundle.simulate.simulate_block(1, 8)`` (c = 152 mm, 1:10 000, 60 %
forward overlap, 60 m relief), 5 µm image noise, its perimeter control with
sx = sy = sz = 0.02 m and that much noise in every run, its 4 check points; both
commands with ``--sigma-image 0.005 --sigma0 1``, the strip with its default criterion
(parallax) and first base.  tests/test_bundle_strip.py runs a shorter version.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from roorient.bundle.simulate import SimBlock, simulate_block
from roorient.cli.main import main as cli

NOISE = 0.005  # mm
S_CONTROL = 0.02  # m
ELEMENTS = ("X", "Y", "Z", "omega", "phi", "kappa")


def write_files(sb: SimBlock, rng: np.random.Generator, folder: Path) -> tuple[Path, Path]:
    """obs.csv (long form, 5 µm noise) and control.csv (sx, sy, sz 0.02 m and that much
    noise on the control; check points exact)."""
    o = sb.obs
    x = o.x + rng.normal(0.0, NOISE, len(o.x))
    y = o.y + rng.normal(0.0, NOISE, len(o.y))
    obs = folder / "obs.csv"
    obs.write_text("# focal: 152\n# unit: mm\nphoto,point,x,y\n" + "".join(
        f"{ph},{pt},{float(a)!r},{float(b)!r}\n"
        for ph, pt, a, b in zip(o.photos, o.points, x, y)), encoding="utf-8")
    ctrl = folder / "control.csv"
    rows = []
    for p, xyz, role in zip(sb.control.points, sb.control.xyz, sb.control.roles):
        xyz = xyz + (rng.normal(0.0, S_CONTROL, 3) if role == "control" else 0.0)
        rows.append(f"{p},{float(xyz[0])!r},{float(xyz[1])!r},{float(xyz[2])!r},"
                    f"{S_CONTROL},{S_CONTROL},{S_CONTROL},{role}\n")
    ctrl.write_text("point,X,Y,Z,sx,sy,sz,role\n" + "".join(rows), encoding="utf-8")
    return obs, ctrl


def run_both(obs: Path, ctrl: Path, folder: Path) -> tuple[dict, dict]:
    """The last photo of ``bundle`` and of ``strip --control`` (its object-space photos,
    the ``absolute`` part of the strip record), from the same files."""
    common = ["--control", str(ctrl), "--sigma-image", str(NOISE), "--sigma0", "1",
              "--format", "json"]
    last = []
    for cmd in ("bundle", "strip"):
        out = folder / f"{cmd}.json"
        try:
            cli([cmd, str(obs), *common, "-o", str(out)])
        except SystemExit as exc:
            if exc.code != 0:
                raise RuntimeError(f"{cmd} exited {exc.code}") from None
        rec = json.loads(out.read_text(encoding="utf-8"))
        photos = rec["photos"] if cmd == "bundle" else rec["absolute"]["photos"]
        last.append(photos[-1])
    return last[0], last[1]


def monte_carlo(runs: int, seed: int = 20261218) -> dict[str, np.ndarray]:
    """Per command: the errors (runs, 6) of the last photo and its reported std (runs, 6)."""
    sb = simulate_block(1, 8)
    truth = np.concatenate([sb.centres[-1], sb.angles[-1]])
    rng = np.random.default_rng(seed)
    out: dict[str, list[np.ndarray]] = {"bundle_e": [], "bundle_s": [], "strip_e": [],
                                        "strip_s": []}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for _ in range(runs):
            obs, ctrl = write_files(sb, rng, folder)
            for name, ph in zip(("bundle", "strip"), run_both(obs, ctrl, folder)):
                out[name + "_e"].append(np.array([ph[k] for k in ELEMENTS]) - truth)
                out[name + "_s"].append(np.array([ph["s" + k] for k in ELEMENTS]))
    return {k: np.array(v) for k, v in out.items()}


def main(runs: int = 100) -> int:
    t0 = time.perf_counter()
    mc = monte_carlo(runs)
    dt = time.perf_counter() - t0
    se = 1.0 / np.sqrt(2 * (runs - 1))
    print(f"{runs} runs of a strip of 8 photos (bundle and strip --control on the same "
          f"files), {dt / runs:.2f} s a run; one MC standard error of a ratio {se:.3f}")
    print("last photo     " + "  ".join(f"{k:>9s}" for k in ELEMENTS))
    ratios = {}
    for name in ("bundle", "strip"):
        s = np.sqrt(np.mean(mc[name + "_s"] ** 2, axis=0))
        spread = np.sqrt(np.mean(mc[name + "_e"] ** 2, axis=0))  # about the truth
        ratios[name] = spread / s
        print(f"{name:6s} std     " + "  ".join(f"{v:9.3g}" for v in s))
        print(f"{name:6s} spread  " + "  ".join(f"{v:9.3g}" for v in spread))
        print(f"{name:6s} ratio   " + "  ".join(f"{v:9.3f}" for v in ratios[name]))
    sb_, ss_ = (np.sqrt(np.mean(mc[n + "_s"] ** 2, axis=0)) for n in ("bundle", "strip"))
    print("bundle / strip std " + "  ".join(f"{v:9.3f}" for v in sb_ / ss_))
    ok = bool(np.all(sb_ < ss_) and all(np.all(np.abs(r - 1) < 3 * se)
                                        for r in ratios.values()))
    print("bundle smaller, both true within 3 SE:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(*(int(a) for a in sys.argv[1:])))
