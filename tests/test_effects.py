"""Issue 15: the MDB effects on the elements (10 numbers a residual) are behind --effects;
every full record has Baarda's one-number external reliability of each residual."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import SAMPLES, parse_jsonl, run

from roorient.stats import Levels


def records(capsys, *args):
    code, out, err = run(["adjust", *args, "--format", "jsonl"], capsys)
    assert code in (0, 1), err
    return parse_jsonl(out)


@pytest.mark.parametrize("sample", ["model20.csv", "blunder20.csv", "gruber6.csv"])
def test_external_reliability_is_the_largest_effect_in_units_of_std(sample, capsys):
    """delta0 sqrt((1 - r) / r) against its definition: max over c of |c^T e| / sigma(c^T x)
    for the MDB effect e = Q a^T p MDB, i.e. sqrt(e^T Q^-1 e) / sigma0 (Cauchy-Schwarz),
    from the record's own effect vector and cofactor matrix."""
    rec = records(capsys, str(SAMPLES / sample), "--effects", "--sigma0", "1")[0]
    q = np.array(rec["cofactor"])
    sigma0 = rec["sigma0"]["value"]
    names = ("db_y", "db_z", "dkappa", "dphi", "domega")
    checked = 0
    for res in rec["residuals"]:
        if res["external"] is None:
            continue
        e = np.array([res["mdb_effect"][k] for k in names])
        want = float(np.sqrt(e @ np.linalg.solve(q, e))) / sigma0
        assert res["external"] == pytest.approx(want, rel=1e-7)
        assert res["external"] == pytest.approx(
            Levels().delta0 * np.sqrt((1 - res["r"]) / res["r"]), rel=1e-12)
        checked += 1
    assert checked >= 6


def test_effects_are_behind_the_flag_and_nothing_else_changes(capsys):
    path = str(SAMPLES / "strip.csv")
    plain = records(capsys, path)
    full = records(capsys, path, "--effects")
    assert len(plain) == len(full) > 1
    for a, b in zip(plain, full):
        for res in a.get("residuals", []):
            assert "mdb_effect" not in res and "mdb_effect_base" not in res
        for res in b.get("residuals", []):
            eff, base = res.pop("mdb_effect"), res.pop("mdb_effect_base")
            # eq. (2) leaves the angles as they are: their effects are the same
            assert [eff[k] for k in ("dkappa", "dphi", "domega")] == \
                [base[k] for k in ("dkappa", "dphi", "domega")]
        assert a == b


def test_effects_in_a_strip_are_the_effects_of_each_model_alone(tmp_path, capsys):
    """The stacked encoder writes the same text as a model alone (one encoder)."""
    strip = records(capsys, str(SAMPLES / "strip.csv"), "--effects")
    text = (SAMPLES / "strip.csv").read_text()
    head = [ln for ln in text.splitlines() if ln.startswith("#")]
    body = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    first = strip[0]["model"]
    one = tmp_path / "one.csv"
    one.write_text("\n".join(head + [body[0]] + [ln for ln in body[1:]
                                                 if ln.split(",")[0] == first]) + "\n")
    alone = records(capsys, str(one), "--effects")[0]
    assert json.dumps(alone["residuals"]) == json.dumps(strip[0]["residuals"])


def test_effects_cannot_go_with_lean_records_or_the_summary(capsys):
    code, _, err = run(["adjust", str(SAMPLES / "model20.csv"), "--effects",
                        "--no-residuals"], capsys)
    assert code == 2 and "--no-residuals" in err and "\n" == err[-1] and err.count("\n") == 1
    code, _, err = run(["adjust", str(SAMPLES / "model20.csv"), "--effects", "--summary"],
                       capsys)
    assert code == 2 and "--effects" in err
