"""A model (or a strip) oriented to ground control; ``to_dict()`` is the record.

Record layout (schema ``roorient/absolute/1``, JSON Schema in
``roorient/schemas/absolute-record.json``)::

    {"schema", "model", "source", "control_source", "status", "n_control",
     "n_observations", "dof", "units", "convention", "start", "iterations",
     "scale": {"value", "std"}, "rotation": {"omega"|"phi"|"kappa": {"value", "std"}},
     "translation": {"x"|"y"|"z": {"value", "std"}}, "parameters", "correlation",
     "m0", "sigma0": {"value", "source"},
     "control": [{"point", "role", "vx", "vy", "vz", "used", per coordinate r, w, mdb,
                  outlier}],
     "rmse": {"x", "y", "z"}, "check": [{"point", "ex", "ey", "ez"}],
     "check_rmse": {"x", "y", "z"}, "points": [{"point", "X", "Y", "Z", "sX", "sY", "sZ"}],
     "photos": [{"photo", "X", "Y", "Z", "omega", "phi", "kappa", "sX", "sY", "sZ",
                 "somega", "sphi", "skappa"}],
     "object_std": how the object-space std were found (roorient.absolute.precision),
     "with_model": {the seven parameters' std from the propagation} (a strip's covariance),
     "statistics": {"test", "critical_value", "global_test", "redundancy",
                    "outliers": [{"point", "coordinate", "v", "w", "r", "blunder"}]},
     "unmatched": [point ids of the control file not in the model]}

v = transformed - known, e = transformed - known for check points; lengths in the
object unit, angles in ``units.angle``; unused coordinates have v but no test.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roorient.absolute.model_cov import HOW, ModelCovariance, orient_model_cov
from roorient.absolute.precision import (
    ObjectPrecision,
    model_cov_in_object,
    object_precision,
)
from roorient.absolute.similarity import (
    DEFAULT_ANGLES,
    Similarity,
    camera_in_object,
    solve_similarity,
    used_of_roles,
)
from roorient.absolute.slips import check_slips
from roorient.errors import ModelError
from roorient.io.ground import PointTable
from roorient.io.model_input import ModelInput
from roorient.record import clean
from roorient.result import correlation_of
from roorient.rotation import angles_from_matrix
from roorient.stats import Levels
from roorient.units import angle_factor

SCHEMA = "roorient/absolute/1"
AXES = ("x", "y", "z")
ROTATION = {
    "object-to-model": "angles of M = R3(kappa) R2(phi) R1(omega) = M_kappa M_phi M_omega of "
                       "roorient.rotation (Wolf & Dewitt elementary matrices), object to "
                       "model: r_m ~ M (r_o - t), so R = M^T (X = s M^T x + T of Wolf & "
                       "Dewitt, Kraus and 3DCONF; the photos' object-to-image form)",
    "model-to-object": "angles of R = R3(kappa) R2(phi) R1(omega) = M_kappa M_phi M_omega of "
                       "roorient.rotation (Wolf & Dewitt elementary matrices), model to "
                       "object (Lichti)",
}


def convention(angles: str = DEFAULT_ANGLES) -> dict[str, str]:
    """The record's ``convention`` for the angles' convention ``angles``."""
    return {
        "transformation": "r_o = scale R r_m + t (model point r_m to object point r_o)",
        "angles": angles,
        "rotation": ROTATION[angles],
        "cameras": "a camera with model rotation M_m has M_o = M_m R^T and centre "
                   "scale R C_m + t in object space",
        "residuals": "v = transformed - known (control), e = transformed - known (check)",
        "model": "model coordinates held fixed; the control coordinates are the "
                 "observations, weighted 1/s^2 (sx, sy, sz; else 1), with the model's "
                 "covariance when the model carries it",
    }


def record_schema() -> dict[str, Any]:
    """The JSON Schema of an absolute record, shipped in the package."""
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/absolute-record.json").read_text(
        "utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


@dataclass(frozen=True)
class AbsoluteResult:
    model: ModelInput
    control: PointTable
    sim: Similarity
    roles: tuple[str, ...]  # of the matched control points (rows of sim)
    known: np.ndarray  # (N, 3) of the matched control points
    check_points: tuple[str, ...]
    check_errors: np.ndarray  # (K, 3) transformed - known
    unmatched: tuple[str, ...]
    precision: ObjectPrecision | None = None  # the object-space std (absolute_cov)
    model_sd: np.ndarray | None = None  # (N, 3) the control points' model std in object space
    warnings: tuple[str, ...] = ()  # unmatched control, a slip of the control
    model_precision: str | None = None  # how the model's covariance was found; None: none

    @property
    def object_points(self) -> np.ndarray:
        return self.sim.apply(self.model.xyz)

    def photos(self) -> list[tuple[str, np.ndarray, tuple[float, float, float]]]:
        out = []
        for cam in self.model.cameras:
            c, m = camera_in_object(self.sim, cam.centre, cam.rotation)
            out.append((cam.name, c, angles_from_matrix(m)))
        return out

    def to_dict(self, angle_unit: str = "rad") -> dict[str, Any]:
        return clean(encode(self, angle_unit))


def _match(model: ModelInput, control: PointTable
           ) -> tuple[list[int], list[int], list[str], dict[str, int]]:
    index = {p: i for i, p in enumerate(model.points)}
    rows, chk, unmatched = [], [], []
    for j, p in enumerate(control.points):
        if p not in index:
            unmatched.append(p)
        elif control.roles and control.roles[j] == "check":
            chk.append(j)
        else:
            rows.append(j)
    if not rows:
        want = "expected control, horizontal or vertical points to fit the similarity to"
        if control.roles and all(r == "check" for r in control.roles):
            raise ModelError(f"every control point of {control.source} has the role "
                             f"'check'; {want}", model=model.name)
        if chk:
            raise ModelError(f"the {len(chk)} control points of {control.source} that are "
                             f"points of the model all have the role 'check'; {want}",
                             model=model.name)
        raise ModelError(f"no control point of {control.source} is a point of the model "
                         f"{model.source}; expected matching point ids", model=model.name)
    return rows, chk, unmatched, index


def orient_absolute(model: ModelInput, control: PointTable, *, sigma0: float | None = None,
                    levels: Levels | None = None,
                    model_cov: np.ndarray | ModelCovariance | None = None,
                    angles: str = DEFAULT_ANGLES) -> AbsoluteResult:
    """Match the control to the model points by id and solve the similarity.

    ``model_cov``: the covariance of the model's cameras (X, Y, Z, omega, phi, kappa of
    each) and points (X, Y, Z), e.g. a strip's; without it, that of an orient record's
    precision (``roorient.absolute.model_cov``): the whole matrix or its blocks
    (``ModelCovariance``, the control points tracked, as ``strip --control`` gives it in
    linear time).  It weights the fit together with the
    control's sigmas and is carried into the object-space std
    (``roorient.absolute.precision``).  Without either the model is taken as
    error-free.  ``angles``: the convention of the angles
    (``roorient.absolute.similarity.ANGLES``)."""
    rows, chk, unmatched, index = _match(model, control)
    ctrl_rows = np.array([index[control.points[j]] for j in rows], int)
    how = "given (the strip's propagated covariance)" if model_cov is not None else None
    matrix = model_cov
    if model_cov is None and model.precision is not None:
        matrix = orient_model_cov(model.precision, model.xyz)
        how = None if matrix is None else HOW
    blocks = matrix if isinstance(matrix, ModelCovariance) or matrix is None else \
        ModelCovariance.of_matrix(matrix, len(model.cameras), ctrl_rows)
    roles = tuple(control.roles[j] if control.roles else "control" for j in rows)
    m_xyz = model.xyz[[index[control.points[j]] for j in rows]]
    known = control.xyz[rows]
    sig = None if control.sigma is None else control.sigma[rows]
    names = tuple(control.points[j] for j in rows)
    used = used_of_roles(roles)

    def fit(known_xyz: np.ndarray) -> tuple[Similarity, np.ndarray | None]:
        first = solve_similarity(names, m_xyz, known_xyz, used, sig, sigma0=sigma0,
                                 levels=levels, angles=angles)
        if blocks is None:
            return first, None
        # weights from the control's and the model's precision
        cm = model_cov_in_object(first, blocks, ctrl_rows)
        own = np.ones(3 * len(rows)) if sig is None else np.asarray(sig, float).ravel()
        u = used.ravel()
        cof = (np.diag(own**2) + cm / (sigma0 or 1.0) ** 2)[np.ix_(u, u)]
        return solve_similarity(names, m_xyz, known_xyz, used, sig, sigma0=sigma0,
                                levels=levels, cofactor=cof, angles=angles), cm

    sim, cm = fit(known)
    s_model = None if cm is None else np.sqrt(np.clip(np.diag(cm), 0.0, None)).reshape(-1, 3)
    warnings = []
    if unmatched:
        warnings.append(unmatched_warning(unmatched, control, len(rows) + len(chk)))
    slip = check_slips(sim, known, lambda o: fit(o)[0], control.sigma is not None)
    if slip is not None:
        warnings.append(slip)
    chk_pts = tuple(control.points[j] for j in chk)
    if chk:
        e = sim.apply(model.xyz[[index[control.points[j]] for j in chk]]) - control.xyz[chk]
    else:
        e = np.zeros((0, 3))
    cams = model.cameras
    own_sd = np.ones((len(rows), 3)) if sig is None else np.asarray(sig, float)
    prec = object_precision(
        sim, ctrl_rows, np.array([c.centre for c in cams], float).reshape(-1, 3),
        np.array([c.rotation for c in cams], float).reshape(-1, 3, 3), model.xyz, blocks,
        control_sd=own_sd if blocks is not None else None)
    return AbsoluteResult(model, control, sim, roles, known, chk_pts, e, tuple(unmatched),
                          prec, s_model, tuple(warnings), how)


def unmatched_warning(unmatched: list[str], control: PointTable, n_used: int) -> str:
    """One line naming the control points that are not points of the model."""
    shown = ", ".join(repr(p) for p in unmatched[:20])
    more = f" and {len(unmatched) - 20} more" if len(unmatched) > 20 else ""
    return (f"{control.source}: {len(unmatched)} of {len(control.points)} control points "
            f"are not points of the model and were not used: {shown}{more} "
            f"({n_used} matched)")


def _rmse(e: np.ndarray, mask: np.ndarray | None = None) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for k, a in enumerate(AXES):
        col = e[:, k] if mask is None else e[mask[:, k], k]
        out[a] = float(np.sqrt(np.mean(col**2))) if len(col) else None
    return out


def encode(res: AbsoluteResult, angle_unit: str = "rad") -> dict[str, Any]:
    """The record's fields (not yet cleaned of NaN)."""
    f = angle_factor(angle_unit)
    sim = res.sim
    p, s = sim.params, sim.std
    obs = sim.obs_stats
    used = sim.used
    flat_index = -np.ones(used.size, int)
    flat_index[used.ravel()] = np.arange(int(used.sum()))
    control, outliers = [], []
    for i, pt in enumerate(sim.points):
        row: dict[str, Any] = {"point": pt, "role": res.roles[i]}
        for k, a in enumerate(AXES):
            row["v" + a] = float(sim.v[i, k])
        row["used"] = {a: bool(used[i, k]) for k, a in enumerate(AXES)}
        for k, a in enumerate(AXES):
            j = flat_index[i * 3 + k]
            if j < 0:
                continue
            row["r" + a] = float(obs.r[j])
            row["w" + a] = float(obs.w[j])
            row["mdb" + a] = float(obs.mdb[j])
            row["outlier_" + a] = bool(obs.outlier[j])
            if obs.outlier[j]:
                outliers.append({"point": pt, "coordinate": a.upper(), "v": float(sim.v[i, k]),
                                 "w": float(obs.w[j]), "r": float(obs.r[j]),
                                 "blunder": float(obs.blunder[j])})
        control.append(row)
    largest = None
    if obs.largest >= 0:
        i, k = divmod(int(np.flatnonzero(used.ravel())[obs.largest]), 3)
        largest = {"point": sim.points[i], "coordinate": AXES[k].upper(),
                   "w": float(obs.w[obs.largest])}
    unit = res.control.meta.get("unit", "unspecified")
    rec: dict[str, Any] = {
        "schema": SCHEMA,
        "model": res.model.name,
        "source": res.model.source,
        "control_source": res.control.source,
        "status": "ok",
        "n_control": len(sim.points),
        "n_observations": int(used.sum()),
        "dof": sim.dof,
        "units": {"length": unit, "model_length": "the model's unit",
                  "angle": angle_unit, "scale": "object unit per model unit"},
        "convention": convention(sim.angles),
        "start": {"method": sim.start, "scale": float(sim.start_params[0]),
                  "omega": float(sim.start_params[1] * f),
                  "phi": float(sim.start_params[2] * f),
                  "kappa": float(sim.start_params[3] * f),
                  "x": float(sim.start_params[4]), "y": float(sim.start_params[5]),
                  "z": float(sim.start_params[6])},
        "iterations": sim.iterations,
        "scale": {"value": float(p[0]), "std": float(s[0])},
        "rotation": {a: {"value": float(p[1 + k] * f), "std": float(s[1 + k] * f)}
                     for k, a in enumerate(("omega", "phi", "kappa"))},
        "translation": {a: {"value": float(p[4 + k]), "std": float(s[4 + k])}
                        for k, a in enumerate(AXES)},
        "parameters": ["scale", "omega", "phi", "kappa", "tx", "ty", "tz"],
        "correlation": correlation_of(sim.cofactor).tolist(),
        "m0": sim.m0,
        "sigma0": {"value": sim.sigma0 if sim.sigma0 is not None else sim.m0,
                   "source": "a priori" if sim.sigma0 is not None else "m0 (a posteriori)"},
        "weighting": _weighting(res),
        "control": control,
        "rmse": _rmse(sim.v, used),
        "check": [{"point": pt, "ex": float(e[0]), "ey": float(e[1]), "ez": float(e[2])}
                  for pt, e in zip(res.check_points, res.check_errors)],
        "check_rmse": _rmse(res.check_errors),
        "points": [{"point": pt, "X": float(x[0]), "Y": float(x[1]), "Z": float(x[2])}
                   for pt, x in zip(res.model.points, res.object_points)],
        "photos": [{"photo": name, "X": float(c[0]), "Y": float(c[1]), "Z": float(c[2]),
                    "omega": ang[0] * f, "phi": ang[1] * f, "kappa": ang[2] * f}
                   for name, c, ang in res.photos()],
        "statistics": {
            "test": obs.test,
            "critical_value": obs.critical,
            "alpha0": sim.levels.alpha0,
            "global_test": None if sim.global_test is None else sim.global_test.to_dict(),
            "redundancy": sim.dof,
            "largest": largest,
            "outliers": outliers,
        },
        "unmatched": list(res.unmatched),
        "warnings": list(res.warnings),
        "control_axes": res.control.axes,
        "model_precision": res.model_precision or (
            "none: the model carries no precision (a CSV of points, or a record without "
            "std); it is taken as error-free"),
    }
    if res.precision is not None:
        _add_precision(rec, res.precision, f, res.model_sd)
    return rec


def _weighting(res: AbsoluteResult) -> str:
    own = "unit" if res.control.sigma is None else "sigma"
    if res.model_sd is None:
        return own
    return (f"{own} combined with the model points' covariance in object space: "
            "P = (diag(s^2) + B Sigma_m B^T / sigma0^2)^-1, full; the tests are those of the "
            "decorrelated coordinates P^(1/2) v")


def _add_precision(rec: dict[str, Any], prec: ObjectPrecision, f: float,
                   res_model_sd: np.ndarray | None = None) -> None:
    """The object-space std of every photo and point (roorient.absolute.precision)."""
    if res_model_sd is not None:
        for row, s in zip(rec["control"], res_model_sd):
            row["s_model"] = {a: float(s[k]) for k, a in enumerate(AXES)}
    for i, (row, s) in enumerate(zip(rec["points"], prec.point_std)):
        row.update({"sX": float(s[0]), "sY": float(s[1]), "sZ": float(s[2])})
        if prec.point_parts is not None:
            for part, q in zip(("control", "model"), prec.point_parts[i]):
                row.update({f"s{a}_{part}": float(q[k]) for k, a in enumerate("XYZ")})
    names = ("X", "Y", "Z", "omega", "phi", "kappa")
    for i, (row, s) in enumerate(zip(rec["photos"], prec.camera_std)):
        row.update({"sX": float(s[0]), "sY": float(s[1]), "sZ": float(s[2]),
                    "somega": float(s[3] * f), "sphi": float(s[4] * f),
                    "skappa": float(s[5] * f)})
        if prec.camera_parts is not None:
            for part, q in zip(("control", "model"), prec.camera_parts[i]):
                row.update({f"s{a}_{part}": float(q[k] * (f if k > 2 else 1.0))
                            for k, a in enumerate(names)})
    rec["object_std"] = (
        "first order: the control's covariance carried through the fit (K Sigma_l K^T, "
        "K = Q A^T P), plus the model's covariance carried through the fit "
        "(dp = -K B dr_m) and through the transformation"
        if prec.with_model else
        "the control fit's covariance sigma0^2 Q alone: the model coordinates are taken as "
        "error-free (no model covariance given)")
    if prec.with_model:
        sd = np.sqrt(np.clip(np.diag(prec.params_cov), 0.0, None))
        rec["with_model"] = {
            "scale": {"std": float(sd[0])},
            "rotation": {a: {"std": float(sd[1 + k] * f)}
                         for k, a in enumerate(("omega", "phi", "kappa"))},
            "translation": {a: {"std": float(sd[4 + k])} for k, a in enumerate(AXES)}}
