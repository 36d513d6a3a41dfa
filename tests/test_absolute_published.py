"""Absolute orientation against a published worked example: B. A. Dewitt's 3DCONF
sample (Wolf & Dewitt, Elements of Photogrammetry; /work/shared/reference/README.md,
section 4), X = s M^T x + T with M = R3(kappa) R2(phi) R1(omega), unweighted.  Every
printed digit must come out with the default --angles object-to-model; a printed
value v with d decimals is matched when |computed - v| <= half a unit of its last
digit (conftest.printed)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import printed as matches
from conftest import run

from roorient.absolute.similarity import rotation_of, solve_similarity
from roorient.rotation import rotation_matrix

MODEL = {"a": (390.35, 499.63, 469.43), "b": (371.68, 630.84, 81.25),
         "c": (425.65, 419.07, 82.49), "d": (410.50, 438.31, 81.13),
         "e": (448.22, 295.83, 97.79), "f": (414.60, 709.39, 101.77)}
OBJECT = {"a": (607.54, 501.63, 469.09), "b": (589.98, 632.36, 82.81),
          "c": (643.65, 421.28, 83.50), "d": (628.58, 440.51, 82.27),
          "e": (666.27, 298.16, 98.29), "f": (632.59, 710.62, 103.01)}
TRANSFORM = {"1": (611.37, 498.98, 470.45), "2": (637.49, 323.67, 85.67),
             "3": (573.32, 401.51, 84.48), "4": (647.00, 373.97, 83.76),
             "5": (533.51, 285.01, 87.13)}
#: printed: (value, std) as typed, angles in degrees
PRINTED = {"scale": ("0.99674", "0.00051"), "omega": ("0.0540", "0.0295"),
           "phi": ("-0.1318", "0.0404"), "kappa": ("-0.0002", "0.0417"),
           "x": ("219.620", "0.442"), "y": ("3.687", "0.414"), "z": ("-0.060", "0.420")}
POINTS = {"1": ("827.919", "500.595", "470.725", "0.266", "0.246", "0.237"),
          "2": ("854.835", "326.217", "87.096", "0.204", "0.215", "0.207"),
          "3": ("790.878", "403.805", "85.836", "0.156", "0.166", "0.162"),
          "4": ("864.319", "376.355", "85.261", "0.187", "0.211", "0.204"),
          "5": ("751.191", "287.683", "88.276", "0.200", "0.176", "0.172")}
RESIDUALS = {"a": ("0.083", "-0.385", "0.112"), "e": ("-0.115", "0.298", "0.426")}


@pytest.fixture
def files(tmp_path):
    m = tmp_path / "model.csv"
    m.write_text("point,X,Y,Z\n" + "".join(
        f"{p},{x},{y},{z}\n" for p, (x, y, z) in {**MODEL, **TRANSFORM}.items()))
    c = tmp_path / "control.csv"
    c.write_text("point,X,Y,Z\n" + "".join(f"{p},{x},{y},{z}\n"
                                           for p, (x, y, z) in OBJECT.items()))
    return m, c


def _absolute(files, capsys, *extra):
    m, c = files
    code, out, err = run(["absolute", str(m), "--control", str(c), "--angle-unit", "deg",
                          "--format", "json", *extra], capsys)
    assert code == 0, err
    return json.loads(out)


def test_3dconf_sample_reproduces_every_printed_digit(files, capsys):
    rec = _absolute(files, capsys)
    assert rec["convention"]["angles"] == "object-to-model"
    got = {"scale": rec["scale"], **rec["rotation"], **rec["translation"]}
    for name, (value, std) in PRINTED.items():
        assert matches(got[name]["value"], value), (name, got[name]["value"], value)
        assert matches(got[name]["std"], std), (name, got[name]["std"], std)
    assert matches(rec["m0"], "0.24755")
    control = {r["point"]: r for r in rec["control"]}
    for p, printed in RESIDUALS.items():
        for a, v in zip("xyz", printed):
            assert matches(control[p]["v" + a], v), (p, a)
    pts = {r["point"]: r for r in rec["points"]}
    for p, printed in POINTS.items():
        for key, v in zip(("X", "Y", "Z", "sX", "sY", "sZ"), printed):
            assert matches(pts[p][key], v), (p, key, pts[p][key], v)


def test_model_to_object_gives_lichtis_matrix_the_transpose(files, capsys):
    """--angles model-to-object (Lichti's r_o = lambda R r_m + t with
    R = R3(K) R2(Phi) R1(Omega)) gives the angles of the transpose: the same R, the
    same transformed points; its angles differ to first order in sign only (kappa by
    the second-order omega phi).  The reference page prints no absolute orientation of
    Lichti's, so the check is the matrix identity and the first-order sign."""
    a = _absolute(files, capsys)
    b = _absolute(files, capsys, "--angles", "model-to-object")
    assert b["convention"]["angles"] == "model-to-object"
    ang_a = np.radians([a["rotation"][k]["value"] for k in ("omega", "phi", "kappa")])
    ang_b = np.radians([b["rotation"][k]["value"] for k in ("omega", "phi", "kappa")])
    assert np.allclose(rotation_matrix(*ang_b), rotation_matrix(*ang_a).T, atol=1e-12)
    assert np.allclose(ang_b[:2], -ang_a[:2], atol=1e-6)
    assert abs(ang_b[2] + ang_a[2]) < 3 * abs(ang_a[0] * ang_a[1])
    for p, q in zip(a["points"], b["points"]):
        assert np.allclose([p[k] for k in "XYZ"], [q[k] for k in "XYZ"], rtol=1e-12)
        assert np.allclose([p["s" + k] for k in "XYZ"], [q["s" + k] for k in "XYZ"],
                           rtol=1e-6)
    assert np.isclose(a["m0"], b["m0"], rtol=1e-9)


@pytest.mark.parametrize("angles", ["object-to-model", "model-to-object"])
def test_both_conventions_recover_a_known_similarity(angles):
    rng = np.random.default_rng(8)
    m = rng.uniform(-100, 100, (8, 3))
    truth = np.array([2.5, 0.3, -0.2, 2.0, 100.0, -50.0, 20.0])
    o = truth[0] * m @ rotation_of(truth[1:4], angles).T + truth[4:]
    sim = solve_similarity(tuple("ABCDEFGH"), m, o, np.ones((8, 3), bool), angles=angles)
    assert np.allclose(sim.params, truth, rtol=1e-9, atol=1e-9)
    assert sim.angles == angles
