"""Write samples/bundle/: a small simulated block for docs/bundle.md.

    python scripts/make_bundle_sample.py

2 strips of 4 photos (c = 152 mm, 1:10 000, 60 % forward and 30 % side overlap, relief
60 m; ``roorient.bundle.simulate``), 5 µm of image noise (seed 7): obs.csv (long form,
photo, point, x, y in mm), control.csv (perimeter control with sx, sy, sz = 0.02 m and
a few check points), blunder.csv (obs.csv with y of one image point 0.1 mm, 20 sigma,
off: the one on line BLUNDER_LINE), truth.csv (the photos' true exterior orientations,
for --approx).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roorient.bundle.simulate import simulate_block

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "samples" / "bundle"
#: the file line of the image point that blunder.csv spoils (y + 0.1 mm)
BLUNDER_LINE = 200


def main() -> None:
    sb = simulate_block(2, 4, spacing=250.0, noise=0.005, seed=7)
    OUT.mkdir(parents=True, exist_ok=True)
    o = sb.obs
    for name, line in (("obs.csv", None), ("blunder.csv", BLUNDER_LINE)):
        with open(OUT / name, "w", encoding="utf-8") as f:
            f.write("# focal: 152\n# unit: mm\nphoto,point,x,y\n")
            for i, (ph, pt, x, y) in enumerate(zip(o.photos, o.points, o.x, o.y)):
                bad = 0.1 if i + 4 == line else 0.0  # data rows start at line 4
                f.write(f"{ph},{pt},{x:.4f},{y + bad:.4f}\n")
    rng = np.random.default_rng(8)
    c = sb.control
    with open(OUT / "control.csv", "w", encoding="utf-8") as f:
        f.write("point,X,Y,Z,sx,sy,sz,role\n")
        for pt, xyz, role in zip(c.points, c.xyz, c.roles):
            e = rng.normal(0.0, 0.02, 3) if role == "control" else np.zeros(3)
            x, y, z = xyz + e
            f.write(f"{pt},{x:.3f},{y:.3f},{z:.3f},0.02,0.02,0.02,{role}\n")
    with open(OUT / "truth.csv", "w", encoding="utf-8") as f:
        f.write("photo,X,Y,Z,omega,phi,kappa\n")
        for ph, xyz, ang in zip(sb.photos, sb.centres, sb.angles):
            f.write(f"{ph},{xyz[0]:.3f},{xyz[1]:.3f},{xyz[2]:.3f},"
                    f"{ang[0]:.6f},{ang[1]:.6f},{ang[2]:.6f}\n")


if __name__ == "__main__":
    main()
