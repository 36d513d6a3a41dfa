"""``roorient orient`` on the command line, and the image-coordinate reader."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from _orient_data import BX, FOCAL, images, layout, totals
from conftest import run

from roorient.errors import InputError
from roorient.io.images import read_image_pair

TRUTH = totals(4.0, -3.0, 3.0, -4.0, 5.0)


def write_pair(path: Path, truth=TRUTH, n=15, header="point,x1,y1,x2,y2", focal=True,
               extra="") -> Path:
    x1, y1, x2, y2 = images(truth, seed=3, n=n)
    lines = ["# a test pair"] + ([f"# focal: {FOCAL}"] if focal else []) + ["# unit: mm"]
    lines.append(header)
    lines += [f"P{i},{float(a)!r},{float(b)!r},{float(c)!r},{float(d)!r}{extra}"
              for i, (a, b, c, d) in
              enumerate(zip(x1, y1, x2, y2))]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_json_contract(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    code, out, err = run(["orient", str(f), "--bx", str(BX), "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["schema"] == "roorient/orient/1" and rec["status"] == "ok"
    assert set(rec["elements"]) == {"by", "bz", "omega", "phi", "kappa"}
    for name, value in zip(("by", "bz", "omega", "phi", "kappa"), TRUTH):
        e = rec["elements"][name]
        assert set(e) == {"value", "std", "std_image", "std_interior"}
        assert e["std_interior"] is None and e["std"] == e["std_image"]  # a pair file
        assert abs(e["value"] - value) < 1e-8 * (BX if name in ("by", "bz") else 1)
    assert rec["bx"] == BX and rec["focal"] == FOCAL and rec["converged"] is True
    assert rec["iterations"] == len(rec["history"]) and rec["tolerance"] == 1e-10
    assert rec["units"]["angle"] == "rad" and "Kraus" in rec["convention"]["model"]
    X, Y, Z = layout(3)
    pts = rec["points"]
    assert [p["point"] for p in pts] == [f"P{i}" for i in range(15)]
    assert np.allclose([p["Z"] for p in pts], Z, atol=1e-7)
    assert all(abs(p["py"]) < 1e-8 for p in pts)
    assert len(rec["residuals"]) == 15 and rec["adjustment"]["schema"] == "roorient/adjust/1"


def test_angle_unit_and_tol_are_applied(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    code, out, _ = run(["orient", str(f), "--bx", str(BX), "--format", "json",
                        "--angle-unit", "deg", "--tol", "1e-6"], capsys)
    assert code == 0
    rec = json.loads(out)
    assert rec["units"]["angle"] == "deg" and rec["tolerance"] == 1e-6
    assert rec["elements"]["kappa"]["value"] == pytest.approx(5.0, abs=1e-3)
    assert rec["history"][-1]["max_correction"] < 1e-6


def test_aliases_semicolons_and_sigma_column(tmp_path, capsys):
    f = tmp_path / "pair.csv"
    x1, y1, x2, y2 = images(TRUTH, seed=3)
    rows = [f"{i};{a:.9f};{b:.9f};{c:.9f};{d:.9f};0,005".replace(".", ",")
            for i, (a, b, c, d) in enumerate(zip(x1, y1, x2, y2))]
    f.write_text(f"# focal: {FOCAL}\nid;xl;yl;xr;yr;sigma\n" + "\n".join(rows) + "\n")
    code, out, err = run(["orient", str(f), "--format", "jsonl"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["weighting"] == "sigma" and "ratio" in rec["units"]["m0"]
    assert rec["elements"]["omega"]["value"] == pytest.approx(TRUTH[2], abs=1e-8)


def test_csv_output_one_row(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    code, out, _ = run(["orient", str(f), "--format", "csv"], capsys)
    assert code == 0
    lines = out.strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith("model,status,n,redundancy,focal,bx,by,")


def test_table_output(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    code, out, _ = run(["orient", str(f), "--format", "table"], capsys)
    assert code == 0 and "converged" in out and "Kraus" in out and "κ" in out


def test_output_file_atomic(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    target = tmp_path / "out.json"
    code, out, _ = run(["orient", str(f), "-o", str(target)], capsys)
    assert code == 0 and out == ""
    assert json.loads(target.read_text())["status"] == "ok"


def test_non_convergence_exit_1_with_history(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    code, out, err = run(["orient", str(f), "--max-iter", "1", "--format", "json"], capsys)
    assert code == 1
    assert "did not converge in 1 iterations" in err and err.count("\n") == 1
    rec = json.loads(out)
    assert rec["status"] == "failed" and rec["converged"] is False
    assert len(rec["history"]) == 1


def test_too_few_points_exit_1(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv", n=4)
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    assert code == 1
    assert "has 4 points; expected at least 5" in err
    assert json.loads(out)["status"] == "failed"


def test_bad_row_names_the_line(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    text = f.read_text().splitlines()
    text[6] = "P2,1.0,abc,3.0,4.0"
    f.write_text("\n".join(text) + "\n")
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    assert code == 1
    assert f"{f}:7: column 3 ('y1'): found 'abc'; expected a number" in err


def test_missing_focal_and_missing_column_exit_2(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv", focal=False)
    code, out, err = run(["orient", str(f)], capsys)
    assert code == 2 and out == "" and "no focal length; give --focal" in err
    g = write_pair(tmp_path / "bad.csv", header="point,x1,y1,x2,q")
    code, out, err = run(["orient", str(g)], capsys)
    assert code == 2 and "header has no column 'y2'" in err and f"{g}:4:" in err


def test_usage_errors_exit_2(tmp_path, capsys):
    f = write_pair(tmp_path / "pair.csv")
    code, _, err = run(["orient", str(f), "--focal", "-3"], capsys)
    assert code == 2 and "--focal" in err
    code, _, err = run(["orient", str(tmp_path / "nope.csv")], capsys)
    assert code == 2 and "no such file" in err


def test_reader_accepts_primes_and_tabs(tmp_path):
    f = tmp_path / "p.txt"
    f.write_text("# c: 100\n# bx: 50\npoint\tx'\ty'\tx''\ty''\n1\t1\t2\t3\t4\n")
    pair = read_image_pair(f)
    assert pair.focal == 100 and pair.bx == 50 and pair.points == ("1",)
    assert pair.x2[0] == 3 and pair.y2[0] == 4


def test_reader_duplicate_point_and_empty(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("point,x1,y1,x2,y2\na,1,2,3,4\na,1,2,3,4\n")
    pair = read_image_pair(f)
    assert pair.error is not None and "appears twice" in pair.error and pair.error_line == 3
    g = tmp_path / "e.csv"
    g.write_text("# only comments\n")
    # the one table reader's message, as for a parallax file of only comments
    with pytest.raises(InputError, match="only comments; expected a header row"):
        read_image_pair(g)


def test_sample_file_runs(capsys):
    sample = Path(__file__).parent.parent / "samples" / "orient_pair.csv"
    code, out, err = run(["orient", str(sample), "--bx", "92", "--format", "json",
                          "--angle-unit", "deg"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    # the truth written by scripts/make_orient_sample.py, within 3.5 std
    truth = {"by": 2.5, "bz": -1.8, "omega": 2.0, "phi": -1.5, "kappa": 3.0}
    for k, v in truth.items():
        e = rec["elements"][k]
        assert abs(e["value"] - v) < 3.5 * e["std"], (k, e, v)


def test_reader_refuses_unsplittable_lines_cleanly(tmp_path):
    f = tmp_path / "p.csv"
    f.write_bytes(b'point,x1,y1,x2,y2\na,1,2,3,4\x01\r"\n')
    pair = read_image_pair(f)
    assert pair.error is not None and "expected a number" in pair.error
    assert pair.error_line == 2
    g = tmp_path / "q.csv"
    g.write_bytes(b'\x01\r"\n')
    with pytest.raises(InputError):
        read_image_pair(g)


@pytest.mark.parametrize("extra_args,n,status", [
    ([], 15, "ok"), (["--max-iter", "1"], 15, "failed"), ([], 4, "failed"),
    (["--no-residuals"], 15, "ok"),
])
def test_records_match_the_json_schema(tmp_path, capsys, extra_args, n, status):
    import jsonschema

    from roorient.relative.result import record_schema
    from roorient.result import record_schema as adjust_schema

    f = write_pair(tmp_path / "pair.csv", n=n)
    code, out, _ = run(["orient", str(f), "--format", "jsonl", *extra_args], capsys)
    rec = json.loads(out)
    assert rec["status"] == status and code == (0 if status == "ok" else 1)
    jsonschema.validate(rec, record_schema())
    if "adjustment" in rec:
        jsonschema.validate(rec["adjustment"], adjust_schema())
