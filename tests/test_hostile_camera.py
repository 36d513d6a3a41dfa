"""Issue 21, section 2: hostile cameras, marks and the messages of interior, refine,
design --strip and orient (H2, H3, M1, M3 and the lower items).  Each test failed
before its fix: an ``ok`` for fiducials on one line, ``-inf`` written with exit 0, exit
70 with a traceback, or a message that blamed the wrong thing."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import SAMPLES, parse_jsonl, run

from roorient.errors import InputError, ModelError
from roorient.interior.refine import refine
from roorient.interior.transform import fit_interior
from roorient.io.camera import Camera, read_camera

RAW = SAMPLES / "raw"
CAMERA = (RAW / "camera.yaml").read_text()
MARKS = (RAW / "marks.csv").read_text()


def camera(tmp_path, old: str, new: str, name: str = "cam.yaml"):
    """The sample camera with one text replaced (the line numbers stay)."""
    assert old in CAMERA
    p = tmp_path / name
    p.write_text(CAMERA.replace(old, new))
    return p


def line_of(text: str, old: str) -> int:
    return CAMERA[:CAMERA.index(old)].count("\n") + 1


# --------------------------------------------------------------- H2 / M1: geometry

def test_calibrated_fiducials_on_one_line_fail_the_photo_naming_them(tmp_path, capsys):
    """H2: interior said ok (non-orthogonality 90 deg, c, d ~ 1e-16) for these."""
    text = "focal: 152\nfiducials:\n" + "".join(
        f'  "{i}": [{-110 + 30 * i}, 0.0]\n' for i in range(1, 9))
    (tmp_path / "line.yaml").write_text(text)
    code, out, err = run(["interior", str(RAW / "marks.csv"), "--camera",
                          str(tmp_path / "line.yaml"), "--format", "jsonl"], capsys)
    assert code == 1
    recs = parse_jsonl(out)
    assert [r["status"] for r in recs] == ["failed", "failed"]
    msg = recs[0]["error"]
    assert "the calibrated fiducials 1, 2, 3, 4, 5, 6, 7, 8 (lines 3-10)" in msg
    assert "line.yaml" in msg and "lie on one line" in msg and "affine" in msg
    assert "Traceback" not in err


def _marks(tmp_path, rows):
    p = tmp_path / "m.csv"
    p.write_text("photo,fiducial,x,y\n" + "".join(f"L,{i + 1},{u},{v}\n"
                                                  for i, (u, v) in enumerate(rows)))
    return p


@pytest.mark.parametrize("rows, words", [
    ([(100 * i, 50 * i) for i in range(1, 9)], "lie on one line"),
    ([(7.5, 7.5)] * 8, "all lie at one place (7.5, 7.5)"),
])
@pytest.mark.parametrize("command", ["interior", "refine", "orient", "strip"])
def test_measured_marks_that_cannot_determine_the_transform(tmp_path, capsys, rows, words,
                                                            command):
    """M1: LinAlgError: Singular matrix, exit 70, in interior, refine, orient, strip."""
    marks = _marks(tmp_path, rows)
    args = ([command, str(marks)] if command == "interior" else
            [command, str(RAW / "obs.csv"), "--marks", str(marks)])
    code, out, err = run([*args, "--camera", str(RAW / "camera.yaml"), "--format", "csv"],
                         capsys)
    assert code == 1, err
    assert "internal error" not in err and "Singular" not in err
    assert f"photo 'L': the measured marks of fiducials 1, 2, 3, 4, 5, 6, 7, 8 (lines 2-9) " \
           f"{words}" in err


def test_similarity_takes_marks_on_one_line_but_not_at_one_place():
    u = np.array([0.0, 100.0, 200.0])
    fit = fit_interior(u, 0 * u, 0.02 * u, 0 * u, transform="similarity")
    assert fit.params[0] == pytest.approx(0.02, rel=1e-9)
    with pytest.raises(ModelError, match="all lie at one place"):
        fit_interior(0 * u + 3, 0 * u, 0.02 * u, 0 * u, transform="similarity")


def test_projective_from_four_marks_three_on_a_line_is_refused_in_words():
    """Spread in two directions, yet the projective normal matrix is singular: was
    numpy's LinAlgError (exit 70)."""
    u, v = np.array([0.0, 100.0, 200.0, 50.0]), np.array([0.0, 0.0, 0.0, 100.0])
    with pytest.raises(ModelError, match="do not determine the projective transform"):
        fit_interior(u, v, 0.02 * u + 1, 0.02 * v - 2, transform="projective")


# --------------------------------------------------------------- H3 / M1: camera ranges

@pytest.mark.parametrize("old, new, key", [
    ("focal: 152.1", "focal: 1e-300", "'focal' is 1e-300 mm"),
    ("focal: 152.1", "focal: 1e308", "'focal' is 1e+308 mm"),
    ("focal: 152.1", "focal: 0.5", "'focal' is 0.5 mm"),
    ("focal: 152.1", "focal: 0.1521", "1 to 2000 mm (in metres? 0.1521 m is 152.1 mm)"),
    ("focal: 152.1", "focal: 2500", "'focal' is 2500 mm"),
    ("p1: 2.0e-07", "p1: 1.0e+307", "'p1' gives a correction of more than 1e308 times"),
    ("p2: -1.5e-07", "p2: -1.0e-03", "'p2' gives a correction of"),
    ("k: [-4.0e-05", "k: [1e300", "'k' gives a correction of 1e+300 times the radius"),
    ("k: [-4.0e-05, 6.0e-09", "k: [-4.0e-05, 6.0e-06", "'k' gives a correction of"),
    ("k: [-4.0e-05, 6.0e-09, -2.0e-13, 0.0e+00]", "table: [[1e-300, 1e-3], [2e-300, 2e-3]]",
     "'table' has dr = 0.001 mm at r = 1e-300 mm"),
    ("k: [-4.0e-05, 6.0e-09, -2.0e-13, 0.0e+00]", "table: [[1e-300, 0], [2e-300, 1e-301]]",
     "'table' gives a correction of 10 % of the radius"),
    ("flying_height: 3000", "flying_height: 1e300", "'flying_height' is 1e+300 m"),
    ("flying_height: 3000", "flying_height: 1e308", "'flying_height' is 1e+308 m"),
    ("terrain_height: 400", "terrain_height: -1e200", "'terrain_height' is -1e+200 m"),
    ("refraction: {flying_height: 3000", "earth_curvature: {flying_height: 1e300",
     "'flying_height' is 1e+300 m"),
    ('"1": [-110.000, 0.000]', '"1": [-1e300, 0.000]', "'fiducial 1' is at (-1e+300, 0) mm"),
    ("principal_point: [0.012, -0.008]", "principal_point: [1e300, -0.008]",
     "'principal_point' (1e+300, -0.008) mm lies outside the format"),
    ("focal: 152.1", "focal: 152.1\nfiducial_sigma: 1e-300", "'fiducial_sigma' is 1e-300 mm"),
    ("focal: 152.1", "focal: 152.1\nname: [a, b]", "'name' is a list of 2"),
])
def test_implausible_camera_values_name_the_key_and_file_line(tmp_path, old, new, key):
    """H3: refine wrote -inf or 1e301 with exit 0; M1: OverflowError, exit 70."""
    p = camera(tmp_path, old, new)
    with pytest.raises(InputError) as e:
        read_camera(p)
    text = str(e.value)
    assert key in text
    assert re.match(rf"{re.escape(str(p))}:\d+: ", text), text
    assert "\n" not in text


def test_the_key_named_is_on_the_line_named(tmp_path):
    p = camera(tmp_path, "p1: 2.0e-07", "p1: 1.0e-02")
    with pytest.raises(InputError) as e:
        read_camera(p)
    assert e.value.line == line_of(CAMERA, "decentering:")
    p = camera(tmp_path, "terrain_height: 400", "terrain_height: -1e200", "b.yaml")
    with pytest.raises(InputError) as e:
        read_camera(p)
    assert e.value.line == line_of(CAMERA, "refraction:")


def test_the_ranges_bound_the_corrections_refine_computes(tmp_path):
    """The ranges are bounds on the very corrections of roorient.interior.refine: for
    random cameras that pass, every correction at any point of the format stays within
    5 % of its radius (seeded)."""
    import yaml

    from roorient.io.camera import MAX_CORRECTION, format_radius

    rng = np.random.default_rng(20261218)
    passed = 0
    path = tmp_path / "random.yaml"
    for _ in range(300):
        c = float(rng.uniform(20, 400))
        half = float(rng.uniform(10, 150))
        k = [float(rng.normal(0, 10.0 ** -rng.uniform(1, 5)) / half ** (2 * i))
             for i in range(4)]
        p1, p2 = (float(v) for v in rng.normal(0, 10.0 ** -rng.uniform(1, 4), 2) / half)
        h_ter = float(rng.uniform(-500, 3000))
        h_fly = h_ter + float(rng.uniform(100, 20000))
        path.write_text(yaml.safe_dump({
            "focal": c, "fiducials": {"1": [-half, 0.0], "2": [0.0, half]},
            "radial": {"k": k}, "decentering": {"p1": p1, "p2": p2},
            "refraction": {"flying_height": h_fly, "terrain_height": h_ter},
            "earth_curvature": True}))
        try:
            cam = read_camera(path)
        except InputError:
            continue
        passed += 1
        big = format_radius(cam)
        assert big == pytest.approx(np.hypot(half, half), rel=1e-12)
        rr = big * np.sqrt(rng.uniform(0.0001, 1.0, 200))
        t = rng.uniform(0, 2 * np.pi, 200)
        out = refine(cam, rr * np.cos(t), rr * np.sin(t))
        for name, (dx, dy) in out.corrections.items():
            share = np.hypot(dx, dy) / rr
            assert np.all(share <= MAX_CORRECTION * (1 + 1e-9)), name
    assert 30 < passed < 270, passed  # both sides of the ranges were tried


def test_refine_refuses_a_bad_camera_before_touching_the_output(tmp_path, capsys):
    """H3: refine replaced the -o file with -inf coordinates and exit 0."""
    p = camera(tmp_path, "focal: 152.1", "focal: 1e-300")
    target = tmp_path / "old.csv"
    target.write_text("keep me\n")
    code, out, err = run(["refine", str(RAW / "obs.csv"), "--camera", str(p), "--marks",
                          str(RAW / "marks.csv"), "-o", str(target)], capsys)
    assert code == 2 and out == ""
    assert target.read_text() == "keep me\n"
    assert "'focal' is 1e-300 mm" in err


@pytest.mark.parametrize("old, new", [("focal: 152.1", "focal: 1e308"),
                                      ("flying_height: 3000", "flying_height: 1e308"),
                                      ("terrain_height: 400", "terrain_height: -1e200"),
                                      ("p1: 2.0e-07", "p1: 1.0e+307")])
def test_refine_json_writes_nothing_partial(tmp_path, capsys, old, new):
    """M1: OverflowError (exit 70), or a partial JSON document on stdout."""
    p = camera(tmp_path, old, new)
    code, out, err = run(["refine", str(RAW / "obs.csv"), "--camera", str(p), "--format",
                          "json"], capsys)
    assert code == 2 and out == ""
    assert "internal error" not in err and len(err.strip().splitlines()) == 1


def test_a_refinement_that_is_not_finite_is_refused_naming_the_point():
    """The one finite-or-refuse guard of the raw chain: a camera made in code (no
    reader's ranges) whose decentering overflows."""
    from roorient.interior.raw import refine_photos
    from roorient.io.observations import read_observations

    photos = list(read_observations(RAW / "obs.csv").photos)
    with np.errstate(all="ignore"), pytest.raises(InputError) as e:
        refine_photos(Camera(focal=150.0, decentering=(1e307, 0.0)), photos)
    assert "photo 'L': the decentering correction of point 'P01'" in str(e.value)
    assert e.value.line == 4 and "not finite" in str(e.value)


def test_orient_with_a_tiny_camera_focal_names_the_focal(tmp_path, capsys):
    """M3: a tiny focal said 'no parallax' (its -inf coordinates had none)."""
    p = camera(tmp_path, "focal: 152.1", "focal: 1e-300")
    code, out, err = run(["orient", str(RAW / "obs.csv"), "--camera", str(p), "--marks",
                          str(RAW / "marks.csv"), "--format", "json"], capsys)
    assert code == 2 and out == ""
    assert "'focal' is 1e-300 mm" in err and "parallax" not in err


def test_the_sample_cameras_pass_their_ranges():
    from roorient.io.camera import format_radius

    cam = read_camera(RAW / "camera.yaml")
    assert format_radius(cam) == pytest.approx(np.hypot(110.0, 110.0), rel=1e-12)
    assert cam.name == "camera"


def test_the_radial_table_says_which_radius_is_wrong(tmp_path):
    p = tmp_path / "t.yaml"
    p.write_text("focal: 150\nradial:\n  table: [[0, 0], [2, 1e-3]]\n")
    with pytest.raises(InputError) as e:
        read_camera(p)
    assert "'table' starts at radius 0; expected" in str(e.value)
    assert "after 0" not in str(e.value)


# --------------------------------------------------------------- M3: orient, design

@pytest.mark.parametrize("command, sample", [("orient", "orient_pair.csv"),
                                             ("strip", "strip.csv")])
@pytest.mark.parametrize("flag", ["--bx", "--focal"])
def test_a_base_or_focal_of_1e308_is_refused_as_such(capsys, command, sample, flag):
    """M3: orient --bx 1e308 said 'the rays ... are parallel'."""
    code, out, err = run([command, str(SAMPLES / sample), flag, "1e308", "--format", "json"],
                         capsys)
    assert code == 2 and out == ""
    assert f"'{flag}'" in err and "a positive length up to 1e+12" in err
    assert "parallel" not in err


def test_design_strip_of_a_file_takes_its_base(tmp_path, capsys):
    """M3: 'no base; give --base', then '--base cannot be used with --strip'."""
    f = tmp_path / "lay.csv"
    f.write_text("point,x,y,z\nA,0,0,152\nB,90,0,152\nC,0,80,152\nD,90,80,152\n"
                 "E,0,-80,152\nF,90,-80,152\n")
    code, out, err = run(["design", str(f), "--strip", "3", "--format", "json"], capsys)
    assert code == 2 and "give --base" in err
    code, out, err = run(["design", str(f), "--strip", "3", "--base", "90", "--format",
                          "json"], capsys)
    assert code == 0, err
    assert json.loads(out)["models"] == 3
    code, out, err = run(["design", "--strip", "3", "--base", "90"], capsys)
    assert code == 2 and "--base cannot be used with --strip over --layout 20" in err


def test_design_strip_std_are_proportional_to_any_sigma0(capsys):
    """M3: --sigma0 1e-300 was blamed on --strip ('coordinates or weights overflow')."""
    docs = {}
    for s0 in ("1", "1e-300", "0.005"):
        code, out, err = run(["design", "--strip", "3", "--sigma0", s0, "--format", "json"],
                             capsys)
        assert code == 0, err
        docs[s0] = json.loads(out)
    for s0 in ("1e-300", "0.005"):
        for a, b in zip(docs["1"]["photos"], docs[s0]["photos"]):
            for key in ("sX", "sY", "sZ", "somega", "sphi", "skappa", "points_sZ"):
                assert b[key] == pytest.approx(a[key] * float(s0), rel=1e-9, abs=0.0)


def test_design_strip_names_the_files_points_and_no_invented_lines():
    from roorient.design.layouts import Layout
    from roorient.design.strip_growth import strip_observations

    x = np.array([0.0, 90.0, 0.0, 90.0, 0.0, 90.0])
    y = np.array([0.0, 0.0, 80.0, 80.0, -80.0, -80.0])
    lay = Layout("lay", x, y, np.full(6, 152.0), 90.0, tuple("ABCDEF"))
    obs, _ = strip_observations(lay, 2, 1.0)
    assert {"A", "F", "B+1", "F+1"} <= set(obs.points)
    assert not any(p.startswith("P0") for p in obs.points)
    assert obs.lines == ()


def test_design_strip_messages_for_a_grid_and_a_line(tmp_path, capsys):
    """'(lines 0-3)' for a generated grid; 'y = 0 unspecified ... -0' for a line."""
    code, out, err = run(["design", "--grid", "2,2", "--strip", "3"], capsys)
    assert code == 1 and "has 4 points" in err
    assert "(lines" not in err and "Invalid value for --strip" not in err
    f = tmp_path / "line.csv"
    f.write_text("point,x,y,z\n" + "".join(f"{c},{x},0,152\n" for c, x in
                                           zip("ABCDEF", (0, 90, 45, 30, 60, 10))))
    code, out, err = run(["design", str(f), "--strip", "3", "--base", "90"], capsys)
    assert code == 1 and "on one line along the base (y = 0;" in err
    assert "unspecified" not in err and "-0 " not in err


# --------------------------------------------------------------- lower

def test_zero_redundancy_says_f_0_not_n_5(tmp_path, capsys):
    m = tmp_path / "m3.csv"
    m.write_text("".join(MARKS.splitlines(keepends=True)[:4]))
    code, out, err = run(["interior", str(m), "--camera", str(RAW / "camera.yaml"),
                          "--format", "table"], capsys)
    assert code == 0, err
    assert "N = 5" not in out and "no redundancy (f = 0" in out and "no test" in out


def test_orient_with_f_0_says_no_test(capsys):
    lines = (SAMPLES / "orient_pair.csv").read_text().splitlines(keepends=True)
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "p5.csv"
        p.write_text("".join(lines[:11]))
        code, out, err = run(["orient", str(p), "--format", "table"], capsys)
    assert code == 0, err
    assert "outliers: no test (f = 0)" in out and "outliers: none" not in out


def test_absolute_with_f_0_says_no_test(tmp_path, capsys):
    code, out, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--format", "json"],
                         capsys)
    assert code == 0, err
    (tmp_path / "rec.json").write_text(out)
    rows = (SAMPLES / "strips" / "orient_pair-control.csv").read_text().splitlines()
    head = [r for r in rows if r.startswith("#") or r.startswith("point")]
    data = [r for r in rows if r and not r.startswith(("#", "point"))][:3]
    data[2] = data[2].rsplit(",", 1)[0] + ",vertical"
    (tmp_path / "ctl.csv").write_text("\n".join(head + data) + "\n")
    code, out, err = run(["absolute", str(tmp_path / "rec.json"), "--control",
                          str(tmp_path / "ctl.csv"), "--format", "table"], capsys)
    assert code == 0, err
    assert "redundancy 0" in out
    assert "outliers: no test (f = 0)" in out and "no outlier" not in out


def test_a_header_only_marks_file_says_it_has_no_rows(tmp_path, capsys):
    m = tmp_path / "m0.csv"
    m.write_text("photo,fiducial,x,y\n")
    code, out, err = run(["interior", str(m), "--camera", str(RAW / "camera.yaml")], capsys)
    assert code == 2
    assert "no data rows" in err and "at least 5" not in err
