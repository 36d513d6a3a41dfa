"""Issue 12 item 6: the mistakes that passed silently give one warning line on stderr
and in the record's ``warnings``; the samples stay silent."""

from __future__ import annotations

import json

import pytest
from conftest import run

SAMPLES_ARGS = [["samples/model20.csv"], ["samples/gruber6.csv"], ["samples/blunder20.csv"],
                ["samples/strip.csv"], ["samples/model20.csv", "--sigma0", "1"],
                ["samples/blunder20.csv", "--sigma0", "1", "--snoop"]]


def micrometre_parallaxes(tmp_path):
    """model20 with p_y written in µm while x, y, z stay in mm (a unit mix-up)."""
    out = []
    for line in open("samples/model20.csv", encoding="utf-8").read().splitlines():
        if line.startswith("P"):
            f = line.split(",")
            f[4] = repr(float(f[4]) * 1000.0)
            f[5] = repr(float(f[5]) * 1000.0)
            line = ",".join(f)
        out.append(line)
    path = tmp_path / "um.csv"
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path


def test_unit_mix_up_warns(tmp_path, capsys):
    path = micrometre_parallaxes(tmp_path)
    code, out, err = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert code == 0
    rec = json.loads(out)
    hits = [w for w in rec["warnings"] if "linear range of eq. (1)" in w]
    assert len(hits) == 1 and "same unit" in hits[0]
    lines = [line for line in err.splitlines() if "linear range" in line]
    assert len(lines) == 1 and lines[0].startswith("roorient: warning: model 'um':")
    code, out, _ = run(["adjust", str(path), "--format", "table"], capsys)
    assert "linear range of eq. (1)" in out


def test_sigma0_with_a_sigma_column_warns(capsys):
    code, out, err = run(["adjust", "samples/model20.csv", "--sigma0", "0.003", "--format",
                          "jsonl"], capsys)
    rec = json.loads(out)
    assert rec["global_test"]["passed"] is False
    hits = [w for w in rec["warnings"] if "sigma0 should be about 1" in w]
    assert len(hits) == 1 and "m0/sigma0 = 385" in hits[0]
    assert sum("sigma0 should be about 1" in line for line in err.splitlines()) == 1


@pytest.mark.parametrize("args", SAMPLES_ARGS, ids=[" ".join(a) for a in SAMPLES_ARGS])
def test_samples_stay_silent(args, capsys):
    code, out, err = run(["adjust", *args, "--format", "jsonl"], capsys)
    assert code == 0
    assert "warning" not in err
    for line in out.splitlines():
        rec = json.loads(line)
        assert not [w for w in rec["warnings"] if "linear range" in w or "sigma0 should" in w]
