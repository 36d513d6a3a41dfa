"""Issue 24: through a pseudo-terminal of 80 x 50, no default table of any command on any
sample has a line over 80 columns or a cut number.  One case per command and sample (and
the views the issue names: -v, warnings, --summary, --table1, --strip); the pseudo-terminal
is the one of tests/test_report_width.py."""

from __future__ import annotations

import shutil

import pytest
from conftest import ROOT
from test_report_width import _through_pty

RAW = ["--camera", "samples/raw/camera.yaml", "--marks", "samples/raw/marks.csv"]
BUNDLE = ["--control", "samples/bundle/control.csv", "--sigma-image", "0.005", "--sigma0",
          "1"]
CASES = [
    ["adjust", "samples/gruber6.csv"],
    ["adjust", "samples/model20.csv", "-v"],
    ["adjust", "samples/blunder20.csv", "--snoop", "--sigma0", "1", "-v"],
    ["adjust", "samples/strip.csv"],
    ["adjust", "samples/strip.csv", "--summary"],
    ["adjust", "samples/strip-manifest.yaml"],
    ["orient", "samples/orient_pair.csv"],
    ["orient", "samples/orient_pair.csv", "--sigma0", "0.003"],  # warnings, every outlier
    ["orient", "samples/orient_pair_calgary.csv", "--criterion", "collinearity"],
    ["orient", "samples/orient_pair_calgary.csv", "--criterion", "coplanarity"],
    ["orient", "samples/orient_pair_mismatch.csv"],
    ["orient", "samples/raw/obs.csv", *RAW],
    ["interior", "samples/raw/marks.csv", "--camera", "samples/raw/camera.yaml"],
    ["refine", "samples/raw/obs.csv", *RAW],
    ["strip", "samples/strips/strip6.csv"],
    ["strip", "samples/strips/strip6-blunder.csv", "--snoop"],
    ["strip", "samples/strips/strip6.csv", "--control", "samples/strips/strip6-control.csv",
     "--sigma0", "1"],
    ["bundle", "samples/bundle/obs.csv", *BUNDLE],
    ["bundle", "samples/bundle/blunder.csv", *BUNDLE, "--snoop"],
    ["bundle", "samples/bundle/obs.csv", "--sigma-image", "0.005"],
    ["design"],
    ["design", "samples/model20.csv", "--sigma0", "0.003"],
    ["design", "--layout", "20", "--case", "M", "--sigma0", "0.003", "--angle-unit", "mgon"],
    ["design", "--optimize", "12", "--sigma0", "0.003"],
    ["design", "--table1"],
    ["design", "--table1", "--elements", "independent"],
    ["design", "--sweep"],
    ["design", "--strip", "6", "--layout", "20", "--sigma0", "0.005"],
    ["simulate", "--layout", "20", "--seed", "1"],
]


def _check(code: int, text: str, exits: tuple[int, ...] = (0,)) -> None:
    assert code in exits, text[-400:]
    lines = text.splitlines()
    assert len(lines) > 3, text
    for line in lines:
        assert len(line) <= 80, line
        assert "…" not in line, line


@pytest.mark.parametrize("args", CASES, ids=[" ".join(a[:3]) + f" {i}"
                                             for i, a in enumerate(CASES)])
def test_every_default_table_fits_80_by_50(args, monkeypatch):
    monkeypatch.chdir(ROOT)
    _check(*_through_pty(args))


def test_absolute_fits_80_by_50(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    code, _ = _through_pty(["orient", "samples/orient_pair.csv", "--format", "json", "-o",
                            str(tmp_path / "pair.json")])
    assert code == 0
    shutil.copy(ROOT / "samples/strips/orient_pair-control.csv", tmp_path / "control.csv")
    for extra in ([], ["--sigma0", "1"]):
        _check(*_through_pty(["absolute", str(tmp_path / "pair.json"), "--control",
                              str(tmp_path / "control.csv"), *extra]))
