"""Make samples/strips/strip6.csv (image observations of a simulated strip of 6 photos) and
samples/strips/strip6-control.csv (ground control in metres, with check points), seeded;
samples/strips/strip6-blunder.csv is strip6.csv with a 0.05 mm blunder in one y.

    python scripts/make_strip_samples.py

Truth: roorient.strip.simulate.simulate_strip(6, seed=20261215, noise=0.005): 152 mm
focal, 1:10000, 60 % overlap, relief +-8 %, image noise 0.005 mm (rounded to 0.001 mm).
Control at the start of the strip only: the nadir points of photos 1, 2 (full) and the
middle one of photo 3 (height), noise 0.02 m, given sigmas sx = sy = sz = 0.02 m (the
control's own: `roorient strip --control` adds the strip points' covariance to the
weights); check points: the nadir points of photos 5 and 6, which show the error carried
to the far end of the strip.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roorient.strip.simulate import simulate_strip

SEED = 20261215
HERE = Path(__file__).resolve().parent.parent / "samples"


def main() -> None:
    obs, truth = simulate_strip(6, seed=SEED, noise=0.005)
    lines = [f"# a simulated strip of 6 photos (scripts/make_strip_samples.py, seed {SEED})",
             "# focal: 152.0", "# unit: mm", "photo,point,x,y,sigma"]
    for ph, pt, x, y in zip(obs.photos, obs.points, obs.x, obs.y):
        lines.append(f"{ph},{pt},{x:.3f},{y:.3f},0.005")
    (HERE / "strips" / "strip6.csv").write_text("\n".join(lines) + "\n")
    # the same strip with a blunder of 0.05 mm (10 sigma) in y of P008 on photo 3
    bad = [f"{ln.rsplit(',', 2)[0]},{float(ln.rsplit(',', 2)[1]) + 0.05:.3f},0.005"
           if ln.startswith("3,P008,") else ln for ln in lines]
    bad[0] = "# samples/strips/strip6.csv with y of P008 on photo 3 off by +0.05 mm"
    (HERE / "strips" / "strip6-blunder.csv").write_text("\n".join(bad) + "\n")
    rng = np.random.default_rng(SEED + 1)
    rows = ["# ground control of samples/strips/strip6.csv, metres (scripts/make_strip_samples.py)",
            "# unit: m", "point,X,Y,Z,sx,sy,sz,role"]
    roles = {0: "control", 1: "control", 2: "control", 3: "control", 4: "control",
             5: "control", 7: "vertical", 12: "check", 13: "check", 14: "check",
             15: "check", 16: "check", 17: "check"}
    for i, role in roles.items():
        x = truth.xyz[i] + rng.normal(0, 0.02, 3)
        rows.append(f"{truth.points[i]},{x[0]:.3f},{x[1]:.3f},{x[2]:.3f},0.02,0.02,0.02,{role}")
    (HERE / "strips" / "strip6-control.csv").write_text("\n".join(rows) + "\n")
    pair_control()


def pair_control() -> None:
    """samples/strips/orient_pair-control.csv: the true model points of samples/orient_pair.csv
    (bx = 92, scripts/make_orient_sample.py) taken to object space by a known similarity
    (scale 50, omega 3, phi -4, kappa 120 degrees in the default convention,
    object-to-model: X = s M^T x + T; t = (5000, 8000, 900) m), with 0.05 m noise, a 10 m
    blunder in P03's Z, and P06 a check point.  The model's own errors (the pair's image
    noise) are in the differences: the fit weights them by the model's covariance."""
    import sys

    from roorient.absolute.similarity import transform

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from make_orient_sample import SEED as PAIR_SEED
    from make_orient_sample import true_points

    X, Y, Z = true_points(np.random.default_rng(PAIR_SEED))
    truth = np.array([50.0, *np.radians([3.0, -4.0, 120.0]), 5000.0, 8000.0, 900.0])
    rng = np.random.default_rng(SEED + 2)
    roles = ["control", "control", "control", "horizontal", "vertical", "check", "control",
             "vertical", "control"]
    rows = ["# ground control of samples/orient_pair.csv (scripts/make_strip_samples.py)",
            "# truth: scale 50, omega 3, phi -4, kappa 120 deg (object-to-model), "
            "t = 5000, 8000, 900 m; P03 Z off by +10 m", "# unit: m",
            "point,X,Y,Z,sx,sy,sz,role"]
    for i, role in enumerate(roles):
        x = transform(truth, np.array([[X[i], Y[i], Z[i]]]))[0] + rng.normal(0, 0.05, 3)
        if i == 2:
            x[2] += 10.0
        rows.append(f"P{i + 1:02d},{x[0]:.3f},{x[1]:.3f},{x[2]:.3f},0.25,0.25,0.25,{role}")
    (HERE / "strips" / "orient_pair-control.csv").write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
