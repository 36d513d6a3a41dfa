"""Write samples/raw/camera.yaml, marks.csv and obs.csv: raw scanner
measurements of a synthetic stereo pair, for docs/interior.md.

    python scripts/make_raw_samples.py [FOLDER]

The camera and the pair come from ``roorient.interior.synthetic`` (c = 152.1 mm, eight
fiducials, principal point (0.012, -0.008) mm, radial and decentering distortion of a few
micrometres, refraction for a flight 3000 m above the datum over terrain at 400 m); two
photos L and R scanned at 21 um (about 11000 x 11000 pixels, rows counted downwards),
each with its own small rotation and shear; 15 points; noise 0.2 px (seeded); pixel
coordinates rounded to 0.01 px as a measuring program would print them.  The truth is
written in the comments of obs.csv.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from roorient.interior.synthetic import FIDUCIALS, raw_pair

SEED = 20261215
NOISE_PX = 0.2
BX = 92.0
#: by, bz (mm at image scale), omega, phi, kappa (rad)
TRUTH = (2.0, -1.5, float(np.radians(1.0)), float(np.radians(-0.8)), float(np.radians(2.0)))


def camera_yaml(cam) -> str:
    fids = "\n".join(f'  "{k}": [{x:.3f}, {y:.3f}]' for k, (x, y) in cam.fiducials.items())
    k = ", ".join(f"{v:.1e}" for v in cam.radial_k)
    return (f"# a synthetic mapping camera (scripts/make_raw_samples.py)\n"
            f"focal: {cam.focal}            # c, mm\n"
            f"principal_point: [{cam.principal_point[0]}, {cam.principal_point[1]}]  # mm\n"
            f"fiducials:                # calibrated, mm\n{fids}\n"
            f"radial:                   # the distortion dr = r (k0 + k1 r^2 + ...), outward +\n"
            f"  k: [{k}]\n"
            f"decentering: {{p1: {cam.decentering[0]:.1e}, p2: {cam.decentering[1]:.1e}}}\n"
            f"refraction: {{flying_height: {cam.refraction[0]:g}, "
            f"terrain_height: {cam.refraction[1]:g}}}  # m above the datum\n")


def main(folder: Path) -> None:
    raw = raw_pair(seed=SEED, n=15, noise_px=NOISE_PX, bx=BX, truth=TRUTH)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "camera.yaml").write_text(camera_yaml(raw.camera))
    marks = ["photo,fiducial,x,y"]
    obs = [f"# synthetic raw pixels (scripts/make_raw_samples.py, seed {SEED}, noise "
           f"{NOISE_PX} px); u = column, v = row (downwards)",
           f"# truth: bx {BX} mm, by {TRUTH[0]} mm, bz {TRUTH[1]} mm, omega 1 deg, "
           "phi -0.8 deg, kappa 2 deg", "photo,point,x,y"]
    for p in ("L", "R"):
        for fid, u, v in zip(FIDUCIALS, *raw.marks[p]):
            marks.append(f"{p},{fid},{u:.2f},{v:.2f}")
        for pt, u, v in zip(raw.points, *raw.pixels[p]):
            obs.append(f"{p},{pt},{u:.2f},{v:.2f}")
    (folder / "marks.csv").write_text("\n".join(marks) + "\n")
    (folder / "obs.csv").write_text("\n".join(obs) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[1] / "samples" / "raw")
