"""The corpus of bad inputs in tests/corpus/: one line, the file and line, the exit code,
no traceback, and an existing output file left untouched."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import run

CORPUS = Path(__file__).parent / "corpus"

# file -> (exit code, line named in the message, a fragment of what was expected)
BAD = {
    "empty.csv": (2, 1, "expected a header row"),
    "comments_only.csv": (2, 2, "expected a header row"),
    "header_only.csv": (2, 2, "no data rows"),
    "missing_py.csv": (2, 2, "no column 'py'"),
    "duplicate_column.csv": (2, 2, "duplicates column 1"),
    "sigma_and_weight.csv": (2, 2, "expected one of them"),
    "no_header.csv": (2, 2, "looks like data"),
    "binary.csv": (2, 1, "binary"),
    "utf16.csv": (2, 1, "UTF-16 text without a BOM"),  # with a BOM it is decoded
    "long_line.csv": (2, 3, "expected a CSV row of at most"),
    "bad_metadata.csv": (2, 1, "expected a number"),
    "no_base.csv": (2, 2, "has no base"),
    "no_z_no_height.csv": (2, 3, "no z column and no height"),
    "non_numeric.csv": (1, 9, "column 2 ('y'): found 'abc'; expected a number"),
    "nan_value.csv": (1, 9, "found 'nan'; expected a finite number"),
    "inf_value.csv": (1, 6, "found 'inf'; expected a finite number"),
    "absurd_magnitude.csv": (1, 8, "expected a finite number of magnitude below"),
    "mixed_delimiters.csv": (1, 7, "mixed delimiters"),
    "ragged_row.csv": (1, 9, "found 3 fields; expected 4"),
    "duplicate_point.csv": (1, 8, "appears twice"),
    "too_few_points.csv": (1, 3, "expected at least 5"),
    "collinear.csv": (1, 3, "not determined: all points lie on one line y = 40"),
    "coincident.csv": (1, 3, "coincident points"),
    "z_zero.csv": (1, 3, "the paper's z points to the nadir"),
    "z_negative.csv": (1, 3, "use z = -Z"),
    "negative_sigma.csv": (1, 8, "expected a positive number"),
    "base_changes.csv": (1, 3, "expected one base per model"),
    # issue 17: hostile input, round two
    "hostile_escape_id.csv": (1, 9, "found 3 fields; expected 5"),  # F14 (and see below)
    "tiny_scale.csv": (1, 3, "expected lengths of at least 1e-150"),  # F18
}
GOOD = [
    "ok_semicolon_decimal_comma.csv", "ok_bom_crlf.csv", "ok_trailing_delimiters.csv",
    "ok_latin1_names.csv", "ok_unknown_column.csv", "ok_quoted.csv", "ok_tab.csv",
    "ok_blank_delimiter_rows.csv", "ok_blank_point_ids.csv",
    "ok_formula_id.csv",  # F24 (and see below)
    "ok_utf16le_bom.csv", "ok_utf16be_bom.csv",  # issue 12 item 8: decoded
]


def test_every_corpus_file_is_listed():
    listed = set(BAD) | set(GOOD) | {"model_reappears.csv", "hostile_line_separator_ids.csv"}
    assert {p.name for p in CORPUS.glob("*.csv")} == listed


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input(name, tmp_path, capsys):
    code, line, fragment = BAD[name]
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    path = CORPUS / name
    rc, out, err = run(["adjust", str(path), "-o", str(target)], capsys)
    assert rc == code, err
    assert out == ""
    assert "Traceback" not in err
    errors = [ln for ln in err.splitlines() if ln.startswith("roorient: error:")]
    assert errors, err
    assert f"{path}:{line}" in errors[0] and fragment in errors[0], errors[0]
    assert all("\n" not in e for e in errors)
    assert target.read_text() == "precious\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.jsonl"]  # no temporary left


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_to_stdout(name, capsys):
    code = BAD[name][0]
    rc, out, err = run(["adjust", str(CORPUS / name)], capsys)
    assert rc == code and "Traceback" not in err
    if code == 2:
        assert out == ""  # nothing on stdout for an input that could not be read
    else:
        (rec,) = [json.loads(ln) for ln in out.splitlines()]
        assert rec["status"] == "failed" and rec["error"]


@pytest.mark.parametrize("name", GOOD)
def test_awkward_but_legitimate(name, capsys):
    rc, out, err = run(["adjust", str(CORPUS / name)], capsys)
    assert rc == 0, err
    (rec,) = [json.loads(ln) for ln in out.splitlines()]
    assert rec["status"] == "ok" and rec["n"] == 6 and rec["base"] == 90.0


def test_same_numbers_whatever_the_dialect(capsys):
    values = []
    for name in ("ok_semicolon_decimal_comma.csv", "ok_bom_crlf.csv", "ok_tab.csv",
                 "ok_trailing_delimiters.csv", "ok_utf16le_bom.csv", "ok_utf16be_bom.csv"):
        _, out, _ = run(["adjust", str(CORPUS / name)], capsys)
        values.append(json.loads(out)["base_elements"])
    assert all(v == values[0] for v in values)


def test_reappearing_model_is_not_merged(tmp_path, capsys):
    target = tmp_path / "out.jsonl"
    rc, _, err = run(["adjust", str(CORPUS / "model_reappears.csv"), "-o", str(target)], capsys)
    # a run with a failed model leaves -o alone and writes FILE.partial (docs/output.md)
    assert not target.exists()
    recs = [json.loads(ln) for ln in (tmp_path / "out.jsonl.partial").read_text().splitlines()]
    assert rc == 1
    assert [(r["model"], r["status"], r["n"]) for r in recs] == [
        ("A", "ok", 6), ("B", "ok", 6), ("A", "failed", 1)]
    assert "model_reappears.csv:15" in err and "not merged" in err


def test_blank_point_ids_get_the_row_number(capsys):
    rc, out, _ = run(["adjust", str(CORPUS / "ok_blank_point_ids.csv")], capsys)
    rec = json.loads(out)
    assert rc == 0 and [r["point"] for r in rec["residuals"]] == ["P0", "2", "P2", "P3", "5", "P5"]


ESC_ID = "\x1b]0;pwned\x07\x1b[31mEVIL\u202e"


@pytest.mark.parametrize("fmt", ["table", "csv", "jsonl"])
def test_escape_sequences_are_shown_escaped(fmt, capsys):
    """F14: an id holding a terminal title sequence, a colour and a bidi override."""
    rc, text, err = run(["adjust", str(CORPUS / "hostile_escape_id.csv"), "--format", fmt],
                        capsys)
    assert rc == 1
    for raw in ("\x1b", "\x07", "\u202e"):
        assert raw not in err
    assert "model '\\x1b]0;pwned\\x07\\x1b[31mEVIL\\u202e' failed" in err
    if fmt == "jsonl":
        assert json.loads(text)["model"] == ESC_ID  # JSON is data: the id as it is
    else:
        assert "\x1b" not in text and "\\x1b]0;pwned" in text


def test_formula_cells_are_quoted(capsys):
    """F24: a cell a spreadsheet would evaluate gets a leading quote; numbers do not."""
    import csv
    import io

    rc, out, _ = run(["adjust", str(CORPUS / "ok_formula_id.csv"), "--format", "csv"], capsys)
    (row,) = list(csv.DictReader(io.StringIO(out)))
    assert rc == 0 and row["model"] == "'=HYPERLINK(\"http://evil.example\",\"x\")"
    assert float(row["m0"]) > 0 and not row["db_y"].startswith("'")


def test_line_separators_in_ids_round_trip(tmp_path, capsys):
    """F15: roorient's own JSON Lines with U+2028 and \\x1c in ids are read back by plot."""
    pytest.importorskip("matplotlib")
    jl = tmp_path / "r.jsonl"
    rc, _, err = run(["adjust", str(CORPUS / "hostile_line_separator_ids.csv"), "-o", str(jl)],
                     capsys)
    assert rc == 0, err
    recs = [json.loads(ln) for ln in jl.read_text(encoding="utf-8").split("\n") if ln]
    assert [r["model"] for r in recs] == ["A\u2028B", "C\x1cD"]
    rc, _, err = run(["plot", str(jl), "--per-model", str(tmp_path / "pics")], capsys)
    assert rc == 0, err
    assert len(list((tmp_path / "pics").iterdir())) == 2
