"""Issue 17, round two of hostile input: each finding reproduced (F3, F4, F11, F14-F19,
F21, F23-F25).  Every case: one line on stderr, the documented exit code, no traceback."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from conftest import run

CORPUS = Path(__file__).parent / "corpus"
OK = CORPUS / "ok_tab.csv"

BOMB = """a: &a ["x","x","x","x","x","x","x","x","x"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
base: [*h,*h,*h,*h,*h,*h,*h,*h,*h]
"""


def one_error(err: str, rc: int, code: int = 2) -> str:
    assert rc == code, err
    assert "Traceback" not in err and "internal error" not in err
    errors = [ln for ln in err.splitlines() if ln.startswith("roorient: error:")]
    assert len(errors) == 1, err
    assert len(errors[0]) < 450, errors[0]  # never an unbounded value in a message
    return errors[0]


# --- F3 / F16: YAML aliases, huge numbers, deep nesting ---------------------------------

CONFIGS = {
    "bomb": (BOMB, 2, "alias"),
    "huge_int": ("base: " + "9" * 400 + "\n", 1, "expected a positive length"),
    "huge_int_digits": ("base: " + "9" * 5000 + "\n", None, "too many digits"),
    "deep": ("base: " + "[" * 5000 + "]" * 5000 + "\n", 1, "nested more than"),
    "deep_map": ("base: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n", 1, "nested more than"),
}


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_config_yaml_limits(name, tmp_path, capsys):
    text, line, fragment = CONFIGS[name]
    cfg = tmp_path / "c.yaml"
    cfg.write_text(text)
    rc, out, err = run(["adjust", "--config", str(cfg), str(OK)], capsys)
    msg = one_error(err, rc)
    assert fragment in msg and (f"{cfg}:{line}" in msg if line else str(cfg) in msg), msg
    assert out == ""


MANIFESTS = {
    "bomb": ("models:\n  - file: m.csv\n    base: &a [1,1,1,1,1,1,1,1,1]\n"
             "  - file: m.csv\n    base: [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n", 5, "alias"),
    "huge_base": ("models:\n  - file: m.csv\n    base: " + "9" * 400 + "\n", 3,
                  "expected a positive number"),
    "huge_int_digits": ("models:\n  - file: m.csv\n    base: " + "9" * 5000 + "\n", None,
                        "too many digits"),
    "deep": ("models:\n  - file: m.csv\n    base: " + "[" * 5000 + "]" * 5000 + "\n", 3,
             "nested more than"),
    # F17: a model that is a list or null
    "model_list": ("models:\n  - file: m.csv\n    model: [a, b]\n", 3, "'model' is a YAML list"),
    "model_null": ("models:\n  - file: m.csv\n    model:\n", 3, "'model' is empty (null)"),
    "model_map": ("models:\n  - file: m.csv\n    model: {a: 1}\n", 3, "'model' is a YAML map"),
    "strip_list": ("strip: [1, 2]\nmodels:\n  - file: m.csv\n", 1, "'strip' is a YAML list"),
    "base_list": ("models:\n  - file: m.csv\n    base: [1]\n", 3, "'base' is a YAML list"),
}


@pytest.mark.parametrize("name", sorted(MANIFESTS))
def test_manifest_yaml_limits(name, tmp_path, capsys):
    text, line, fragment = MANIFESTS[name]
    (tmp_path / "m.csv").write_text(OK.read_text())
    man = tmp_path / "strip.yaml"
    man.write_text(text)
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    rc, out, err = run(["adjust", str(man), "-o", str(target)], capsys)
    msg = one_error(err, rc)
    assert fragment in msg and (f"{man}:{line}" in msg if line else str(man) in msg), msg
    assert target.read_text() == "precious\n"


def test_yaml_guard_counts_nodes(monkeypatch):
    import yaml

    from roorient.io import yaml_guard
    from roorient.io.yaml_guard import YamlLimit, check

    assert yaml_guard.MAX_NODES == 1_000_000
    monkeypatch.setattr(yaml_guard, "MAX_NODES", 2000)  # the rule, at a size fast to parse
    MAX_NODES = yaml_guard.MAX_NODES

    def events(text):
        return yaml.parse(text, Loader=yaml.SafeLoader)

    check(events("a: [" + ",".join(["1"] * 1000) + "]\n"))
    with pytest.raises(YamlLimit, match="more than"):
        check(events("a: [" + ",".join(["1"] * (MAX_NODES + 1)) + "]\n"))


# --- F4: ** globs and symlink loops -----------------------------------------------------

def test_glob_symlink_loops_walked_once(tmp_path, capsys):
    tree = tmp_path / "tree"
    (tree / "a" / "b").mkdir(parents=True)
    (tree / "a" / "b" / "x.csv").write_text(OK.read_text())
    (tree / "top.csv").write_text(OK.read_text())
    os.symlink("..", tree / "a" / "b" / "up")  # loop 1
    os.symlink("../..", tree / "a" / "b" / "up2")  # loop 2 (two loops: 2**40 paths before)
    rc, out, err = run(["adjust", f"{tree}/**/*.csv"], capsys)
    assert rc == 0, err
    models = [json.loads(ln)["model"] for ln in out.splitlines()]
    assert sorted(models) == ["top", "x"]
    assert err.count("symbolic link back to") == 2 and "not followed again" in err


def test_glob_without_links_matches_like_glob(tmp_path, capsys, monkeypatch):
    import glob

    from roorient.cli.inputs import _glob

    for rel in ("a.csv", "d/b.csv", "d/e/c.csv", "d/e/f/g.csv", "d/notes.txt", ".hid/h.csv"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("x")
    monkeypatch.chdir(tmp_path)
    for pattern in ("**/*.csv", "d/**/*.csv", "d/**", f"{tmp_path}/**/*.csv", "d*/**/*.csv"):
        warnings: list[str] = []
        expected = sorted(f for f in glob.glob(pattern, recursive=True) if os.path.isfile(f))
        assert _glob(pattern, warnings) == expected, pattern
        assert warnings == []


# --- F14 / F24: control characters and formula cells ------------------------------------

ESC_ID = "\x1b]0;pwned\x07\x1b[31mEVIL\u202e"


def _model_csv(path, name, bad_row=False):
    rows = ["# base: 90", "model,x,y,z,py"]
    name = name.replace('"', '""')
    for i, (x, y) in enumerate([(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)]):
        rows.append(f'"{name}",{x},{y},150,0.0{i}')
    if bad_row:
        rows.append(f'"{name}",1,2')
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


def test_printable_escapes_controls_only():
    from roorient.cli.output import printable

    assert printable("M01 ä ß 東") == "M01 ä ß 東"
    assert printable("a\x1b[31mb\x07\x7f\x9b\u2028\u202e") == \
        "a\\x1b[31mb\\x07\\x7f\\x9b\\u2028\\u202e"
    assert printable("[bold]x", markup=True) == "\\[bold]x"


@pytest.mark.parametrize("fmt", ["table", "csv", "jsonl"])
def test_escape_sequences_in_ids_are_shown_escaped(fmt, tmp_path, capsys):
    path = _model_csv(tmp_path / "m.csv", ESC_ID, bad_row=True)
    rc, out, err = run(["adjust", str(path), "--format", fmt], capsys)
    assert rc == 1
    assert "\x1b" not in err and "\x07" not in err and "\u202e" not in err
    assert "\\x1b]0;pwned\\x07" in err
    if fmt != "jsonl":  # JSON escapes them itself (\u001b), and is data, not a display
        assert "\x1b" not in out and "\\x1b" in out


def test_formula_cells_are_neutralised(tmp_path, capsys):
    import csv
    import io

    name = '=HYPERLINK("http://evil.example","x")'
    path = _model_csv(tmp_path / "m.csv", name)
    rc, out, err = run(["adjust", str(path), "--format", "csv"], capsys)
    assert rc == 0, err
    (row,) = list(csv.DictReader(io.StringIO(out)))
    assert row["model"] == "'" + name
    assert float(row["db_y"]) == float(row["db_y"])  # numbers unchanged: still numbers
    rc, out, _ = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert json.loads(out)["model"] == name  # JSON keeps the id as it is


def test_csv_cell_rules():
    from roorient.cli.output import csv_cell

    for cell in ("=1+1", "+A1", "-A1+2", "@SUM(A1)", "\tx", "\rx"):
        assert csv_cell(cell).startswith("'"), cell
    for cell in ("-1.5", "+2", "-1e-5", "M01", "a=b"):
        assert csv_cell(cell) == cell
    assert csv_cell(-1.5) == -1.5 and csv_cell(None) == ""


# --- F18: numpy warnings, and a scale where squares underflow -----------------------------

def _scaled_model(path, scale):
    rows = [f"# base: {90 * scale!r}", "x,y,z,py"]
    pts = [(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80), (45, 0), (45, 40)]
    noise = [0.3, -0.2, 0.5, -0.1, 0.2, -0.4, 0.1, -0.3]
    for (x, y), e in zip(pts, noise):
        rows.append(f"{x * scale!r},{y * scale!r},{150 * scale!r},{(0.01 + 1e-3 * e) * scale!r}")
    path.write_text("\n".join(rows) + "\n")
    return path


def test_tiny_scale_is_a_clear_failure(tmp_path, capsys):
    rc, out, err = run(["adjust", str(_scaled_model(tmp_path / "t.csv", 1e-160))], capsys)
    msg = one_error(err, rc, 1)
    assert "expected lengths of at least 1e-150" in msg and "RuntimeWarning" not in err
    assert json.loads(out)["status"] == "failed"
    rc, out, err = run(["adjust", str(_scaled_model(tmp_path / "u.csv", 1e-150))], capsys)
    rc1, out1, _ = run(["adjust", str(_scaled_model(tmp_path / "v.csv", 1.0))], capsys)
    assert rc == rc1 == 0 and err == ""
    m0, m01 = json.loads(out)["m0"], json.loads(out1)["m0"]
    assert m0 / 1e-150 == pytest.approx(m01, rel=1e-9)  # scale invariant down to the limit


def test_numpy_warnings_are_one_line(capsys):
    import numpy as np

    from roorient.cli.main import _numeric_warnings

    with _numeric_warnings(debug=False):
        np.float64(1e308) * np.float64(10.0)
        np.float64(1e308) * np.float64(10.0)
    err = capsys.readouterr().err
    assert err == "roorient: warning: numerical: overflow encountered in scalar multiply\n"


# --- F11 / F15: plot on malformed or awkward JSON records --------------------------------

def _record(capsys, name="M"):

    rc, out, _ = run(["adjust", str(OK)], capsys)
    rec = json.loads(out)
    rec["model"] = name
    return rec


def _mutations(rec):
    """(label, mutated record): the review's mutations and more, one field at a time."""
    import copy

    out = []
    for key in ("residuals", "centre", "base", "model", "m0", "cofactor", "sigma0", "units",
                "statistics", "global_test", "status", "rejected", "source"):
        for value in ("abc", None, [], {}, 1.5, True, [1, 2]):
            r = copy.deepcopy(rec)
            r[key] = value
            out.append((f"{key}={value!r}", r))
    for key in ("v", "point", "r", "w", "mdb", "weight", "outlier", "markers", "x"):
        for value in ("abc", None, [], {"a": 1}):
            r = copy.deepcopy(rec)
            r["residuals"][0][key] = value
            out.append((f"residuals[0].{key}={value!r}", r))
    r = copy.deepcopy(rec)
    r["centre"]["x_d"] = "1"
    out.append(("centre.x_d='1'", r))
    r = copy.deepcopy(rec)
    del r["centre"]
    out.append(("no centre", r))
    return out


def test_record_check_agrees_with_jsonschema(capsys):
    import jsonschema

    from roorient.plot.record_check import problem
    from roorient.result import record_schema

    schema = record_schema()
    rec = _record(capsys)
    assert problem(rec) is None
    jsonschema.validate(rec, schema)
    for label, r in _mutations(rec):
        valid = jsonschema.Draft202012Validator(schema).is_valid(r)
        mine = problem(r)
        # plot's own rule beyond the schema: a coordinate, when given, is a number
        plot_extra = label.startswith("residuals[0].x=") and not label.endswith("None")
        assert (mine is None) == (valid and not plot_extra), (label, mine)


@pytest.mark.parametrize("case", ["residuals_string", "v_null", "centre_null", "deep_doc",
                                  "deep_line", "x_string"])
def test_plot_malformed_records_one_line_exit_2(case, tmp_path, capsys):
    rec = _record(capsys)
    path = tmp_path / "r.jsonl"
    text = None
    if case == "residuals_string":
        rec["residuals"] = "abc"
    elif case == "v_null":
        rec["residuals"][2]["v"] = None
    elif case == "centre_null":
        rec["centre"] = None
    elif case == "x_string":
        rec["residuals"][0]["x"] = "abc"
    elif case == "deep_doc":
        text = "[" * 100_000 + "]" * 100_000
    else:
        text = json.dumps(rec) + "\n" + '{"a":' * 100_000 + "1" + "}" * 100_000 + "\n"
    path.write_text(text if text is not None else json.dumps(rec) + "\n" + json.dumps(rec))
    png = tmp_path / "p.png"
    rc, out, err = run(["plot", str(path), "-o", str(png)], capsys)
    msg = one_error(err, rc)
    expected = {"residuals_string": "residuals is a string; expected an array",
                "v_null": "residuals[2].v is null; expected a number",
                "centre_null": "centre is null; expected an object",
                "x_string": "residuals[0].x is a string; expected a number",
                "deep_doc": "nested too deeply", "deep_line": "nested too deeply"}[case]
    assert expected in msg, msg
    line = {"deep_line": ":2", "deep_doc": ":"}.get(case, ":1")
    assert f"{path}{line}" in msg, msg
    assert not png.exists()


def test_plot_reads_ids_with_line_separators(tmp_path, capsys):
    """F15: JSON Lines end at \\n only (U+2028 in an id is roorient's own output)."""
    pytest.importorskip("matplotlib")
    rows = ["# base: 90", "model,x,y,z,py"]
    for name in ("A\u2028B", "C\x1cD"):
        for i, (x, y) in enumerate([(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)]):
            rows.append(f"{name},{x},{y},150,0.0{i}")
    csv_path = tmp_path / "m.csv"
    csv_path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    jl = tmp_path / "r.jsonl"
    rc, _, err = run(["adjust", str(csv_path), "-o", str(jl)], capsys)
    assert rc == 0, err
    assert len(jl.read_text(encoding="utf-8").splitlines()) > 2  # splitlines would cut them
    rc, out, err = run(["plot", str(jl), "--per-model", str(tmp_path / "pics")], capsys)
    assert rc == 0, err
    assert len(list((tmp_path / "pics").glob("*.png"))) == 2


# --- F23: a path that is not a CSV: its first line is not echoed ---------------------------

def test_not_csv_file_is_not_echoed(tmp_path, capsys):
    secret = tmp_path / "shadow"
    secret.write_text("root:$6$s3cr3tHASHs3cr3tHASH:19000:0:99999:7:::\nbin:*:1:0::\n")
    man = tmp_path / "strip.yaml"
    man.write_text(f"models:\n  - file: {secret}\n")
    rc, _, err = run(["adjust", str(man)], capsys)
    msg = one_error(err, rc)
    assert "s3cr3t" not in err and "root:$6$..." in msg and f"{secret}:1" in msg
    rec = _record(capsys)
    for e in rec["residuals"]:
        for k in ("x", "y", "z"):
            e.pop(k, None)
    rec["source"] = str(secret)
    jl = tmp_path / "r.jsonl"
    jl.write_text(json.dumps(rec) + "\n")
    rc, _, err = run(["plot", str(jl), "-o", str(tmp_path / "p.png")], capsys)
    one_error(err, rc)
    assert "s3cr3t" not in err
    # a CSV of ours with one column missing still shows its header in full
    rc, _, err = run(["adjust", str(CORPUS / "missing_py.csv")], capsys)
    assert "found 'x,y,z'" in err


# --- F19: orient with points at infinity / the same image twice --------------------------

SAMPLES = Path(__file__).parent.parent / "samples"


def _pair_file(tmp_path, same_rows):
    lines = (SAMPLES / "orient_pair.csv").read_text().splitlines()
    hdr = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    cols = lines[hdr].split(",")
    out = lines[: hdr + 1]
    for k, ln in enumerate(lines[hdr + 1:]):
        f = ln.split(",")
        if same_rows is None or k in same_rows:
            f[cols.index("x2")], f[cols.index("y2")] = f[cols.index("x1")], f[cols.index("y1")]
        out.append(",".join(f))
    path = tmp_path / "pair.csv"
    path.write_text("\n".join(out) + "\n")
    return path, hdr + 2  # the line of the first data row


def test_orient_names_points_at_infinity(tmp_path, capsys):
    path, first = _pair_file(tmp_path, {2, 5})
    target = tmp_path / "o.json"
    target.write_text("precious\n")
    rc, _, err = run(["orient", str(path), "-o", str(target)], capsys)
    assert rc == 1 and "Traceback" not in err
    msg = err.splitlines()[0]  # then the -o rule's line: the target is left unchanged
    assert "points 'P03', 'P06'" in msg and "no parallax" in msg and f"{path}:{first + 2}" in msg
    assert "overflow" not in err and "numerical" not in err
    assert target.read_text() == "precious\n"


def test_orient_identical_images_with_bx(tmp_path, capsys):
    path, first = _pair_file(tmp_path, None)
    rc, _, err = run(["orient", str(path), "--bx", "90"], capsys)
    msg = one_error(err, rc, 1)
    assert "'P01', 'P02', 'P03', 'P04', 'P05' and 10 more of 15 have no parallax" in msg
    assert "overflow" not in err


# --- F21: simulate --sigma inf, a newline in --unit ----------------------------------------

@pytest.mark.parametrize("args,fragment", [
    (["--sigma", "inf"], "--sigma: inf; expected a finite number >= 0"),
    (["--sigma", "nan"], "--sigma: nan; expected a finite number >= 0"),
    (["--sigma", "-1"], "expected a finite number >= 0"),
    (["--relief", "inf"], "--relief: inf; expected a finite number >= 0"),
    (["--unit", "mm\n# base: 1"], "'mm\\x0a# base: 1'; expected a short unit label"),
    (["--unit", "mm,m"], "expected a short unit label"),
])
def test_simulate_refuses_bad_noise_and_units(args, fragment, tmp_path, capsys):
    target = tmp_path / "sim.csv"
    rc, out, err = run(["simulate", *args, "-o", str(target)], capsys)
    msg = one_error(err, rc)
    assert fragment in msg and out == "" and not target.exists()


def test_design_refuses_newline_in_unit(capsys):
    rc, _, err = run(["design", "--unit", "mm\r\n# base: 1"], capsys)
    assert "expected a short unit label" in one_error(err, rc)


# --- F25: a focal length in metres with coordinates in mm -------------------------------

def test_focal_in_other_unit_warns(capsys):
    rc, out, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--focal", "0.152",
                        "--format", "json"], capsys)
    assert rc == 0 and json.loads(out)["m0"] > 10  # converges to a wrong, flattened model
    # one unit warning (orient's principal-point check may add its own remark on c)
    (w,) = [ln for ln in err.splitlines() if "warning" in ln and "same unit" in ln]
    assert "c = 0.152 (ratio 697" in w
    rc, _, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--focal", "152000",
                      "--format", "json"], capsys)
    assert "same unit" in err
    rc, _, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--format", "json"], capsys)
    assert rc == 0 and err == ""  # c = 152 mm: no warning


@pytest.mark.parametrize("doc,fragment", [
    ({"schema": "roorient/sweep/1", "steps": [1, 2]}, "steps[0] is a number; expected an object"),
    ({"schema": "roorient/sweep/1", "steps": [{"a": None}]}, "steps[0] has no 't'"),
    ({"schema": "roorient/sweep/1", "steps": [{"t": 0, "a_bz": "x"}]},
     "steps[0].a_bz is a string; expected a number"),
    ({"schema": "roorient/adjust/1", "models": [1]}, "'models' holds no JSON object"),
])
def test_plot_malformed_sweep_documents(doc, fragment, tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    rc, _, err = run(["plot", str(path), "-o", str(tmp_path / "s.png")], capsys)
    assert fragment in one_error(err, rc)


def test_design_counts_lines_after_a_file_separator(tmp_path, capsys):
    """F15, design: a \\x1c in a point id does not shift the line numbers."""
    path = tmp_path / "lay.csv"
    path.write_text("point,x,y,z\nA\x1cB,0,0,150\nP2,90,0,150\nP3,0,80,150\nP4,90,80,abc\n")
    rc, _, err = run(["design", str(path), "--base", "90"], capsys)
    assert f"{path}:5:4" in one_error(err, rc)


def test_camera_file_yaml_limits(tmp_path, capsys):
    """Camera files go through the same YAML guard as configs and manifests (F3)."""
    cam = tmp_path / "cam.yaml"
    cam.write_text("a: &a [1, 1, 1]\nb: [*a, *a, *a]\nfocal: 152.0\n")
    rc, out, err = run(["refine", str(SAMPLES / "raw" / "obs.csv"), "--camera", str(cam)],
                       capsys)
    assert rc == 2 and out == "" and err.count("\n") == 1 and str(cam) in err
