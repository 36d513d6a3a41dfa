"""`roorient design` and `roorient simulate` from the command line."""

from __future__ import annotations

import json

import pytest
from conftest import parse_jsonl, run, write_csv


def test_table1_json_contract(capsys):
    code, out, err = run(["design", "--table1", "--format", "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert {"rows", "asymptotic"} <= set(doc)
    row = next(r for r in doc["rows"] if r["n"] == 20 and r["case"] == "M")
    for key in ("computed", "printed", "closed_form"):
        assert set(row[key]) == {"a_bz", "a_kappa", "a_phi", "a_omega"}
    assert any(f.startswith("a_phi: printed 1.12") for f in row["flags"])


def test_table1_csv_and_table(capsys):
    code, out, _ = run(["design", "--table1", "--format", "csv"], capsys)
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].startswith("n,case,computed_a_bz")
    assert len(lines) == 1 + 10 + 2
    code, out, _ = run(["design", "--table1", "--format", "table"], capsys)
    assert code == 0 and "closed form" in out and "110" in out


def test_sweep_json_contract(capsys):
    code, out, _ = run(["design", "--sweep", "--steps", "5", "--format", "json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["schema"] == "roorient/sweep/1" and doc["n"] == 20 and len(doc["steps"]) == 5
    step = doc["steps"][2]
    assert set(step) >= {"t", "d", "e", "a_bz", "a_kappa", "a_phi", "a_omega", "Q"}
    assert set(step["Q"]) == {"db_z", "dkappa", "dphi", "domega"}
    assert set(doc["extremes"]) == {"a_bz", "a_kappa", "a_phi", "a_omega"}


def test_design_paper_layout_with_sigma0(capsys):
    code, out, _ = run(["design", "--layout", "42", "--case", "M", "--sigma0", "0.003",
                        "--format", "jsonl"], capsys)
    assert code == 0
    (rec,) = parse_jsonl(out)
    assert rec["n"] == 42
    assert rec["centre"]["z_d"] == pytest.approx(rec["centre"]["z_d_eq11"], rel=1e-12)
    assert rec["normal_max_correlation"] < 1e-12
    for name, q in rec["Q"].items():
        assert rec["std"][name] == pytest.approx(q**0.5 * 0.003)


def test_design_explicit_and_grid(capsys):
    code, out, _ = run(["design", "--d", "40", "--e", "30", "--format", "json"], capsys)
    assert code == 0
    rec = json.loads(out)
    assert rec["n"] == 20  # d' = d, e' = e by default: the 20-point layout, case M
    code, out, _ = run(["design", "--grid", "5,3", "--format", "json"], capsys)
    assert code == 0 and json.loads(out)["n"] == 15


def test_design_layout_file(tmp_path, capsys):
    p = write_csv(tmp_path / "lay.csv", "# base: 90\npoint,x,y,z\n1,0,0,152\n2,90,0,152\n"
                  "3,0,80,152\n4,90,80,152\n5,0,-80,152\n6,90,-80,150\n")
    code, out, err = run(["design", str(p), "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["n"] == 6 and rec["centre"]["z_d_eq11"] is None
    assert rec["normal_max_correlation"] > 0  # one point off the flat terrain


def test_design_bad_input_exit_2(tmp_path, capsys):
    p = write_csv(tmp_path / "bad.csv", "# base: 90\npoint,x,y,z\n1,0,zero,152\n")
    code, _, err = run(["design", str(p)], capsys)
    assert code == 2 and "bad.csv:3" in err and "Traceback" not in err
    code, _, err = run(["design", "--table1", "--sweep"], capsys)
    assert code == 2
    code, _, err = run(["design", "--layout", "20", "--grid", "3,3"], capsys)
    assert code == 2 and "expected one" in err
    code, _, err = run(["design", "--d", "40", "--d-prime", "15"], capsys)
    assert code == 2 and "whole number" in err


def test_design_singular_layout_exit_1(tmp_path, capsys):
    p = write_csv(tmp_path / "line.csv", "# base: 90\npoint,x,y,z\n"
                  + "".join(f"{i},{10 * i},0,152\n" for i in range(6)))
    code, out, err = run(["design", str(p), "--format", "json"], capsys)
    assert code == 1 and json.loads(out)["singular"] is True and "undetermined" in err


def test_optimize_cli(capsys):
    code, out, _ = run(["design", "--optimize", "20", "--grid", "7,7", "--format", "json"],
                       capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["n"] == 20 and len(doc["chosen"]) == 20 and doc["objective"] == "dphi"
    assert [c["layout"] for c in doc["comparisons"]] == ["paper N=20 case A",
                                                         "paper N=20 case M"]


def test_simulate_then_adjust(tmp_path, capsys):
    out_csv = tmp_path / "sim.csv"
    code, _, err = run(["simulate", "--layout", "20", "--seed", "3", "--sigma", "0",
                        "--truth", "dphi=-5,domega=2", "--truth-angle-unit", "mgon",
                        "-o", str(out_csv)], capsys)
    assert code == 0, err
    code, out, err = run(["adjust", str(out_csv), "--format", "jsonl"], capsys)
    assert code == 0, err
    (rec,) = parse_jsonl(out)
    import math

    assert rec["base_elements"]["dphi"]["value"] == pytest.approx(-5e-3 * math.pi / 200,
                                                                 rel=1e-6)
    assert rec["base_elements"]["domega"]["value"] == pytest.approx(2e-3 * math.pi / 200,
                                                                   rel=1e-6)


def test_simulate_strip_and_errors(capsys):
    code, out, _ = run(["simulate", "--layout", "6", "--models", "3", "--seed", "1"], capsys)
    assert code == 0
    lines = [line for line in out.splitlines() if not line.startswith("#")]
    assert lines[0] == "model,point,x,y,z,py" and len(lines) == 1 + 18
    assert "# truth_frame: base" in out
    code, _, err = run(["simulate", "--truth", "dfoo=1"], capsys)
    assert code == 2 and "unknown element" in err
    code, _, err = run(["simulate", "--relief", "500"], capsys)
    assert code == 2 and "relief" in err


def test_optimize_from_candidate_file(tmp_path, capsys):
    rows = "".join(f"c{i}{j},{x},{y},152\n" for i, x in enumerate((0, 30, 60, 90))
                   for j, y in enumerate((-80, -40, 0, 40, 80)))
    p = write_csv(tmp_path / "cand.csv", "# base: 90\npoint,x,y,z\n" + rows)
    code, out, err = run(["design", str(p), "--optimize", "6", "--objective", "det",
                          "--format", "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    got = sorted((c["x"], c["y"]) for c in doc["chosen"])
    assert got == sorted([(0.0, 0.0), (90.0, 0.0), (0.0, 80.0), (90.0, 80.0),
                          (0.0, -80.0), (90.0, -80.0)])
