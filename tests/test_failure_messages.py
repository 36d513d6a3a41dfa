"""Exit 1 follows the one -o rule of docs/output.md for every command (issue 24): FILE is
left unchanged and stderr says so; a partial record says what failed."""

from __future__ import annotations

import json

from conftest import SAMPLES, run


def _first_lines(src, dst, n):
    dst.write_text("".join(src.read_text().splitlines(keepends=True)[:n]))
    return dst


def test_a_strip_whose_control_fails_says_so_in_its_partial_record(tmp_path, capsys):
    control = _first_lines(SAMPLES / "strips" / "strip6-control.csv", tmp_path / "c.csv", 5)
    out = tmp_path / "s.json"
    out.write_text("old")
    code, _, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--control",
                        str(control), "--format", "json", "-o", str(out)], capsys)
    assert code == 1
    assert out.read_text() == "old" and f"{out} left unchanged" in err
    rec = json.loads((tmp_path / "s.json.partial").read_text())
    assert rec["status"] == "partial"
    assert "could not be oriented to this control" in rec["error"]
    assert "expected at least 7" in rec["error"] and "c.csv" in rec["error"]
    assert "absolute" not in rec


def test_a_clean_strip_record_has_no_error(tmp_path, capsys):
    code, out, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--control",
                          str(SAMPLES / "strips" / "strip6-control.csv"), "--format",
                          "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["status"] == "ok" and "error" not in rec


def test_absolute_that_fails_leaves_the_output_unchanged(tmp_path, capsys):
    model = tmp_path / "m.json"
    code, out, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--format", "json",
                          "-o", str(model)], capsys)
    assert code == 0, err
    control = _first_lines(SAMPLES / "strips" / "orient_pair-control.csv",
                           tmp_path / "c.csv", 6)
    target = tmp_path / "a.json"
    target.write_text("old")
    code, _, err = run(["absolute", str(model), "--control", str(control), "-o",
                        str(target)], capsys)
    assert code == 1
    assert "expected at least 7" in err
    assert f"{target} left unchanged" in err and target.read_text() == "old"
    assert "Traceback" not in err


def test_bundle_that_fails_leaves_the_output_unchanged(tmp_path, capsys):
    obs = _first_lines(SAMPLES / "bundle" / "obs.csv", tmp_path / "one.csv", 30)  # one photo
    target = tmp_path / "b.json"
    target.write_text("old")
    code, _, err = run(["bundle", str(obs), "-o", str(target)], capsys)
    assert code == 1
    assert "nothing to adjust" in err
    assert f"{target} left unchanged" in err and target.read_text() == "old"
    missing = tmp_path / "new.json"
    code, _, err = run(["bundle", str(obs), "-o", str(missing)], capsys)
    assert code == 1 and f"{missing} not written" in err and not missing.exists()
