"""`roorient adjust` from the command line: JSON on stdout, schema, stderr, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import jsonschema
import pytest
from conftest import SAMPLES, parse_jsonl, run, write_csv


@pytest.mark.parametrize("sample", ["gruber6.csv", "model20.csv", "strip.csv"])
def test_samples_validate_against_schema(sample, capsys, schema):
    code, out, err = run(["adjust", str(SAMPLES / sample), "--format", "jsonl"], capsys)
    assert code == 0, err
    records = parse_jsonl(out)
    assert records
    for rec in records:
        jsonschema.validate(rec, schema)
        assert rec["status"] == "ok"
        assert rec["n"] - 5 == rec["redundancy"]


def test_json_document_and_lean_records(capsys, schema):
    code, out, _ = run(["adjust", str(SAMPLES / "strip.csv"), "--format", "json",
                        "--no-residuals"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["schema"] == "roorient/adjust/1" and len(doc["models"]) == 5
    for rec in doc["models"]:
        jsonschema.validate(rec, schema)
        assert "residuals" not in rec and "cofactor" not in rec


def test_angle_unit_scales_only_angles(capsys):
    _, out_rad, _ = run(["adjust", str(SAMPLES / "model20.csv")], capsys)
    _, out_mgon, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--angle-unit", "mgon"], capsys)
    r, g = parse_jsonl(out_rad)[0], parse_jsonl(out_mgon)[0]
    assert g["units"]["angle"] == "mgon"
    import math

    k = 200_000 / math.pi
    assert g["elements"]["dphi"]["value"] == pytest.approx(r["elements"]["dphi"]["value"] * k)
    assert g["elements"]["db_y"]["value"] == pytest.approx(r["elements"]["db_y"]["value"])


def test_base_flag_overrides_metadata(capsys):
    _, a, _ = run(["adjust", str(SAMPLES / "gruber6.csv")], capsys)
    _, b, _ = run(["adjust", str(SAMPLES / "gruber6.csv"), "--base", "95"], capsys)
    assert parse_jsonl(a)[0]["base"] == 90.0 and parse_jsonl(b)[0]["base"] == 95.0


def test_failed_model_exit_1_and_record(tmp_path, capsys, schema):
    f = write_csv(tmp_path / "m.csv", "# base: 90\nmodel,x,y,z,py\n"
                  + "".join(f"A,{x},{y},150,0.01\n" for x, y in
                            [(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)])
                  + "B,0,0,150,0.01\nB,90,0,150,0.02\n")
    code, out, err = run(["adjust", str(f)], capsys)
    assert code == 1
    recs = parse_jsonl(out)
    assert [r["status"] for r in recs] == ["ok", "failed"]
    for r in recs:
        jsonschema.validate(r, schema)
    assert "model 'B' failed" in err and "m.csv" in err and "Traceback" not in err


def test_unreadable_input_exit_2_nothing_on_stdout(tmp_path, capsys):
    f = write_csv(tmp_path / "bad.csv", "point,x,y\n1,2,3\n")
    code, out, err = run(["adjust", str(f), "--base", "90"], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "bad.csv:1" in err and "py" in err


def test_output_file_untouched_on_error(tmp_path, capsys):
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    f = write_csv(tmp_path / "bad.csv", "nothing useful\n")
    code, _, _ = run(["adjust", str(f), "-o", str(target)], capsys)
    assert code == 2 and target.read_text() == "precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "out.jsonl"]


def test_output_file_written_on_success(tmp_path, capsys):
    target = tmp_path / "out.json"
    code, out, _ = run(["adjust", str(SAMPLES / "gruber6.csv"), "-o", str(target)], capsys)
    assert code == 0 and out == ""
    assert json.loads(target.read_text())["models"][0]["model"] == "gruber6"


def test_table_format_renders(capsys):
    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--format", "table", "-v"],
                       capsys)
    assert code == 0 and "dφ" in out and "P20" in out and "rotation centre" in out


def test_centre_option(capsys):
    _, out, _ = run(["adjust", str(SAMPLES / "gruber6.csv"), "--centre", "base"], capsys)
    c = parse_jsonl(out)[0]["centre"]
    assert (c["x_d"], c["y_d"], c["z_d"], c["mode"]) == (90.0, 0.0, 0.0, "base")
    code, _, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--centre", "nowhere"], capsys)
    assert code == 2 and "--centre" in err


def test_stdin(capsys, monkeypatch):
    import io

    data = (SAMPLES / "gruber6.csv").read_bytes()
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
    code, out, _ = run(["adjust", "-"], capsys)
    assert code == 0 and parse_jsonl(out)[0]["n"] == 6


def test_console_script_and_module_entry_points():
    r = subprocess.run([sys.executable, "-m", "roorient", "--version"], capture_output=True,
                       text=True, check=False)
    assert r.returncode == 0 and "roorient, version" in r.stdout
    r = subprocess.run([sys.executable, "-m", "roorient", "adjust", str(SAMPLES / "gruber6.csv")],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0 and json.loads(r.stdout)["status"] == "ok"
