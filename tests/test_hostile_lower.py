"""Lower items of issue 21's hostile-input round three: a 5000-digit number (or id) makes
a readable message, and a dangling *.csv symlink in a folder or glob is said aloud."""

from __future__ import annotations

import os

import pytest
from conftest import SAMPLES, run

from roorient.errors import shown

HUGE = "9" * 5000


def test_shown_cuts_a_long_value_and_says_how_long():
    assert shown("12.5") == "'12.5'"
    assert shown(HUGE) == f"'{'9' * 37}'... (5000 characters)"


@pytest.mark.parametrize("case", ["cell", "meta", "flag", "id"])
def test_a_5000_digit_value_makes_a_readable_message(tmp_path, capsys, case):
    f = tmp_path / "g.csv"
    body = (SAMPLES / "gruber6.csv").read_text()
    args = ["adjust", str(f)]
    if case == "cell":
        f.write_text("point,x,y,z,py\n1,0,0,150,0.01\n2,90,0,150," + HUGE + "\n")
    elif case == "meta":
        f.write_text(f"# base: {HUGE}\n" + body.replace("# base:", "# was:"))
    elif case == "flag":
        f.write_text(body)
        args += ["--alpha", HUGE]
    else:
        pid = "P" * 5000
        f.write_text(f"point,x,y,z,py\n{pid},0,0,150,0.01\n{pid},90,0,150,0.02\n")
    code, _, err = run(args, capsys)
    assert code in (1, 2)
    line = err.strip().splitlines()[0]
    assert len(line) < 400, line
    assert "... (5000 characters)" in line


def test_a_dangling_csv_symlink_in_a_folder_or_glob_is_a_warning(tmp_path, capsys):
    (tmp_path / "g.csv").write_text((SAMPLES / "gruber6.csv").read_text())
    os.symlink(tmp_path / "gone.csv", tmp_path / "z.csv")
    note = f"{tmp_path / 'z.csv'}: a symbolic link to {tmp_path / 'gone.csv'}, which does " \
           "not exist; skipped"
    for arg in (str(tmp_path), str(tmp_path / "*.csv"), str(tmp_path / "**" / "*.csv")):
        code, out, err = run(["adjust", arg, "--format", "csv"], capsys)
        assert code == 0, err
        assert note in err and out.count("\ng,ok,") == 1
    (tmp_path / "g.csv").unlink()
    code, _, err = run(["adjust", str(tmp_path)], capsys)
    assert code == 2 and "holds no *.csv file (only 1 symbolic link to nothing)" in err
