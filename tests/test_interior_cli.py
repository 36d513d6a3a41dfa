"""``roorient interior`` and ``roorient refine``: formats, schema, and every error as one
line naming file and line, with the documented exit code."""

from __future__ import annotations

import json

import jsonschema
import pytest
from conftest import parse_jsonl, printed, run

from roorient.interior.record import record_schema

CAMERA = """\
focal: 152.058
principal_point: [-0.001, 0.002]
fiducials:
  "1": [-110.022, -0.255]
  "2": [0.256, -110.021]
  "3": [-0.254, 110.024]
  "4": [110.015, 0.258]
radial:
  table: [[10, 0.000], [20, -0.004], [30, -0.005], [40, -0.006], [50, -0.003]]
"""
MARKS = """\
photo,fiducial,x,y
nb,1,227.5,2038.5
nb,2,2062.5,205.5
nb,3,2061.5,3873.5
nb,4,3895.5,2041.5
"""


@pytest.fixture
def files(tmp_path):
    (tmp_path / "cam.yaml").write_text(CAMERA)
    (tmp_path / "marks.csv").write_text(MARKS)
    (tmp_path / "obs.csv").write_text("photo,point,x,y\nnb,a,1000,1000\nnb,b,3000,2500\n")
    return tmp_path


def test_interior_json_is_valid_and_reproduces_noobeed(files, capsys):
    code, out, err = run(["interior", str(files / "marks.csv"), "--camera",
                          str(files / "cam.yaml"), "--format", "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["schema"] == "roorient/interior/1"
    (rec,) = doc["photos"]
    jsonschema.validate(rec, record_schema())
    assert printed(rec['parameters']['a']['value'], "0.059988375432533")
    assert printed(rec['parameters']['ty']['value'], "-122.551")


def test_interior_csv_and_table(files, capsys):
    code, out, _ = run(["interior", str(files / "marks.csv"), "--camera",
                        str(files / "cam.yaml"), "--format", "csv"], capsys)
    assert code == 0
    head, row = out.splitlines()
    assert head.startswith("photo,status,transform,n,redundancy,a,a_std,b")
    assert row.split(",")[:5] == ["nb", "ok", "affine", "4", "2"]
    assert printed(float(row.split(",")[5]), "0.0599883754")
    code, out, _ = run(["interior", str(files / "marks.csv"), "--camera",
                        str(files / "cam.yaml"), "--format", "table"], capsys)
    assert code == 0 and "photo nb" in out and "residuals" in out


@pytest.mark.parametrize("marks, line, words", [
    ("photo,fiducial,x,y\nA,1,1,2\nA,2,3,4\n", 2,
     "photo 'A' has 2 fiducials; the affine transform (6 parameters) needs at least 3"),
    ("photo,fiducial,x,y\nA,1,1,2\nA,7,3,4\nA,3,5,5\n", 3,
     "photo 'A': fiducial '7' is not in the camera file"),
    ("photo,fiducial,x,y\nA,1,1,2\nA,1,3,4\nA,3,5,5\n", 3, "point '1' appears twice"),
    ("photo,fiducial,x,y\nA,1,1,2\nA,2,3,x\nA,3,5,5\n", 3, "expected a number"),
])
def test_bad_marks_fail_their_photo_with_exit_1(files, capsys, marks, line, words):
    (files / "bad.csv").write_text(marks)
    code, out, err = run(["interior", str(files / "bad.csv"), "--camera",
                          str(files / "cam.yaml"), "--format", "jsonl"], capsys)
    assert code == 1
    (msg,) = err.strip().splitlines()
    assert msg.startswith(f"roorient: error: {files / 'bad.csv'}:{line}: ")
    assert words in msg
    (rec,) = parse_jsonl(out)  # the photo's failed record, with the same message
    assert rec["status"] == "failed" and rec["line"] == line and words in rec["error"]
    target = files / "old.jsonl"
    target.write_text("old\n")
    code, _, _ = run(["interior", str(files / "bad.csv"), "--camera", str(files / "cam.yaml"),
                      "-o", str(target)], capsys)
    assert code == 1 and target.read_text() == "old\n"  # nothing succeeded: kept


def test_projective_needs_four(files, capsys):
    (files / "three.csv").write_text("photo,fiducial,x,y\nA,1,1,2\nA,2,3,4\nA,3,5,5\n")
    code, _, err = run(["interior", str(files / "three.csv"), "--camera",
                        str(files / "cam.yaml"), "--transform", "projective"], capsys)
    assert code == 1 and "needs at least 4" in err


@pytest.mark.parametrize("args, code, words", [
    (["interior", "{marks}"], 2, "--camera is required"),
    (["interior", "{marks}", "--camera", "{dir}/nope.yaml"], 2, "nope.yaml: no such file"),
    (["interior", "{dir}/nope.csv", "--camera", "{cam}"], 2, "nope.csv"),
    (["interior", "{marks}", "--camera", "{cam}", "--transform", "cubic"], 2, "cubic"),
    (["refine", "{obs}", "--camera", "{cam}", "--transform", "affine"], 2,
     "--transform cannot be used"),
])
def test_usage_and_unreadable_input_exit_2(files, capsys, args, code, words):
    subst = {"marks": str(files / "marks.csv"), "cam": str(files / "cam.yaml"),
             "obs": str(files / "obs.csv"), "dir": str(files)}
    got, _, err = run([a.format(**subst) for a in args], capsys)
    assert got == code
    assert words in err and len(err.strip().splitlines()) == 1


def test_bad_camera_file_is_one_line_with_file_and_line(files, capsys):
    (files / "bad.yaml").write_text("focal: 152\nfiducials:\n  '1': [1, 2, 3]\n")
    code, _, err = run(["interior", str(files / "marks.csv"), "--camera",
                        str(files / "bad.yaml")], capsys)
    assert code == 2
    assert err.strip() == (f"roorient: error: {files / 'bad.yaml'}:3: 'fiducial 1' is a list "
                           "of 3; expected [x, y] in mm")


def test_refine_rows_and_a_photo_missing_from_the_marks(files, capsys):
    code, out, err = run(["refine", str(files / "obs.csv"), "--camera", str(files / "cam.yaml"),
                          "--marks", str(files / "marks.csv"), "--format", "csv"], capsys)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == ("photo,point,x_fiducial,y_fiducial,dx_radial,dy_radial,dx_decentering,"
                        "dy_decentering,dx_refraction,dy_refraction,dx_curvature,dy_curvature,"
                        "x,y")
    assert len(lines) == 3
    (files / "obs2.csv").write_text("photo,point,x,y\nnb,a,1000,1000\nzz,c,1,1\n")
    code, out, err = run(["refine", str(files / "obs2.csv"), "--camera",
                          str(files / "cam.yaml"), "--marks", str(files / "marks.csv")], capsys)
    assert code == 2 and out == ""
    assert err.strip().startswith(f"roorient: error: {files / 'obs2.csv'}:3: photo 'zz' has no "
                                  f"marks in {files / 'marks.csv'}")


def test_refine_without_marks_takes_fiducial_coordinates(files, capsys):
    (files / "mm.csv").write_text("photo,point,x,y\nP,a,30.001,40.002\n")
    (files / "c.yaml").write_text("focal: 150\nprincipal_point: [0.001, 0.002]\nradial:\n"
                                  "  k: [1.0e-4, 1.0e-8, 0, 0]\n")
    code, out, err = run(["refine", str(files / "mm.csv"), "--camera", str(files / "c.yaml"),
                          "--format", "jsonl"], capsys)
    assert code == 0, err
    (row,) = parse_jsonl(out)
    assert row["schema"] == "roorient/refine/1"
    # r = 50: δr = 0.00625, Δx = -30 * 0.00625 / 50 = -0.00375
    assert row["dx_radial"] == pytest.approx(-0.00375, rel=1e-9)
    assert row["x"] == pytest.approx(30.0 - 0.00375, rel=1e-12)
    jsonschema.validate(row, json.loads(
        (__import__("pathlib").Path(__file__).parents[1] / "roorient/schemas/refine-record.json")
        .read_text()))


def test_refine_stops_on_a_photo_whose_interior_orientation_fails(files, capsys):
    (files / "m2.csv").write_text("photo,fiducial,x,y\nnb,1,227.5,2038.5\nnb,2,2062.5,205.5\n")
    code, out, err = run(["refine", str(files / "obs.csv"), "--camera", str(files / "cam.yaml"),
                          "--marks", str(files / "m2.csv")], capsys)
    assert code == 1 and out == ""
    assert err.strip() == (f"roorient: error: {files / 'm2.csv'}:2: photo 'nb' has 2 fiducials; "
                           "the affine transform (6 parameters) needs at least 3")
