"""Issue 12 item 9: the small bugs a new user met, each with a test."""

from __future__ import annotations

import json

from conftest import run


def test_z_not_positive_names_file_and_line_in_their_fields(capsys):
    code, out, err = run(["adjust", "tests/corpus/z_zero.csv", "--format", "jsonl"], capsys)
    assert code == 1
    rec = json.loads(out)
    assert rec["source"] == "tests/corpus/z_zero.csv"  # the file, not "file:line"
    assert rec["line"] == 3  # the first row with z <= 0
    assert rec["error"].startswith("tests/corpus/z_zero.csv:3: z is 0; expected z > 0")


def test_z_not_positive_without_lines_names_the_point():
    import numpy as np

    from roorient.adjustment.prepare import check_chunk
    from roorient.adjustment.stream import AdjustOptions
    from roorient.io.parallax import ParsedModel

    x = np.array([0.0, 90, 0, 90, 0, 90])
    y = np.array([0.0, 0, 80, 80, -80, -80])
    z = np.array([150.0, 150, -1, 150, 150, 150])
    m = ParsedModel(name="m", source=None, points=tuple("ABCDEF"), x=x, y=y, z=z,
                    py=np.zeros(6))
    errors, _ = check_chunk([m], AdjustOptions(base=90))
    assert errors[0] is not None and errors[0].line is None
    assert str(errors[0]).startswith("m: point C: z is -1; expected z > 0")


def test_no_arguments_prints_the_usage_and_help(capsys):
    code, out, err = run([], capsys)
    assert code == 2  # as click's own no_args_is_help does
    assert "error:" not in err
    assert err.startswith("Usage: roorient [OPTIONS] COMMAND [ARGS]...\n")
    lines = err.splitlines()
    assert "Commands:" in lines and len(lines) > 10  # the help, as --help prints it


def test_help_shows_the_whole_simulate_line(capsys):
    code, out, _ = run(["--help"], capsys)
    assert code == 0
    line = next(x for x in out.splitlines() if x.strip().startswith("simulate"))
    assert "eq. (1)" in line and not line.rstrip().endswith("eq.")


def test_an_underflowing_p_value_is_not_printed_as_zero(capsys):
    code, out, _ = run(["adjust", "samples/model20.csv", "--sigma0", "0.003", "--format",
                        "jsonl"], capsys)
    assert json.loads(out)["global_test"]["p_value"] == 0.0  # underflowed
    for extra in ([], ["-v"]):
        code, out, _ = run(["adjust", "samples/model20.csv", "--sigma0", "0.003", "--format",
                            "table", *extra], capsys)
        assert "p < 1e-300" in out and "p = 0\n" not in out and "p = 0 " not in out


def test_absolute_report_spells_an_underflowing_p_value(tmp_path, capsys):
    from test_absolute import _files

    model, ctl = _files(tmp_path, blunder=50.0)  # a 50 m blunder against 0.02 m: p = 0
    code, out, _ = run(["absolute", str(model), "--control", str(ctl), "--sigma0", "1",
                        "--format", "json"], capsys)
    assert json.loads(out)["statistics"]["global_test"]["p_value"] == 0.0
    code, out, _ = run(["absolute", str(model), "--control", str(ctl), "--sigma0", "1",
                        "--format", "table"], capsys)
    assert "p < 1e-300" in out and "p = 0 " not in out


def test_the_matplotlib_hint_works_from_a_checkout():
    from roorient.plot.canvas import INSTALL_HINT

    assert "pip install 'roorient[plot]'" in INSTALL_HINT
    assert "pip install '.[plot]'" in INSTALL_HINT  # the README installs with `pip install .`


def test_plot_model_of_json_lines_checks_only_that_model(tmp_path, capsys):
    lean = tmp_path / "lean.jsonl"
    code, out, _ = run(["adjust", "samples/strip.csv", "--format", "jsonl", "--no-residuals"],
                       capsys)
    lean.write_text(out)
    code, _, err = run(["plot", str(lean), "--model", "M02", "-o", str(tmp_path / "a.svg")],
                       capsys)
    assert code == 2 and "'M02' has no residuals" in err and "M01" not in err
    # a strip whose first model failed: --model M02 draws M02 without a word about M01
    full = tmp_path / "full.jsonl"
    code, out, _ = run(["adjust", "samples/strip.csv", "--format", "jsonl"], capsys)
    recs = [json.loads(x) for x in out.splitlines()]
    recs[0] = {**recs[0], "status": "failed", "error": "broken"}
    full.write_text("\n".join(json.dumps(r) for r in recs) + "\n")
    code, _, err = run(["plot", str(full), "--model", "M02", "-o", str(tmp_path / "b.svg")],
                       capsys)
    assert code == 0 and err == "" and (tmp_path / "b.svg").stat().st_size > 0


def test_plot_quotes_a_layout_header_as_written(tmp_path, capsys):
    f = tmp_path / "lay.csv"
    f.write_text("# base: 90\npoint,x,z\n1,0,150\n")
    code, _, err = run(["plot", str(f), "-o", str(tmp_path / "l.svg")], capsys)
    assert code == 2
    assert "found 'point,x,z'" in err and ",py" not in err and "py" not in err.split(";")[1]


def test_an_orient_pair_of_four_points_names_its_lines(tmp_path, capsys):
    f = tmp_path / "p4.csv"
    rows = open("samples/orient_pair.csv", encoding="utf-8").read().splitlines()
    head = [r for r in rows if not r.startswith("P")]
    f.write_text("\n".join(head + [r for r in rows if r.startswith("P")][:4]) + "\n")
    first = len(head) + 1
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    rec = json.loads(out)
    assert code == 1 and rec["line"] == first
    assert rec["error"] == (f"{f}:{first}: pair 'p4' has 4 points; expected at least 5 to "
                            f"determine by, bz, omega, phi, kappa (lines {first}-{first + 3})")


def test_no_spinner_beside_a_report_on_the_same_terminal(monkeypatch):
    import sys

    from roorient.cli import progress as prog

    monkeypatch.setattr(prog, "_tty", lambda stream: True)  # stdout and stderr terminals
    with prog.progress() as bar:
        assert isinstance(bar, prog._Quiet)  # the report on stdout is the progress
    with prog.progress(stdout_used=False) as bar:  # -o FILE: the spinner on stderr
        assert isinstance(bar, prog._Bar)
    monkeypatch.setattr(prog, "_tty", lambda stream: stream is sys.stderr)
    with prog.progress() as bar:  # stdout a pipe or file
        assert isinstance(bar, prog._Bar)


def test_markup_in_ids_is_printed_as_written(tmp_path, capsys):
    """rich took '[bold]' in a point id for markup: every id goes through show_id."""
    f = tmp_path / "pair.csv"
    text = open("samples/orient_pair.csv", encoding="utf-8").read()
    f.write_text(text.replace("P01,", "[bold]P01,").replace("P02,", "[red]x[/red],"))
    code, out, _ = run(["orient", str(f), "--format", "table"], capsys)
    assert code == 0 and "[bold]P01" in out and "[red]x[/red]" in out
    g = tmp_path / "m.csv"
    text = open("samples/model20.csv", encoding="utf-8").read()
    g.write_text(text.replace("P01,", "[bold]P01,"))
    code, out, _ = run(["adjust", str(g), "--format", "table", "-v"], capsys)
    assert code == 0 and out.count("[bold]P01") >= 2  # residuals and MDB effect tables
