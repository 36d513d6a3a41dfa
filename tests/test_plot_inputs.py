"""plot on a file that is no parallax file (issue 24): it says what the file is and what to
do with it, instead of "point P003 appears twice"."""

from __future__ import annotations

import pytest
from conftest import SAMPLES, run


@pytest.mark.parametrize("sample, what, hint", [
    ("strips/strip6.csv", "an observation file", "roorient strip FILE"),
    ("raw/obs.csv", "an observation file", "roorient strip FILE"),
    ("raw/marks.csv", "a marks file", "roorient interior FILE"),
    ("orient_pair.csv", "an image pair file", "roorient orient FILE"),
])
def test_plot_names_the_kind_of_file(sample, what, hint, tmp_path, capsys):
    target = tmp_path / "p.png"
    code, out, err = run(["plot", str(SAMPLES / sample), "-o", str(target)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"is {what}" in err and "not a parallax file" in err and hint in err
    assert "appears twice" not in err and not target.exists()
