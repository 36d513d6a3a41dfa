"""Inputs of a batch: stdin, directories, globs, several files, YAML strip manifests."""

from __future__ import annotations

import io
import subprocess
import sys

import pytest
from conftest import SAMPLES, parse_jsonl
from test_batch import run, strip_text

from roorient.errors import InputError
from roorient.io.manifest import read_manifest


@pytest.fixture
def folder(tmp_path):
    d = tmp_path / "strip"
    d.mkdir()
    text = strip_text(n_models=6, sizes=(12,))
    lines = text.splitlines()
    head = lines[:3]
    for k in range(3):  # three files of two models each
        rows = lines[3 + k * 24: 3 + (k + 1) * 24]
        (d / f"part{k}.csv").write_text("\n".join(head + rows) + "\n")
    (d / "notes.txt").write_text("not a CSV\n")
    return d


def models_of(out):
    return [r["model"] for r in parse_jsonl(out)]


def test_directory_means_its_csv_files_in_order(folder, capsys):
    code, out, err = run(["adjust", str(folder), "--format", "jsonl"], capsys)
    assert code == 0, err
    assert models_of(out) == [f"M{k:03d}" for k in range(6)]
    assert {r["source"] for r in parse_jsonl(out)} == {str(folder / f"part{k}.csv")
                                                        for k in range(3)}


def test_glob_pattern(folder, capsys):
    code, out, _ = run(["adjust", str(folder / "part[02].csv"), "--format", "jsonl"], capsys)
    assert code == 0 and models_of(out) == ["M000", "M001", "M004", "M005"]


def test_several_files_and_stdin(folder, capsys, monkeypatch):
    data = (folder / "part1.csv").read_bytes()
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
    code, out, _ = run(["adjust", str(folder / "part0.csv"), "-", "--format", "jsonl"], capsys)
    recs = parse_jsonl(out)
    assert code == 0 and models_of(out) == ["M000", "M001", "M002", "M003"]
    assert recs[2]["source"] == "<stdin>"


def test_stdin_through_a_real_pipe():
    data = (SAMPLES / "strip.csv").read_bytes()
    r = subprocess.run([sys.executable, "-m", "roorient", "adjust", "-", "--no-residuals"],
                       input=data, capture_output=True, check=False)
    assert r.returncode == 0
    recs = parse_jsonl(r.stdout.decode())
    assert len(recs) == 5 and all(x["status"] == "ok" for x in recs)
    assert r.stderr == b""  # no progress bar on a pipe


def test_empty_directory_and_unmatched_glob_exit_2(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    code, out, err = run(["adjust", str(tmp_path / "empty")], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "no *.csv" in err
    code, out, err = run(["adjust", str(tmp_path / "nothing*.csv")], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "no file matches" in err


def test_unreadable_file_in_a_batch_stops_it_with_exit_2(folder, capsys):
    (folder / "part1.csv").write_text("nothing useful\n")
    target = folder.parent / "out.jsonl"
    code, out, err = run(["adjust", str(folder), "-o", str(target)], capsys)
    assert code == 2 and not target.exists() and "part1.csv:1" in err
    assert err.count("\n") == 1


def manifest(folder, body):
    p = folder / "strip.yaml"
    p.write_text(body)
    return p


def test_manifest_models_files_base_height(folder, capsys):
    # part2 without its base line: the manifest gives it
    text = (folder / "part2.csv").read_text().replace("# base: 90.0\n", "")
    (folder / "part2.csv").write_text(text)
    # a file of one model without z and without a model column: height from the manifest
    (folder / "flat.csv").write_text("point,x,y,py\n" + "".join(
        f"{i},{x},{y},0.01\n" for i, (x, y) in
        enumerate([(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)], 1)))
    p = manifest(folder, """\
strip: test strip
defaults:
  base: "8.8e1"        # a string, coerced
models:
  - file: part0.csv
  - file: part1.csv
    model: M003
    base: 92
  - file: part2.csv
  - file: flat.csv
    model: F1
    height: 152
""")
    code, out, err = run(["adjust", str(p), "--format", "jsonl", "--no-residuals"], capsys)
    assert code == 0, err
    recs = parse_jsonl(out)
    assert [r["model"] for r in recs] == ["M000", "M001", "M003", "M004", "M005", "F1"]
    assert [r["base"] for r in recs] == [88.0, 88.0, 92.0, 88.0, 88.0, 88.0]
    assert recs[-1]["n"] == 6 and recs[-1]["centre"]["z_d"] > 150
    # --base on the command line takes precedence over the manifest
    code, out, _ = run(["adjust", str(p), "--base", "95", "--no-residuals"], capsys)
    assert {r["base"] for r in parse_jsonl(out)} == {95.0}


def test_manifest_model_not_in_file_is_a_failed_record(folder, capsys):
    p = manifest(folder, "models:\n  - file: part0.csv\n    model: M009\n")
    code, out, _ = run(["adjust", str(p)], capsys)
    (rec,) = parse_jsonl(out)
    assert code == 1 and rec["status"] == "failed" and "M009" in rec["error"]
    assert "line 2" in rec["error"]


@pytest.mark.parametrize("body, line, words", [
    ("models:\n  - file: a.csv\n    base: ninety\n", 3, "'base' is 'ninety'"),
    ("models:\n  - file: a.csv\n    base: -1\n", 3, "positive"),
    ("models:\n  - file: a.csv\n    colour: red\n", 3, "unknown key 'colour'"),
    ("defaults:\n  base: 90\n", 1, "no 'models:'"),
    ("models:\n  - base: 90\n", 2, "no 'file'"),
    ("models: [a.csv\n", 2, "not valid YAML"),
    ("strip: s\nmodels: []\n", 2, "not a list"),
])
def test_manifest_errors_name_file_and_line(tmp_path, capsys, body, line, words):
    p = tmp_path / "m.yaml"
    p.write_text(body)
    with pytest.raises(InputError) as exc:
        read_manifest(p)
    assert exc.value.line == line and words in exc.value.message
    code, out, err = run(["adjust", str(p)], capsys)
    assert code == 2 and out == "" and f"m.yaml:{line}" in err and err.count("\n") == 1


def test_shipped_sample_manifest(capsys):
    code, out, err = run(["adjust", str(SAMPLES / "strip-manifest.yaml"), "--no-residuals"],
                         capsys)
    assert code == 0, err
    recs = parse_jsonl(out)
    assert len(recs) >= 3 and all(r["status"] == "ok" for r in recs)


def test_jsonl_streams_out_before_the_input_ends():
    """The first records arrive on stdout while stdin is still open."""
    import select

    text = strip_text(n_models=2000, sizes=(12,)).encode()
    assert len(text) > 3 * 65536
    proc = subprocess.Popen([sys.executable, "-m", "roorient", "adjust", "-", "--no-residuals",
                             "--format", "jsonl"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert proc.stdin is not None and proc.stdout is not None
        proc.stdin.write(text[: 3 * 65536])
        proc.stdin.flush()
        ready, _, _ = select.select([proc.stdout], [], [], 60)
        assert ready, "no record came out while the input was open"
        first = proc.stdout.readline()
        assert b'"status":"ok"' in first
        import threading

        def feed() -> None:  # in a thread: the child's stdout must be drained meanwhile
            assert proc.stdin is not None
            proc.stdin.write(text[3 * 65536:])
            proc.stdin.close()

        feeder = threading.Thread(target=feed)
        feeder.start()
        rest = proc.stdout.read()
        feeder.join()
        assert proc.wait(60) == 0
    finally:
        proc.kill()
    assert len(parse_jsonl((first + rest).decode())) == 2000


def test_progress_bar_draws_only_when_asked(capsys):
    from roorient.cli.progress import progress

    with progress() as bar:  # stderr is not a terminal here
        bar.advance(10, 1)
    assert capsys.readouterr().err == ""
    with progress(enabled=True) as bar:
        bar.advance(10, 1)
        assert bar.done == 10 and bar.failed == 1


def test_a_base_from_the_environment_or_a_config_yields_to_a_manifest_entry(
        tmp_path, capsys, monkeypatch):
    """flag > manifest entry > environment > config > the file's own (a stale ROORIENT_BASE
    must not change the models a manifest gives a base)."""
    import json

    from conftest import SAMPLES, run

    manifest = SAMPLES / "strip-manifest.yaml"

    def bases(*args):
        code, out, _ = run(["adjust", str(manifest), "--format", "jsonl", *args], capsys)
        assert code == 0
        return {r["model"]: r["base"] for r in map(json.loads, out.splitlines())}

    plain = bases()
    assert plain["model20"] == 90.0 and plain["G6"] == 90.0 and plain["M01"] == 88.0
    monkeypatch.setenv("ROORIENT_BASE", "100")
    assert bases() == plain
    assert set(bases("--base", "95").values()) == {95.0}  # the flag wins over everything
    monkeypatch.delenv("ROORIENT_BASE")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "roorient.yaml").write_text("base: 100\n")
    assert bases() == plain
    single = tmp_path / "g6.csv"
    single.write_text((SAMPLES / "gruber6.csv").read_text())  # '# base: 90.0' in the file
    code, out, _ = run(["adjust", str(single), "--format", "jsonl"], capsys)
    assert code == 0 and json.loads(out)["base"] == 100.0  # config > the file's own
