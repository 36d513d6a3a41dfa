"""Issue 12 item 1: ``corrections`` = the values to set on the right projector to
clear the parallax = minus the base-centred elements, checked against simulated
models of known elements (the parallax of the truth plus that of the corrections
vanishes) and against every record the encoder writes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from roorient.adjustment.stream import adjust
from roorient.design.layouts import paper_layout
from roorient.design.simulate import simulate
from roorient.model import ELEMENTS, base_centre, predicted_parallax

TRUTH = {"db_y": 0.012, "db_z": -0.018, "dkappa": 2e-4, "dphi": -3e-4, "domega": 1.5e-4}


@pytest.mark.parametrize("n", [6, 12, 20])
def test_corrections_clear_the_simulated_parallax(n):
    lay = paper_layout(n, "M", b=90.0, k=80.0, z=150.0, unit="mm")
    sim = simulate(lay, TRUTH, frame="base", sigma=0.0, relief=5.0, seed=3)
    m = sim.models[0]
    res = adjust(m.x, m.y, m.z, m.py, base=lay.base)
    corr = res.corrections
    # the corrections undo the truth (rotation about the right projection centre)
    assert np.allclose(m.truth_base + corr, 0.0, atol=1e-12)
    # setting them on the right projector adds their parallax: the model is cleared
    added = predicted_parallax(corr, m.x, m.y, m.z, base_centre(lay.base))
    assert np.max(np.abs(m.py + added)) < 1e-12
    # while setting the centred elements' negatives would not clear it (n > 6: relief)
    wrong = predicted_parallax(-res.x, m.x, m.y, m.z, base_centre(lay.base))
    assert np.max(np.abs(m.py + wrong)) > 1e-4
    rec = res.to_dict(angle_unit="deg")
    for i, name in enumerate(ELEMENTS):
        k = 180.0 / np.pi if i >= 2 else 1.0
        assert rec["corrections"][name] == pytest.approx(-m.truth_base[i] * k, abs=1e-9)


def test_corrections_are_minus_base_elements_in_every_record(capsys):
    from roorient.cli.main import main

    for args in (["samples/strip.csv"], ["samples/model20.csv", "--angle-unit", "gon"],
                 ["samples/gruber6.csv", "samples/blunder20.csv", "--no-residuals"]):
        with pytest.raises(SystemExit):
            main(["adjust", *args, "--format", "jsonl"])
        out = capsys.readouterr().out
        recs = [json.loads(line) for line in out.splitlines()]
        assert recs
        for rec in recs:
            for name in ELEMENTS:
                assert rec["corrections"][name] == -rec["base_elements"][name]["value"]


def test_schema_documents_corrections():
    from roorient.result import record_schema

    desc = record_schema()["properties"]["corrections"]["description"]
    assert "right projector" in desc and "minus the base-centred" in desc


def test_csv_rows_carry_the_corrections_and_the_verdict(capsys):
    import csv
    import io

    from conftest import SAMPLES, run

    code, out, _ = run(["adjust", str(SAMPLES / "strip.csv"), str(SAMPLES / "blunder20.csv"),
                        "--sigma0", "1", "--format", "csv"], capsys)
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert len(rows) == 6
    for row in rows:
        for name in ("db_y", "db_z", "dkappa", "dphi", "domega"):
            assert float(row["correction_" + name]) == -float(row["base_" + name])
    assert rows[-1]["verdict"] == "blunder_suspected" and rows[-1]["verdict_point"] == "P07"
