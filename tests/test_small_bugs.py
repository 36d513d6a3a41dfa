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
