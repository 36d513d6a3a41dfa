"""The record of a strip (schema ``roorient/strip/1``; JSON Schema in
``roorient/schemas/strip-record.json``)::

    {"schema", "source", "status" ("ok" | "partial" | "failed"), "stopped", "error" (only
     when --control failed: what failed), "photos_requested",
     "units", "convention", "sigma0": {"value", "source"}, "criterion", "propagation",
     "photos": [{"photo", "X", "Y", "Z", "omega", "phi", "kappa", "sX", "sY", "sZ",
                 "somega", "sphi", "skappa"}],
     "models": [{"left", "right", "n", "m0", "bx", "elements": {by|bz|omega|phi|kappa:
                 {"value", "std"}}, "scale": {"value", "std"}, "transfer_points": [ids],
                 "discrepancies": [{"point", "dX", "dY", "dZ"}],
                 "rejected": [{"point", "line", "v", "w", "reason"}] (--snoop / --robust:
                 not used in the model nor its scale transfer)}],
     "points": [{"point", "X", "Y", "Z", "sX", "sY", "sZ"}],
     "absolute": {... a roorient/absolute/1 record, with --control}}

Lengths in the strip system (the first model's scale: the image unit at the scale of
the first base bx), angles in ``units.angle``.  The std are those of the propagation
(``roorient.strip.propagate``): every model's full covariance, correlations included.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.record import clean
from roorient.rotation import angles_from_matrix
from roorient.strip.orient import StripResult
from roorient.units import angle_factor

SCHEMA = "roorient/strip/1"
CONVENTION = {
    "datum": "the first photo at (0, 0, 0) with M = I; the first base's X component is bx "
             "(--bx, default the first pair's mean x-parallax)",
    "system": "the first model's Kraus system: X along the first base, Z up",
    "rotation": "u ~ M (P - C), M = M_kappa M_phi M_omega (roorient.rotation)",
    "connection": "successive models joined at their common projection centre; the scale "
                  "of model k from the transfer points of models k-1 and k (least squares "
                  "of the vectors from the common centre, weights 1/sigma^2)",
    "discrepancies": "P(model k) - P(model k-1) of the transfer points",
}
PROPAGATION = ("first order: d q_k/d obs of every model (the relative orientation and the "
               "model points; {how}) over the strip's image coordinates (neighbouring "
               "models share a photo), carried model by model through the analytic "
               "derivatives of the chaining function; Cov = T Sigma_obs T^T with "
               "Sigma_obs = sigma0^2 diag(sigma_i^2)")
HOW = {"parallax": "the implicit derivative of the weighted least squares of the "
                   "y-parallaxes",
       "coplanarity": "the implicit derivative of the coplanarity solution, from its "
                      "condition sum J_i f_i / n_i^2 = 0",
       "collinearity": "the implicit derivative of the bundle (collinearity) solution, "
                       "from its normal equations A^T W v = 0"}
TOTALS = ("by", "bz", "omega", "phi", "kappa")


def record_schema() -> dict[str, Any]:
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/strip-record.json").read_text(
        "utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


def encode(res: StripResult, angle_unit: str = "rad") -> dict[str, Any]:
    f = angle_factor(angle_unit)
    k_models = len(res.models)
    sd = res.std
    rec: dict[str, Any] = {
        "schema": SCHEMA, "source": None, "status": res.status if res.models else "failed",
        "stopped": res.stopped, "photos_requested": list(res.requested),
        "units": {"length": f"{res.unit} (strip scale: the first model's)", "angle": angle_unit},
        "convention": CONVENTION,
        "propagation": PROPAGATION.format(how=HOW.get(res.criterion, HOW["parallax"])),
        "sigma0": {"value": res.sigma0, "source": res.sigma0_source},
        "precision": {"interior": res.cov_interior is not None,
                      "std": ("the image measurements and the interior orientation of every "
                              "photo (its transform covariance, an extra input covariance "
                              "F F^T of the refined coordinates, propagated with the image "
                              "part)" if res.cov_interior is not None
                              else "the image measurements only")},
        "criterion": res.criterion,
        "photos": [], "models": [], "points": [],
    }
    ch = res.chained
    if ch is None:
        return rec
    for j, ph in enumerate(res.photos):
        ang = angles_from_matrix(ch.rotations[j])
        row: dict[str, Any] = {"photo": ph, "X": ch.centres[j, 0], "Y": ch.centres[j, 1],
                               "Z": ch.centres[j, 2], "omega": ang[0] * f, "phi": ang[1] * f,
                               "kappa": ang[2] * f}
        if sd is not None:
            s = sd[k_models + 6 * j:k_models + 6 * j + 6]
            row.update({"sX": s[0], "sY": s[1], "sZ": s[2], "somega": s[3] * f,
                        "sphi": s[4] * f, "skappa": s[5] * f})
        rec["photos"].append(row)
    for k, (m, g) in enumerate(zip(res.models, res.geometry)):
        els = {}
        stdk = _model_std(res, k)
        for i, name in enumerate(TOTALS):
            fac = f if i >= 2 else 1.0
            els[name] = {"value": m.totals[i] * fac,
                         "std": None if stdk is None else stdk[i] * fac}
            if res.model_std_interior:  # its part from the interior orientation
                els[name]["std_interior"] = res.model_std_interior[k][i] * fac
        here = dict(zip(g.points, ch.per_model[k]))
        disc = []
        if k > 0:
            prev = dict(zip(res.geometry[k - 1].points, ch.per_model[k - 1]))
            for p in ch.transfer[k]:
                d = here[p] - prev[p]
                disc.append({"point": p, "dX": d[0], "dY": d[1], "dZ": d[2]})
        rec["models"].append({
            "left": g.left, "right": g.right, "n": m.n, "m0": m.m0, "bx": m.bx,
            "elements": els,
            "scale": {"value": ch.scales[k], "std": None if sd is None else sd[k]},
            "transfer_points": list(ch.transfer[k]), "discrepancies": disc,
            "rejected": [dict(r) for r in (res.rejected[k] if res.rejected else ())]})
    off = k_models + 6 * (k_models + 1)
    for i, p in enumerate(ch.points):
        row = {"point": p, "X": ch.xyz[i, 0], "Y": ch.xyz[i, 1], "Z": ch.xyz[i, 2]}
        if sd is not None:
            s = sd[off + 3 * i:off + 3 * i + 3]
            row.update({"sX": s[0], "sY": s[1], "sZ": s[2]})
        rec["points"].append(row)
    return rec


def _model_std(res: StripResult, k: int) -> np.ndarray | None:
    """The std of model k's own relative orientation (from the propagation's model block)."""
    if not res.model_std:
        return None
    return res.model_std[k]


def to_dict(res: StripResult, angle_unit: str = "rad", absolute: Any = None) -> dict[str, Any]:
    rec = encode(res, angle_unit)
    if absolute is not None:
        rec["absolute"] = absolute.to_dict(angle_unit=angle_unit)
    return clean(rec)
