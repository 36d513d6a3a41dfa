"""The result of a bundle run and its record (schema ``roorient/bundle/1``; JSON Schema in
``roorient/schemas/bundle-record.json``)::

    {"schema", "source", "status" ("ok" | "failed"), "error", "units", "convention",
     "datum": {"kind" ("control" | "free network"), "text"},
     "precision": {"interior" (bool: --marks), "std"},
     "approximations": {"source", "tree": [[parent, child], ...]},
     "statistics": {"n_image", "n_control", "n_centres", "unknowns", "dof", "vtpv", "m0",
                    "sigma0": {"value", "source"}, "test", "critical_value", "levels",
                    "global_test", "iterations", "halvings", "converged"},
     "verdict": {"status", "text", "observation"},
     "photos": [{"photo", "X", "Y", "Z", "omega", "phi", "kappa", "sX", ..., "skappa",
                 "n_points"}],
     "points": [{"point", "role", "n_rays", "X", "Y", "Z", "sX", "sY", "sZ"}],
     "observations": [{"photo", "point", "line", "vx", "vy", "rx", "ry", "wx", "wy",
                       "mdbx", "mdby"}]  (not with --no-residuals),
     "control": [{"point", "role", "coordinate", "v", "r", "w", "mdb"}],
     "centres": [{"photo", "coordinate", "v", "r", "w", "mdb"}],
     "check": {"points": [{"point", "dX", "dY", "dZ", "sX", "sY", "sZ"}],
               "rmse": {"X", "Y", "Z"}, "predicted": {"X", "Y", "Z"}},
     "rejected": [{"kind", "photo", "point", "coordinate", "line"}], "warnings": [...]}

Object lengths in the control's unit (m; a free network: the scale of its approximations,
``units.length`` = "model"), image residuals and MDBs in the image unit
(mm), angles in ``units.angle``; w is Baarda's w with --sigma0, else Pope's tau.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.bundle.estimate import Solution
from roorient.record import clean, clean_rows
from roorient.units import angle_factor
from roorient.verdict import size_text

SCHEMA = "roorient/bundle/1"
CONVENTION = {
    "rotation": "object to image: v = M (P - C), M = R3(kappa) R2(phi) R1(omega) "
                "(roorient.rotation)",
    "image": "x = -c v_x / v_z, y = -c v_y / v_z: image coordinates reduced to the "
             "principal point, the image plane at z = -c",
    "residuals": "v = computed - observed",
}
AXES = ("X", "Y", "Z")


@dataclass(frozen=True)
class ChosenCovariance:
    """The full covariance (s0^2 Q) of chosen photos (6 each: X, Y, Z, omega, phi, kappa
    in radians) and points (3 each), in that order, with every cross block."""

    photos: tuple[str, ...]
    points: tuple[str, ...]
    matrix: np.ndarray


@dataclass(frozen=True)
class BundleResult:
    solution: Solution
    approx_source: str  # "automatic" or the --approx file
    tree: tuple[tuple[int, int], ...]
    warnings: tuple[str, ...]
    angle_unit: str = "rad"
    covariance: ChosenCovariance | None = None

    @property
    def status(self) -> str:
        return "ok" if self.solution.converged else "failed"

    def verdict(self) -> dict[str, Any]:
        sol = self.solution
        s = sol.stats
        if not sol.converged:
            return {"status": "failed", "text": f"did not converge in {sol.iterations} "
                    "iterations; check the ids, the focal length and the approximations",
                    "observation": None}
        k = int(s.largest[0])
        if k >= 0 and bool(s.outlier[0, k]):
            obs = self.describe(k)
            size = size_text(float(s.blunder[0, k]), obs["unit"])
            if sol.ties:
                seen = [obs] + [self.describe(j) for j in sol.ties]
                names = list(dict.fromkeys(
                    f"point {d['point']} on photo {d['photo']}"
                    + (f" (line {d['line']})" if d["line"] else "") for d in seen))
                return {"status": "blunder_suspected",
                        "text": f"blunder suspected, about {size}, not located: the tests "
                                "cannot tell " + " from ".join(names) +
                                "; --snoop leaves them all out", "observation": obs}
            return {"status": "blunder_suspected",
                    "text": f"blunder suspected at {obs['name']}, about {size}; rerun with "
                            "--snoop", "observation": obs}
        if sol.dof <= 0 or (sol.sigma0 is None and sol.dof < 2):
            return {"status": "not_testable", "text": f"f = {sol.dof}: nothing can be tested",
                    "observation": None}
        if sol.sigma0 is not None and not bool(s.passed[0]):
            return {"status": "global_test_failed",
                    "text": "the global test rejects the adjustment (m0/sigma0 = "
                            f"{(sol.m0 or 0.0) / sol.sigma0:.3g}) and no observation stands out",
                    "observation": None}
        return {"status": "accepted", "text": "accepted: no observation over its critical "
                f"value (largest |{'w' if s.test == 'baarda_w' else 'tau'}| = "
                f"{np.nanmax(np.abs(s.w[0])) if np.isfinite(s.w[0]).any() else 0:.3g})",
                "observation": None}

    def describe(self, k: int) -> dict[str, Any]:
        """Observation k of the statistics' order, in words."""
        sol = self.solution
        b = sol.block
        kind, (i, c) = int(sol.kinds[k]), sol.index[k]
        if kind <= 1:
            row = int(np.flatnonzero(sol.active)[i])
            ph, pt = b.photos[b.photo[row]], b.points[b.point[row]]
            line = b.lines[row] if b.lines else None
            return {"kind": "image", "photo": ph, "point": pt, "coordinate": "xy"[c],
                    "line": line, "unit": b.unit,
                    "name": f"{'xy'[c]} of point {pt} on photo {ph}"
                            + (f" (line {line})" if line else "")}
        if kind == 2:
            return {"kind": "control", "photo": None, "point": b.points[i],
                    "coordinate": AXES[c], "line": None, "unit": "m",
                    "name": f"{AXES[c]} of control point {b.points[i]}"}
        return {"kind": "centre", "photo": b.photos[i], "point": None, "coordinate": AXES[c],
                "line": None, "unit": "m", "name": f"{AXES[c]} of the centre of {b.photos[i]}"}


def record_schema() -> dict[str, Any]:
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/bundle-record.json").read_text(
        "utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


def _obs_table(sol: Solution) -> dict[str, np.ndarray]:
    s = sol.stats
    sel = sol.kinds <= 1
    n = int(sel.sum()) // 2
    return {name: arr[0][sel].reshape(n, 2) for name, arr in
            (("r", s.r), ("w", s.w), ("mdb", s.mdb))}


def encode(res: BundleResult, residuals: bool = True) -> dict[str, Any]:
    sol = res.solution
    b = sol.block
    s = sol.stats
    f = angle_factor(res.angle_unit)
    sp = sol.photo_std()
    spt = sol.point_std()
    n_pts_photo = np.bincount(b.photo[sol.active], minlength=len(b.photos))
    n_rays = np.bincount(b.point[sol.active], minlength=len(b.points))
    over, whose = (("points", "the points'") if b.datum == "points" else
                   ("photos", "the projection centres'"))
    datum = ({"kind": "free network", "over": over, "text": "no control: inner constraints, "
              f"the minimum trace of {whose} covariance (shifts, rotations and scale about "
              "their centroid); the std are those of the block's shape"} if sol.free else
             {"kind": "control", "text": "the control (and the measured centres) with their "
              "sigmas; control without sigmas held fixed"})
    rec: dict[str, Any] = {
        "schema": SCHEMA, "source": b.source, "status": res.status,
        "error": None if sol.converged else res.verdict()["text"],
        # a free network's scale is that of its approximations (the first model's base
        # in the image unit), not metres: no control or centre gives it one
        "units": {"length": "model" if sol.free else "m", "image": b.unit,
                  "angle": res.angle_unit},
        "convention": CONVENTION, "datum": datum,
        "precision": {"interior": sol.var_interior is not None,
                      "std": ("the image measurements and the interior orientation of every "
                              "photo (an extra covariance F F^T of the refined coordinates, "
                              "propagated to first order)" if sol.var_interior is not None
                              else "the image measurements only")},
        "approximations": {"source": res.approx_source,
                           "tree": [[b.photos[a], b.photos[c]] for a, c in res.tree]},
        "statistics": {
            "n_image": int(2 * sol.active.sum()), "n_control": int((sol.kinds == 2).sum()),
            "n_centres": int((sol.kinds == 3).sum()),
            "unknowns": int(6 * len(b.photos) + 3 * len(b.points) - b.fixed.sum()),
            "dof": sol.dof, "vtpv": sol.vtpv, "m0": sol.m0,
            "sigma0": {"value": sol.s0, "source": "a priori" if sol.sigma0 is not None
                       else "a posteriori (m0)"},
            "test": s.test, "critical_value": float(s.critical[0]),
            "global_test": None if not np.isfinite(s.statistic[0]) else {
                "statistic": float(s.statistic[0]), "dof": sol.dof,
                "p_value": float(s.p_value[0]), "passed": bool(s.passed[0]),
                "chi2_interval": [float(s.chi2_lower[0]), float(s.chi2_upper[0])]},
            "iterations": sol.iterations, "halvings": sol.halvings,
            "converged": sol.converged},
        "verdict": res.verdict(),
        "photos": [{"photo": ph, **{a: float(sol.centres[j, i]) for i, a in enumerate(AXES)},
                    **{a: float(sol.angles[j, i]) * f
                       for i, a in enumerate(("omega", "phi", "kappa"))},
                    **{"s" + a: float(sp[j, i]) for i, a in enumerate(AXES)},
                    **{"s" + a: float(sp[j, 3 + i]) * f
                       for i, a in enumerate(("omega", "phi", "kappa"))},
                    "n_points": int(n_pts_photo[j])} for j, ph in enumerate(b.photos)],
        "control": [], "centres": [], "rejected": [], "warnings": list(res.warnings),
    }
    big: dict[str, list[dict[str, Any]]] = {}  # the long lists, made clean by columns
    if residuals:
        t = _obs_table(sol)
        rows = np.flatnonzero(sol.active)
        big["observations"] = clean_rows(
            ("photo", "point", "line", "vx", "vy", "rx", "ry", "wx", "wy", "mdbx", "mdby"),
            [[b.photos[j] for j in b.photo[rows].tolist()],
             [b.points[j] for j in b.point[rows].tolist()],
             [b.lines[j] for j in rows.tolist()] if b.lines else [None] * len(rows)],
            [sol.v[:, 0], sol.v[:, 1], t["r"][:, 0], t["r"][:, 1], t["w"][:, 0],
             t["w"][:, 1], t["mdb"][:, 0], t["mdb"][:, 1]])
    for k in np.flatnonzero(sol.kinds >= 2):
        i, c = sol.index[k]
        row = {"coordinate": AXES[c], "r": float(s.r[0, k]), "w": float(s.w[0, k]),
               "mdb": float(s.mdb[0, k])}
        if sol.kinds[k] == 2:
            rec["control"].append({"point": b.points[i], "role": b.roles[i],
                                   "v": float(sol.v_control[i, c]), **row})
        else:
            rec["centres"].append({"photo": b.photos[i], "v": float(sol.v_centres[i, c]),
                                   **row})
    chk = [k for k, r in enumerate(b.roles) if r == "check" and not sol.dropped[k]]
    if chk and not sol.free:  # a free network's frame is not the check points' frame
        e = sol.v_control[chk]
        rec["check"] = {
            "points": [{"point": b.points[k], **{"d" + a: float(e[j, i])
                                                 for i, a in enumerate(AXES)},
                        **{"s" + a: float(spt[k, i]) for i, a in enumerate(AXES)}}
                       for j, k in enumerate(chk)],
            "rmse": {a: float(np.sqrt(np.mean(e[:, i] ** 2))) for i, a in enumerate(AXES)},
            "predicted": {a: float(np.sqrt(np.mean(spt[chk, i] ** 2)))
                          for i, a in enumerate(AXES)}}
    if res.covariance is not None:
        rec["covariance"] = _covariance(res.covariance, f)
    for kind, i, c in sol.rejected:
        if kind == "image":
            rec["rejected"].append({"kind": "image", "photo": b.photos[b.photo[i]],
                                    "point": b.points[b.point[i]], "coordinate": "xy",
                                    "line": b.lines[i] if b.lines else None})
        else:
            rec["rejected"].append({"kind": "control", "photo": None, "point": b.points[i],
                                    "coordinate": AXES[c], "line": None})
    kept = np.flatnonzero(~sol.dropped)
    big["points"] = clean_rows(
        ("point", "role", "n_rays", "X", "Y", "Z", "sX", "sY", "sZ"),
        [[b.points[k] for k in kept.tolist()], [b.roles[k] for k in kept.tolist()],
         n_rays[kept].tolist()], [*sol.xyz[kept].T, *spt[kept].T])
    out: dict[str, Any] = clean(rec)
    keys: list[str] = []
    for name in out:  # the record's order: points after photos, observations after warnings
        keys += [name, *(["points"] if name == "photos" else []),
                 *([n for n in ("observations",) if n in big] if name == "warnings" else [])]
    out.update(big)
    return {name: out[name] for name in keys}


def _covariance(cov: ChosenCovariance, f: float) -> dict[str, Any]:
    """The record's covariance: its unknowns in order and the matrix, lengths in
    units.length, angles in units.angle (f: radians to it)."""
    names = ([{"photo": p, "element": e} for p in cov.photos
              for e in ("X", "Y", "Z", "omega", "phi", "kappa")]
             + [{"point": p, "element": e} for p in cov.points for e in AXES])
    scale = np.array([f if n["element"] in ("omega", "phi", "kappa") else 1.0
                      for n in names])
    return {"unknowns": names, "matrix": (cov.matrix * scale[:, None] * scale[None, :])}

