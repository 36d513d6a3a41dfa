"""The straightforward script a user would write instead of `roorient adjust` (a baseline).

    python benchmarks/naive_adjust.py FILE.csv OUT.jsonl

Python's csv module, numpy.linalg.lstsq per model, json.dumps per record.  It
computes what `roorient adjust --no-residuals` writes, with the same centre
(the diagonalising centre: x_d = mean x, y_d = 0, z_d = mean(z + y^2/z)), the
same statistics (m0, std from the cofactor matrix, the base-centred elements
of eq. (2), the condition number of the column-scaled normal matrix, the
largest correlation) and the same fields.  Unit weights (the benchmark file
has no sigma column); the base comes from the file's '# base:' line.
"""

from __future__ import annotations

import csv
import json
import math
import sys

import numpy as np

from roorient.stats import UNCONTROLLED_R, WEAK_R, Levels

LEVELS = Levels()
CRITICAL: dict[int, float] = {}
ELEMENTS = ("db_y", "db_z", "dkappa", "dphi", "domega")


def adjust_one(name, source, rows, base, unit, points):
    x = np.array([r[0] for r in rows])
    y = np.array([r[1] for r in rows])
    z = np.array([r[2] for r in rows])
    py = np.array([r[3] for r in rows])
    n = len(py)
    x_d, y_d, z_d = x.mean(), 0.0, (z + y * y / z).mean()
    a = np.column_stack([np.ones(n), -y / z, x - x_d, y * (x - x_d) / z,
                         (z - z_d) + y * (y - y_d) / z])
    sol, *_ = np.linalg.lstsq(a, py, rcond=None)
    v = a @ sol - py
    f = n - 5
    m0 = math.sqrt(float(v @ v) / f)
    q = np.linalg.inv(a.T @ a)
    scale = np.sqrt((a * a).sum(axis=0))
    ns = (a.T @ a) / np.outer(scale, scale)
    ev = np.linalg.eigvalsh(ns)
    cond = float(ev[-1] / ev[0])
    t = np.eye(5)
    t[0, 2] = base - x_d
    t[0, 4] = -z_d
    t[1, 3] = -(base - x_d)
    t[1, 4] = y_d
    bx = t @ sol
    bq = t @ q @ t.T
    d = np.sqrt(np.diag(q))
    corr = np.abs(q / np.outer(d, d))
    np.fill_diagonal(corr, 0.0)
    std = d * m0
    bstd = np.sqrt(np.diag(bq)) * m0
    # per-reading statistics: redundancy numbers and Pope's tau (unit weights)
    aq = a @ q
    r = np.clip(1.0 - np.sum(aq * a, axis=1), 0.0, 1.0)
    tau = v / (m0 * np.sqrt(r))
    if f not in CRITICAL:
        CRITICAL[f] = LEVELS.critical_tau(f)
    crit = CRITICAL[f]
    k = int(np.argmax(np.abs(tau)))
    qkj = -(a @ aq[k])
    qkj[k] = r[k]
    rho = qkj / (np.sqrt(r) * np.sqrt(r[k]))
    rho[k] = 0.0
    locatable = not bool(np.any(np.abs(rho) > 1.0 - 1e-9))
    outliers = int(np.sum(np.abs(tau) > crit))
    if outliers and locatable:  # the verdict: the largest |tau| named only when located
        size = abs(v[k] / r[k]) * (1000.0 if unit == "mm" else 1.0)
        text = f"{size:.0f}" if size >= 10 else f"{size:.2g}"
        verdict = {"status": "blunder_suspected", "point": points[k],
                   "text": f"blunder suspected at {points[k]}, about {text} "
                           f"{'µm' if unit == 'mm' else unit}; rerun with --snoop"}
    elif outliers:
        verdict = {"status": "blunder_suspected", "point": None,
                   "text": "a blunder is present but cannot be located (tied test values)"}
    else:
        verdict = {"status": "accepted", "point": None,
                   "text": "accepted (no global test without --sigma0)"}

    def els(values, stds):
        return {k: {"value": float(values[i]), "std": float(stds[i])}
                for i, k in enumerate(ELEMENTS)}

    return {
        "schema": "roorient/adjust/1", "model": name, "source": source, "n": n,
        "redundancy": f, "status": "ok", "error": None,
        "units": {"length": unit, "angle": "rad",
                  "cofactor": "lengths and radians (unit weight)", "m0": unit},
        "base": base, "centre": {"x_d": float(x_d), "y_d": y_d, "z_d": float(z_d),
                                 "mode": "diagonal"},
        "m0": m0, "sigma0": {"value": m0, "source": "a posteriori"}, "weighting": "unit",
        "element_set": "dependent",  # the record names its element set (issue 25)
        "elements": els(sol, std), "base_elements": els(bx, bstd),
        # the values to set on the right projector: minus the base-centred elements
        "corrections": {k: -float(bx[i]) + 0.0 for i, k in enumerate(ELEMENTS)},
        "condition": cond, "max_correlation": float(corr.max()), "warnings": [],
        "verdict": verdict, "global_test": None,
        "statistics": {
            "alpha": LEVELS.alpha, "alpha0": LEVELS.alpha0, "beta": LEVELS.beta,
            "delta0": LEVELS.delta0, "test": "pope_tau", "critical_value": crit,
            "weak_r": WEAK_R, "uncontrolled_r": UNCONTROLLED_R,
            "largest": points[k] if locatable else None,
            "largest_value": float(tau[k]), "outliers": outliers,
            "locatable": locatable,
            "note": None if locatable else "a blunder can be detected but not located",
        },
    }


def main(path: str, out_path: str) -> None:
    base, unit = None, "unspecified"
    with open(path, newline="") as fh, open(out_path, "w") as out:
        lines = (line for line in fh)
        header = None
        for line in lines:
            if line.startswith("#"):
                key, _, value = line[1:].partition(":")
                if key.strip() == "base":
                    base = float(value)
                elif key.strip() == "unit":
                    unit = value.strip()
                continue
            header = next(csv.reader([line]))
            break
        assert header is not None and base is not None
        col = {h: i for i, h in enumerate(header)}
        current, rows, points = None, [], []
        for r in csv.reader(lines):
            name = r[col["model"]]
            if name != current and rows:
                out.write(json.dumps(adjust_one(current, path, rows, base, unit, points)) + "\n")
                rows, points = [], []
            current = name
            points.append(r[col["point"]])
            rows.append((float(r[col["x"]]), float(r[col["y"]]), float(r[col["z"]]),
                         float(r[col["py"]])))
        if rows:
            out.write(json.dumps(adjust_one(current, path, rows, base, unit, points)) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
