"""Forgiving input where the meaning is clear (issue 12 item 8): units in header brackets,
UTF-16 with a BOM, angle unit aliases, every missing setting in one message."""

from __future__ import annotations

import codecs
import json
import math

import numpy as np
import pytest
from conftest import SAMPLES, run

from roorient.errors import InputError
from roorient.io import fast as fastcsv
from roorient.io import parallax as rio
from roorient.io.careful import read_careful
from roorient.io.ground import read_control, read_model_points
from roorient.io.images import read_image_pair
from roorient.io.layout import read_layout
from roorient.io.marks import read_marks
from roorient.io.observations import read_observations
from roorient.io.table import stream_lines
from roorient.units import ANGLE_UNITS, angle_factor, angle_unit

GRUBER = (SAMPLES / "gruber6.csv").read_text()


def gruber_with(header: str, py_factor: float = 1.0, drop_unit: bool = False) -> str:
    out = []
    for line in GRUBER.splitlines():
        if line.startswith("point,"):
            line = header
        elif line[:1].isdigit():
            p, x, y, py = line.split(",")
            line = f"{p},{x},{y},{float(py) * py_factor!r}"
        elif drop_unit and line.startswith("# unit:"):
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def adjust_json(path, capsys, *args):
    code, out, err = run(["adjust", str(path), "--format", "json", *args], capsys)
    return code, (json.loads(out)["models"] if out else None), err


# -- units in header brackets -------------------------------------------------------------

def test_units_matching_the_metadata_change_nothing(tmp_path, capsys):
    _, (ref,), _ = adjust_json(SAMPLES / "gruber6.csv", capsys)
    for header in ("point,x [mm],y [mm],py [mm]", "point,x (mm),y(mm),py [ mm ]"):
        path = tmp_path / "gruber6.csv"
        path.write_text(gruber_with(header))
        code, (rec,), err = adjust_json(path, capsys)
        assert code == 0 and err == ""
        assert rec["base_elements"] == {**ref["base_elements"]} and rec["m0"] == ref["m0"]


@pytest.mark.parametrize("drop_unit", [False, True])
def test_py_in_micrometres_is_converted(tmp_path, capsys, drop_unit):
    """py [µm] in a file in mm: the same model as the sample in mm (py / 1000)."""
    _, (ref,), _ = adjust_json(SAMPLES / "gruber6.csv", capsys)
    header = "point,x [mm],y [mm],py [µm]" if drop_unit else "point,x,y,py [um]"
    path = tmp_path / "gruber6.csv"
    path.write_text(gruber_with(header, 1000.0, drop_unit))
    code, (rec,), err = adjust_json(path, capsys)
    assert code == 0 and err == ""
    assert rec["units"]["length"] == "mm"
    for name, el in rec["base_elements"].items():
        assert el["value"] == pytest.approx(ref["base_elements"][name]["value"], rel=1e-12)
    assert rec["m0"] == pytest.approx(ref["m0"], rel=1e-9)


@pytest.mark.parametrize("header,col,found,expected", [
    ("point,x [m],y,py", 2, "found unit 'm'", "expected 'mm' (the file's '# unit: mm' at "
     "line 4)"),
    ("point,x,y,py [px]", 4, "found unit 'px'", "expected 'mm' (the file's '# unit: mm' at "
     "line 4) or a length unit to convert from"),
    ("point [mm],x,y,py", 1, "found the unit 'mm' on a column without one",
     "expected 'point' without a unit"),
    ("point,x [],y,py", 2, "found empty brackets", "expected a unit in them"),
])
def test_unit_mismatch_is_one_line_naming_file_line_column(tmp_path, capsys, header, col,
                                                           found, expected):
    path = tmp_path / "g.csv"
    path.write_text(gruber_with(header))
    code, out, err = adjust_json(path, capsys)
    assert code == 2 and out is None and "Traceback" not in err
    assert err.startswith(f"roorient: error: {path}:12:{col}: column {col} (")
    assert found in err and expected in err and err.count("\n") == 1


def test_py_unit_without_a_coordinate_unit_is_refused(tmp_path, capsys):
    path = tmp_path / "g.csv"
    path.write_text(gruber_with("point,x,y,py [µm]", 1000.0, drop_unit=True))
    code, _, err = adjust_json(path, capsys)
    assert code == 2 and f"{path}:11:4: column 4 ('py [µm]'): found 'py' in 'µm'" in err


def test_units_on_the_fast_path_as_on_the_careful_one(tmp_path, monkeypatch):
    monkeypatch.setattr(fastcsv, "FIRST_BYTES", 256)
    monkeypatch.setattr(fastcsv, "CHUNK_BYTES", 700)
    rng = np.random.default_rng(8)
    mm = ["# base: 90", "# height: 150", "# unit: mm", "model,point,x,y,py"]
    um = mm[:3] + ["model,point,x [mm],y [mm],py [µm]"]
    for k in range(30):
        for j in range(6):
            x, y, py = rng.uniform(0, 90), rng.uniform(-80, 80), rng.integers(-60, 60)
            mm.append(f"M{k:02d},P{j},{x:.3f},{y:.3f},{float(py) / 1000!r}")
            um.append(f"M{k:02d},P{j},{x:.3f},{y:.3f},{py}")
    (tmp_path / "mm.csv").write_text("\n".join(mm) + "\n")
    (tmp_path / "um.csv").write_text("\n".join(um) + "\n")
    kinds = {type(i).__name__ for i in rio.read_models(tmp_path / "um.csv", blocks=True)}
    assert "ParsedBlock" in kinds
    fast = list(rio.read_models(tmp_path / "um.csv"))
    with open(tmp_path / "um.csv", "rb") as fh:
        careful = list(read_careful(stream_lines(fh), str(tmp_path / "um.csv"), []))
    ref = list(rio.read_models(tmp_path / "mm.csv"))
    assert len(fast) == len(careful) == len(ref) == 30
    for a, b, c in zip(fast, careful, ref):
        np.testing.assert_array_equal(a.py, b.py)
        np.testing.assert_allclose(a.py, c.py, rtol=1e-15, atol=0)
        assert a.unit == b.unit == "mm"


KINDS = {  # reader, a header with units, a row, what the unit is checked against
    "layout": (lambda p: read_layout(p, base=90.0), "point,x [mm],y [mm],z [mm]",
               ["1,0,0,150", "2,90,0,150"]),
    "image pair": (read_image_pair, "point,x1 [mm],y1 [mm],x2 [mm],y2 [mm],sigma [µm]",
                   ["1,0,0,-90,0,5", "2,90,0,0,0,5"]),
    "marks": (read_marks, "photo,fiducial,x [mm],y [mm]", ["L,1,0,0", "L,2,1,1"]),
    "observations": (lambda p: list(read_observations(p).photos),
                     "photo,point,x [mm],y [mm],sigma [µm]",
                     ["L,1,0,0,5", "L,2,1,1,5"]),
    "control": (read_control, "point,X [mm],Y [mm],Z [mm],sx [µm],sy [µm],sz [µm]",
                ["1,0,0,0,5,5,5", "2,1,1,1,5,5,5"]),
    "model points": (read_model_points, "point,X [mm],Y [mm],Z [mm]",
                     ["1,0,0,0", "2,1,1,1"]),
}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_reads_units_in_brackets(tmp_path, kind):
    reader, header, rows = KINDS[kind]
    path = tmp_path / "f.csv"
    path.write_text("# unit: mm\n" + header + "\n" + "\n".join(rows) + "\n")
    got = reader(path)
    one = got[0] if isinstance(got, list) else got
    if kind in ("image pair", "observations"):
        assert one.sigma.tolist() == [0.005, 0.005]  # µm -> mm
    if kind == "control":
        assert one.sigma.tolist() == [[0.005] * 3] * 2
    bad = header.replace("[mm]", "[m]", 1)
    path.write_text("# unit: mm\n" + bad + "\n" + "\n".join(rows) + "\n")
    with pytest.raises(InputError) as exc:
        reader(path)
    col = bad.split(",").index(next(c for c in bad.split(",") if "[m]" in c)) + 1
    assert str(exc.value).startswith(f"{path}:2:{col}: column {col} (")
    assert "found unit 'm'; expected 'mm'" in str(exc.value)


def test_header_unit_stands_for_a_unit_line(tmp_path, capsys):
    path = tmp_path / "g.csv"
    path.write_text(gruber_with("point,x [mm],y [mm],py [mm]", drop_unit=True))
    code, (rec,), _ = adjust_json(path, capsys)
    assert code == 0 and rec["units"]["length"] == "mm"


# -- UTF-16 ------------------------------------------------------------------------------

def utf16(text: str, bom: bytes) -> bytes:
    return bom + text.encode("utf-16-le" if bom == codecs.BOM_UTF16_LE else "utf-16-be")


@pytest.mark.parametrize("bom", [codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE],
                         ids=["le", "be"])
def test_utf16_with_a_bom_reads_as_utf8(tmp_path, capsys, bom):
    _, (ref,), _ = adjust_json(SAMPLES / "gruber6.csv", capsys)
    path = tmp_path / "gruber6.csv"
    path.write_bytes(utf16(GRUBER, bom))
    code, (rec,), err = adjust_json(path, capsys)
    assert code == 0 and err == ""
    assert rec["base_elements"] == ref["base_elements"] and rec["units"] == ref["units"]
    code, out, _ = run(["design", str(path), "--format", "json"], capsys)
    assert code == 0 and json.loads(out)["n"] == 6
    code, _, err = run(["plot", str(path), "-o", str(tmp_path / "p.png")], capsys)
    assert code == 0, err


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("bom", [codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE],
                         ids=["le", "be"])
def test_every_kind_reads_utf16_with_a_bom(tmp_path, kind, bom):
    reader, header, rows = KINDS[kind]
    text = "# unit: mm\n" + header + "\n" + "\n".join(rows) + "\n"
    (tmp_path / "a.csv").write_text(text)
    (tmp_path / "b.csv").write_bytes(utf16(text, bom))
    a, b = reader(tmp_path / "a.csv"), reader(tmp_path / "b.csv")
    a, b = (a[0], b[0]) if isinstance(a, list) else (a, b)
    assert a.points == b.points


def test_orient_reads_a_utf16_pair(tmp_path, capsys):
    pair = (SAMPLES / "orient_pair.csv").read_text()
    path = tmp_path / "pair.csv"
    path.write_bytes(utf16(pair, codecs.BOM_UTF16_LE))
    code, out, _ = run(["orient", str(path), "--bx", "92", "--format", "csv"], capsys)
    code0, out0, _ = run(["orient", str(SAMPLES / "orient_pair.csv"), "--bx", "92",
                          "--format", "csv"], capsys)
    assert code == code0 == 0
    assert out.splitlines()[1].split(",")[1:] == out0.splitlines()[1].split(",")[1:]


def test_utf16_from_stdin(tmp_path, capsys, monkeypatch):
    import io
    import sys

    data = utf16(GRUBER, codecs.BOM_UTF16_LE)
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BufferedReader(io.BytesIO(data))))
    code, out, err = run(["adjust", "-", "--format", "csv"], capsys)
    assert code == 0, err


def test_utf16_without_a_bom_is_one_line(tmp_path, capsys):
    path = tmp_path / "g.csv"
    path.write_bytes(GRUBER.encode("utf-16-le"))
    code, out, err = adjust_json(path, capsys)
    assert code == 2 and out is None and "Traceback" not in err
    assert err == (f"roorient: error: {path}:1: the file is UTF-16 text without a BOM (a "
                   "spreadsheet's 'Unicode text'?); expected UTF-8, Latin-1 or UTF-16 with a "
                   "BOM: save it as 'CSV UTF-8'\n")


# -- angle unit aliases ------------------------------------------------------------------

@pytest.mark.parametrize("alias,canonical", [
    ("deg", "deg"), ("degrees", "deg"), ("Degree", "deg"), ("grad", "gon"), ("gon", "gon"),
    ("gons", "gon"), ("mgon", "mgon"), ("milligon", "mgon"), ("rad", "rad"),
    ("radians", "rad"), ("µrad", "urad"), ("arcseconds", "arcsec"), (" cc ", "cc"),
])
def test_angle_unit_aliases(alias, canonical):
    assert angle_unit(alias) == canonical
    assert angle_factor(alias) == ANGLE_UNITS[canonical]


def test_angle_factors_are_the_definitions():
    # independent: 400 gon = 360 deg = 2 pi rad to the circle
    assert angle_factor("grad") * 2 * math.pi == pytest.approx(400)
    assert angle_factor("degrees") * 2 * math.pi == pytest.approx(360)


@pytest.mark.parametrize("how", ["flag", "env", "config"])
def test_angle_alias_everywhere_records_the_canonical_name(tmp_path, capsys, monkeypatch,
                                                           how):
    _, (ref,), _ = adjust_json(SAMPLES / "gruber6.csv", capsys, "--angle-unit", "gon")
    args: list[str] = []
    if how == "flag":
        args = ["--angle-unit", "grad"]
    elif how == "env":
        monkeypatch.setenv("ROORIENT_ANGLE_UNIT", "Grad")
    else:
        cfg = tmp_path / "c.yaml"
        cfg.write_text("angle_unit: grads\n")
        args = ["--config", str(cfg)]
    code, (rec,), err = adjust_json(SAMPLES / "gruber6.csv", capsys, *args)
    assert code == 0
    assert rec["units"]["angle"] == "gon" and rec["elements"] == ref["elements"]


@pytest.mark.parametrize("command", [
    ["design", "--layout", "20", "--case", "M", "--sigma0", "0.003"],
    ["orient", str(SAMPLES / "orient_pair.csv"), "--bx", "92"],
])
def test_angle_alias_in_other_commands(capsys, command):
    code, out, err = run([*command, "--angle-unit", "degrees", "--format", "json"], capsys)
    assert code == 0, err
    assert '"angle": "deg"' in out or '"angle":"deg"' in out


def test_unknown_angle_unit_is_one_line(capsys, monkeypatch):
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--angle-unit", "furlong"],
                         capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "'furlong'" in err
    monkeypatch.setenv("ROORIENT_ANGLE_UNIT", "furlong")
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv")], capsys)
    assert code == 2 and err.count("\n") == 1 and "ROORIENT_ANGLE_UNIT" in err


# -- every missing setting in one message -------------------------------------------------

def no_settings(tmp_path):
    path = tmp_path / "bare.csv"
    path.write_text("".join(ln + "\n" for ln in GRUBER.splitlines()
                            if not ln.startswith(("# base", "# height"))))
    return path


def test_adjust_names_base_and_height_at_once(tmp_path, capsys):
    path = no_settings(tmp_path)
    code, out, err = adjust_json(path, capsys)
    assert code == 2 and out is None
    assert err == (f"roorient: error: {path}:11: model 'bare' has no base and no height (no z "
                   "column); give --base and --height, '# base: ...' and '# height: ...' "
                   "lines, or base and z columns\n")
    code, _, err = adjust_json(path, capsys, "--base", "90")  # one left: that one
    assert code == 2 and "has no z column and no height" in err and "no base" not in err
    code, _, err = adjust_json(path, capsys, "--height", "152")
    assert code == 2 and "has no base;" in err and "height" not in err
    code, _, _ = adjust_json(path, capsys, "--base", "90", "--height", "152")
    assert code == 0


def test_design_names_base_and_height_at_once(tmp_path, capsys):
    path = no_settings(tmp_path)
    code, out, err = run(["design", str(path)], capsys)
    assert code == 2 and out == ""
    assert err == (f"roorient: error: {path}:10: no base and no height (no z column); give "
                   "--base and --height, or '# base: ...' and '# height: ...' lines\n")
