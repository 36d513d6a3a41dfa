"""Atomic -o files, Ctrl-C, --debug, unreadable files."""

from __future__ import annotations

import json

import pytest
from conftest import SAMPLES, run
from test_corpus import CORPUS


def test_failure_in_the_middle_of_a_batch_keeps_the_target(tmp_path, capsys):
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    rc, out, err = run(["adjust", str(SAMPLES / "strip.csv"), str(CORPUS / "binary.csv"),
                        "-o", str(target)], capsys)
    assert rc == 2 and out == "" and "binary.csv:1" in err
    assert target.read_text() == "precious\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.jsonl"]


def test_ctrl_c_keeps_the_target_and_removes_the_temporary(tmp_path, capsys, monkeypatch):
    import roorient.adjustment.stream

    real = roorient.adjustment.stream.adjust_chunks  # the batch flow of `adjust` (issue 5)

    def interrupted(*a, **k):
        it = real(*a, **k)
        yield next(it)
        raise KeyboardInterrupt

    monkeypatch.setattr(roorient.adjustment.stream, "adjust_chunks", interrupted)
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    rc, _, err = run(["adjust", str(SAMPLES / "strip.csv"), "-o", str(target)], capsys)
    assert rc == 130 and "interrupted" in err and "Traceback" not in err
    assert target.read_text() == "precious\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.jsonl"]


def test_new_target_written_with_normal_permissions(tmp_path, capsys):
    target = tmp_path / "new.jsonl"
    rc, _, _ = run(["adjust", str(SAMPLES / "strip.csv"), "-o", str(target)], capsys)
    assert rc == 0 and len(target.read_text().splitlines()) == 5
    assert target.stat().st_mode & 0o044  # readable by others, unlike mkstemp's 0600


def test_some_models_failed_target_kept_and_records_in_partial(tmp_path, capsys):
    # the -o rule (docs/output.md): -o FILE is replaced only on exit 0; on exit 1 with
    # something done, the whole output goes to FILE.partial
    target = tmp_path / "out.jsonl"
    target.write_text("old\n")
    rc, _, err = run(["adjust", str(SAMPLES / "gruber6.csv"), str(CORPUS / "too_few_points.csv"),
                      "-o", str(target)], capsys)
    assert rc == 1 and target.read_text() == "old\n"
    assert f"{target} left unchanged; the output is in {target}.partial" in err
    recs = [json.loads(ln) for ln in (tmp_path / "out.jsonl.partial").read_text().splitlines()]
    assert [r["status"] for r in recs] == ["ok", "failed"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.jsonl", "out.jsonl.partial"]


def test_every_model_failed_target_untouched(tmp_path, capsys):
    target = tmp_path / "out.jsonl"
    target.write_text("old\n")
    rc, _, err = run(["adjust", str(CORPUS / "too_few_points.csv"), "-o", str(target)], capsys)
    assert rc == 1 and target.read_text() == "old\n" and "left unchanged" in err


def test_unwritable_output_folder(tmp_path, capsys):
    rc, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "-o",
                        str(tmp_path / "no" / "such" / "out.json")], capsys)
    assert rc == 2 and out == "" and err.count("\n") == 1 and "does not exist" in err


def test_unreadable_file(tmp_path, capsys, monkeypatch):
    import builtins

    real_open = builtins.open
    secret = tmp_path / "secret.csv"
    secret.write_text("x,y,z,py\n")

    def guarded(file, *a, **k):
        if str(file) == str(secret):
            raise PermissionError(13, "Permission denied")
        return real_open(file, *a, **k)

    monkeypatch.setattr(builtins, "open", guarded)
    rc, out, err = run(["adjust", str(secret)], capsys)
    assert rc == 2 and out == "" and "secret.csv" in err and "permission denied" in err


def test_missing_file_and_directory(tmp_path, capsys):
    rc, _, err = run(["adjust", str(tmp_path / "nope.csv")], capsys)
    assert rc == 2 and "nope.csv: no such file" in err
    rc, _, err = run(["adjust", str(tmp_path)], capsys)
    assert rc == 2 and err.count("\n") == 1


def test_debug_shows_the_traceback(capsys):
    # F22 (issue 17): the traceback is shown, and the exit code stays the documented one
    rc, out, err = run(["--debug", "adjust", str(CORPUS / "binary.csv")], capsys)
    assert rc == 2 and out == ""
    assert "Traceback (most recent call last)" in err and "InputError" in err
    assert err.rstrip().splitlines()[-1].startswith("roorient: error:") and "binary" in err


@pytest.mark.parametrize("args,code", [
    (["adjust", "SAMPLE", "--debug"], 2),  # after the command: an unknown option, no traceback
    (["--debug", "adjust", "SAMPLE", "--bogus"], 2),
    (["--debug", "design", "--layout", "6", "--base", "200"], 2),
    (["--debug", "adjust", "SAMPLE", "--format", "json"], 0),
])
def test_debug_keeps_the_exit_codes(capsys, args, code):
    args = [str(SAMPLES / "gruber6.csv") if a == "SAMPLE" else a for a in args]
    rc, _, err = run(args, capsys)
    assert rc == code
    if args[0] != "--debug":
        assert "Traceback" not in err and err.count("\n") == 1 and "--debug" in err


def test_no_nan_in_json(capsys):
    rc, out, _ = run(["adjust", str(SAMPLES / "gruber6.csv"), "--format", "json"], capsys)
    assert "NaN" not in out and "Infinity" not in out
    json.loads(out, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))


def test_json_on_stdout_stays_valid_when_a_later_input_is_unreadable(tmp_path, capsys):
    bad = tmp_path / "abc.csv"
    bad.write_text("a,b,c\n1,2,3\n")
    rc, out, err = run(["adjust", str(SAMPLES / "strip.csv"), str(bad), "--format", "json",
                        "--no-residuals"], capsys)
    assert rc == 2 and "abc.csv:1" in err
    doc = json.loads(out)  # the models before the unreadable file, as a complete document
    assert [m["model"] for m in doc["models"]] == ["M01", "M02", "M03", "M04", "M05"]


def test_partial_strip_keeps_the_target_and_goes_to_partial(tmp_path, capsys):
    # issue 24: `strip gap.csv -o out.json` exited 1 and replaced out.json
    target = tmp_path / "out.json"
    target.write_text("precious\n")
    rc, out, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--photos", "1,2,3,5",
                        "-o", str(target)], capsys)
    assert rc == 1 and out == "" and target.read_text() == "precious\n"
    assert "the strip stopped" in err and f"{target}.partial" in err
    rec = json.loads((tmp_path / "out.json.partial").read_text())
    assert rec["status"] == "partial" and len(rec["models"]) == 2


def test_partial_interior_keeps_the_target(tmp_path, capsys):
    lines = (SAMPLES / "raw" / "marks.csv").read_text().splitlines(keepends=True)
    right = [ln for ln in lines if ln.startswith("R,")]
    marks = tmp_path / "marks.csv"  # photo R keeps 2 marks: it fails, L is oriented
    marks.write_text("".join(ln for ln in lines if not ln.startswith("R,")) + "".join(right[:2]))
    target = tmp_path / "io.json"
    rc, _, err = run(["interior", str(marks), "--camera", str(SAMPLES / "raw" / "camera.yaml"),
                      "-o", str(target)], capsys)
    assert rc == 1 and not target.exists() and "not written" in err
    recs = json.loads((tmp_path / "io.json.partial").read_text())["photos"]
    assert sorted(r["status"] for r in recs) == ["failed", "ok"]
