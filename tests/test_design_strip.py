"""``roorient design --strip K``: the growth of the std along a strip of one layout, and
the --target answer."""

from __future__ import annotations

import json
from dataclasses import replace

import jsonschema
import numpy as np
import pytest
from conftest import run

from roorient.cli.design_strip import record_schema
from roorient.design.layouts import paper_layout
from roorient.design.strip_growth import strip_growth, strip_observations
from roorient.strip.orient import orient_strip
from roorient.strip.propagate import outputs


def test_strip_of_a_layout_has_the_triple_overlap():
    lay = paper_layout(6, "M", 90.0, 80.0, 152.0)
    obs, c = strip_observations(lay, 3, 0.005)
    assert c == 152.0 and obs.photo_order() == ("1", "2", "3", "4")
    res = orient_strip(obs, focal=c, bx=90.0, std=False)
    assert res.stopped is None
    assert [len(t) for t in res.chained.transfer] == [0, 3, 3]  # the column x = 0 of N = 6
    assert np.allclose(res.chained.centres[:, 0], 90.0 * np.arange(4), atol=1e-8)


def test_growth_agrees_with_a_small_monte_carlo():
    """The design's std of the last projection centre against 25 noisy strips of the same
    layout (within 45 %: 3 standard errors of a std from 25 runs)."""
    lay = paper_layout(6, "M", 90.0, 80.0, 152.0)
    g = strip_growth(lay, 3, 0.005)
    obs, c = strip_observations(lay, 3, 0.005)
    rng = np.random.default_rng(14)
    last = []
    for _ in range(25):
        o = replace(obs, x=obs.x + rng.normal(0, 0.005, len(obs.x)),
                    y=obs.y + rng.normal(0, 0.005, len(obs.x)))
        r = orient_strip(o, focal=c, bx=90.0, sigma0=1.0, std=False)
        last.append(outputs(r.geometry, r.q)[3 + 18:3 + 21])
    spread = np.std(np.array(last), axis=0, ddof=1)
    pred = np.array([g.rows[-1][k] for k in ("sX", "sY", "sZ")])
    assert np.all(np.abs(spread / pred - 1) < 0.45), spread / pred


def test_cli_table_grows_and_target(capsys):
    code, out, err = run(["design", "--strip", "4", "--layout", "6", "--sigma0", "0.005",
                          "--format", "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    sz = [r["sZ"] for r in doc["photos"]]
    assert len(sz) == 4 and all(b > a for a, b in zip(sz, sz[1:]))
    code, out, err = run(["design", "--strip", "4", "--target", "1.0", "--sigma0", "0.005",
                          "--format", "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    jsonschema.validate(doc, record_schema())
    assert doc["target"]["n"] == 6 and doc["end_error"] <= 1.0
    code, out, err = run(["design", "--target", "1.0"], capsys)
    assert code == 2 and "--target needs --strip" in err
    code, out, err = run(["design", "--strip", "3", "--optimize", "6"], capsys)
    assert code == 2


def test_design_strip_propagation_equals_the_dense_reference():
    """The model-by-model propagation of a layout's strip against the dense brute-force
    reference (tests/_strip_reference.py: fourth-order central differences of the whole
    chain, the full matrix): every std and the whole matrix agree to 1e-9."""
    from _strip_reference import dense_reference

    lay = paper_layout(12, "M", 90.0, 80.0, 152.0)
    obs, c = strip_observations(lay, 4, 0.005)
    r = orient_strip(obs, focal=c, bx=90.0, sigma0=1.0, full_cov=True)
    ref, _ = dense_reference(obs, r, 1.0)
    sd_ref = np.sqrt(np.diag(ref))
    live = sd_ref > 1e-12 * sd_ref.max()
    assert np.all(np.abs(r.std - sd_ref)[live] <= 1e-9 * sd_ref[live])
    assert np.abs(r.cov - ref).max() <= 1e-9 * np.abs(ref).max()
    assert sd_ref.max() > 0.01


def test_case_a_stacked_readings_count_as_the_mean_of_their_readings():
    """Case A stacks the readings at the six von Gruber places (N = 12: two at each). The
    strip of it is the strip of N = 6 with every image std divided by sqrt(2), so every
    predicted std is the N = 6 one over sqrt(2).  (They were merged into one reading each,
    and every N of case A gave the N = 6 answer: review of issue 14.)"""
    six = strip_growth(paper_layout(6, "A", 90.0, 80.0, 152.0), 4, 0.005)
    twelve = strip_growth(paper_layout(12, "A", 90.0, 80.0, 152.0), 4, 0.005)
    for a, b in zip(six.rows, twelve.rows):
        for key in ("sX", "sY", "sZ", "somega", "sphi", "skappa"):
            assert b[key] == pytest.approx(a[key] / np.sqrt(2.0), rel=1e-9, abs=1e-15), key
    # and N = 42 of case A is better still (the end of the strip)
    assert strip_growth(paper_layout(42, "A", 90.0, 80.0, 152.0), 4, 0.005).end_error \
        < twelve.end_error


def test_a_target_no_layout_meets_keeps_the_output_file(capsys, tmp_path):
    """docs/output.md: exit 1 leaves -o FILE as it was; the record goes to FILE.partial."""
    target = tmp_path / "strip.json"
    target.write_text("old\n")
    code, _, err = run(["design", "--strip", "5", "--target", "1e-9", "--format", "json",
                        "-o", str(target)], capsys)
    assert code == 1
    assert target.read_text() == "old\n"
    assert "no paper layout meets the target" in err and "left unchanged" in err
    doc = json.loads((tmp_path / "strip.json.partial").read_text())
    assert doc["target"]["n"] is None
