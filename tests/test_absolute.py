"""Absolute orientation (7-parameter similarity): exact recovery, Monte Carlo of the std,
blunder detection, configurations refused in words, the CLI and its record."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
from conftest import run

from roorient.absolute.result import record_schema
from roorient.absolute.similarity import solve_similarity, transform
from roorient.errors import InputError, ModelError
from roorient.io.ground import read_control
from roorient.rotation import rotation_matrix

TRUE = np.array([37.5, np.radians(4.0), np.radians(-6.5), np.radians(33.0), 5123.4, -2210.7,
                 812.3])


def model_points(n=10, seed=1):
    rng = np.random.default_rng(seed)
    m = np.column_stack([rng.uniform(-10, 100, n), rng.uniform(-90, 90, n),
                         rng.uniform(-165, -140, n)])
    return tuple(f"C{i}" for i in range(n)), m


def test_transform_is_the_issue_formula():
    """Default (object-to-model, Wolf & Dewitt / 3DCONF): X = s M^T x + T with
    M = R3(kappa) R2(phi) R1(omega); model-to-object (Lichti): r_o = s R r_m + t with R
    that matrix itself."""
    _, m = model_points(3)
    r = rotation_matrix(*TRUE[1:4])  # R3(kappa) R2(phi) R1(omega) of roorient.rotation
    lichti = TRUE[0] * (r @ m.T).T + TRUE[4:]
    textbook = TRUE[0] * (r.T @ m.T).T + TRUE[4:]
    assert np.allclose(transform(TRUE, m), textbook, rtol=0, atol=1e-9)
    assert np.allclose(transform(TRUE, m, "model-to-object"), lichti, rtol=0, atol=1e-9)


@pytest.mark.parametrize("layout", ["full", "mixed", "minimal"])
def test_noise_free_recovery(layout):
    pts, m = model_points()
    o = transform(TRUE, m)
    used = np.ones_like(m, bool)
    if layout == "mixed":  # two full points, horizontal and vertical ones
        used[2:6, 2] = False
        used[6:, :2] = False
    if layout == "minimal":  # exactly 7 coordinates: 2 X,Y points and 3 heights
        used[:] = False
        used[:2, :2] = True
        used[2:5, 2] = True
    sim = solve_similarity(pts, m, o, used)
    assert np.allclose(sim.params[0], TRUE[0], rtol=1e-9)
    assert np.allclose(sim.params[1:4], TRUE[1:4], rtol=0, atol=1e-9)
    assert np.allclose(sim.params[4:], TRUE[4:], rtol=1e-12, atol=1e-9 * 5000)
    assert np.abs(sim.v[used]).max() < 1e-9


def test_monte_carlo_std_matches_spread():
    """Predicted std (a priori sigma0 = 1, sigmas given) against the spread of 600 runs:
    within 10 % (the relative standard error of a std from 600 runs is 2.9 %)."""
    pts, m = model_points(8, seed=4)
    o = transform(TRUE, m)
    sig = np.column_stack([np.full(8, 0.05), np.full(8, 0.08), np.full(8, 0.12)])
    used = np.ones_like(m, bool)
    used[5, :2] = False  # one vertical point
    rng = np.random.default_rng(20261215)
    est, pred = [], None
    for _ in range(600):
        sim = solve_similarity(pts, m, o + rng.normal(0, 1, o.shape) * sig, used, sig,
                               sigma0=1.0)
        est.append(sim.params)
        pred = sim.std
    spread = np.std(np.array(est), axis=0, ddof=1)
    assert pred is not None
    assert np.all(np.abs(spread / pred - 1) < 0.10), spread / pred


def test_a_blunder_in_one_coordinate_is_flagged():
    pts, m = model_points(10, seed=2)
    rng = np.random.default_rng(7)
    o = transform(TRUE, m) + rng.normal(0, 0.05, m.shape)
    o[3, 2] += 0.5  # 10 sigma in Z of C3
    sig = np.full(m.shape, 0.05)
    sim = solve_similarity(pts, m, o, np.ones_like(m, bool), sig, sigma0=1.0)
    # flagged and the largest test value (a blunder also raises correlated neighbours' w)
    assert sim.obs_stats.largest == 3 * 3 + 2 and sim.obs_stats.outlier[3 * 3 + 2]
    assert abs(sim.obs_stats.blunder[3 * 3 + 2] - 0.5) < 0.15
    assert sim.global_test is not None and not sim.global_test.passed
    clean = o.copy()
    clean[3, 2] -= 0.5
    ok = solve_similarity(pts, m, clean, np.ones_like(m, bool), sig, sigma0=1.0)
    assert not ok.obs_stats.outlier.any()


def test_too_few_coordinates_and_one_line():
    pts, m = model_points(4)
    o = transform(TRUE, m)
    used = np.zeros_like(m, bool)
    used[:2] = True  # 6 coordinates
    with pytest.raises(ModelError, match="expected at least 7"):
        solve_similarity(pts, m, o, used)
    line = np.column_stack([np.linspace(0, 90, 4), np.linspace(0, 30, 4), np.full(4, -150.0)])
    with pytest.raises(ModelError, match="on one line"):
        solve_similarity(pts, line, transform(TRUE, line), np.ones_like(line, bool))


def test_control_reader_roles_and_errors(tmp_path):
    f = tmp_path / "c.csv"
    f.write_text("point,X,Y,Z,role\nA,1,2,3,\nB,4,5,6,check\nC,7,8,9,Vertical\n")
    t = read_control(str(f))
    assert t.roles == ("control", "check", "vertical") and t.sigma is None
    f.write_text("point,X,Y,Z,role\nA,1,2,3,ground\n")
    with pytest.raises(InputError) as exc:
        read_control(str(f))
    assert str(exc.value).startswith(f"{f}:2: role is 'ground'; expected one of")
    f.write_text("point,X,Y,Z,sx\nA,1,2,3,0.1\n")
    with pytest.raises(InputError, match="expected all of sx, sy, sz or none"):
        read_control(str(f))


def _files(tmp_path, blunder=0.0):
    pts, m = model_points(9, seed=5)
    rng = np.random.default_rng(11)
    o = transform(TRUE, m) + rng.normal(0, 0.02, m.shape)
    o[4, 0] += blunder
    model = tmp_path / "model.csv"
    model.write_text("point,X,Y,Z\n" + "".join(f"{p},{float(a)!r},{float(b)!r},{float(c)!r}\n"
                                               for p, (a, b, c) in zip(pts, m)))
    roles = ["control"] * 6 + ["horizontal", "vertical", "check"]
    ctl = tmp_path / "control.csv"
    ctl.write_text("# unit: m\npoint,X,Y,Z,sx,sy,sz,role\n" + "".join(
        f"{p},{float(a)!r},{float(b)!r},{float(c)!r},0.02,0.02,0.02,{r}\n"
        for p, (a, b, c), r in zip(pts, o, roles)))
    return model, ctl


def test_cli_record_is_valid_and_recovers(tmp_path, capsys):
    model, ctl = _files(tmp_path)
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--sigma0", "1",
                          "--format", "json", "--angle-unit", "deg"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    jsonschema.validate(rec, record_schema())
    assert rec["schema"] == "roorient/absolute/1" and rec["n_observations"] == 6 * 3 + 2 + 1
    assert abs(rec["scale"]["value"] - TRUE[0]) < 5 * rec["scale"]["std"]
    assert abs(rec["rotation"]["kappa"]["value"] - 33.0) < 5 * rec["rotation"]["kappa"]["std"]
    assert [c["point"] for c in rec["check"]] == ["C8"]
    assert rec["statistics"]["global_test"]["passed"] and not rec["statistics"]["outliers"]
    assert len(rec["correlation"]) == 7 and rec["units"]["length"] == "m"


def test_cli_flags_a_blunder_and_refuses_too_little_control(tmp_path, capsys):
    model, ctl = _files(tmp_path, blunder=0.5)
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--sigma0", "1",
                          "--format", "json"], capsys)
    assert code == 0, err
    st = json.loads(out)["statistics"]
    assert (st["largest"]["point"], st["largest"]["coordinate"]) == ("C4", "X")
    assert ("C4", "X") in [(o["point"], o["coordinate"]) for o in st["outliers"]]
    lines = ctl.read_text().splitlines()
    ctl.write_text("\n".join(lines[:4]) + "\n")  # two control points: 6 coordinates
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 1 and out == ""
    assert "expected at least 7" in err and "Traceback" not in err


def test_cameras_of_an_orient_record_reproject_in_object_space(tmp_path, capsys):
    """The object-space photos (M_o = M_m R^T, C_o = scale R C_m + t) see the object
    points where the pair's images have them: the convention holds end to end."""
    from roorient.absolute.result import orient_absolute
    from roorient.io.model_input import read_model
    from roorient.relative.iterate import orient, project_pair
    from roorient.rotation import rotation_matrix as rot

    rng = np.random.default_rng(3)
    n = 12
    X, Y = rng.uniform(0, 90, n), rng.uniform(-80, 80, n)
    Z = -152 + rng.uniform(-15, 15, n)
    totals = np.array([2.0, -1.5, *np.radians([2.0, -1.0, 3.0])])
    x1, y1, x2, y2 = project_pair(X, Y, Z, focal=152.0, bx=90.0, totals=totals)
    rec = orient(x1, y1, x2, y2, focal=152.0, bx=90.0,
                 points=[f"C{i}" for i in range(n)]).to_dict()
    f = tmp_path / "pair.json"
    f.write_text(json.dumps(rec))
    model = read_model(str(f))
    o = transform(TRUE, model.xyz)
    ctl = tmp_path / "c.csv"
    ctl.write_text("point,X,Y,Z\n" + "".join(f"{p},{float(a)!r},{float(b)!r},{float(c)!r}\n"
                                             for p, (a, b, c) in zip(model.points, o)))
    res = orient_absolute(model, read_control(str(ctl)))
    assert np.allclose(res.sim.params, TRUE, rtol=1e-9, atol=1e-9)
    for (name, c, ang), (xs, ys) in zip(res.photos(), ((x1, y1), (x2, y2))):
        u = (res.object_points - c) @ rot(*ang).T
        assert np.allclose(-152.0 * u[:, 0] / u[:, 2], xs, atol=1e-9), name
        assert np.allclose(-152.0 * u[:, 1] / u[:, 2], ys, atol=1e-9), name
