"""Issue 12 item 5: design reports reliability (f, r_i, MDB, locatable) in the JSON and
the table, and --optimize names its objective and prints the std it achieves."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

from roorient.design.layouts import paper_layout
from roorient.design.weights import weight_numbers
from roorient.model import design_matrix, diagonal_centre
from roorient.stats import Levels


def independent_r(lay):
    """r_i = 1 - a_i (A^T A)^-1 a_i^T from a plain inverse of the normal matrix."""
    a = design_matrix(lay.x, lay.y, lay.z, diagonal_centre(lay.x, lay.y, lay.z))
    q = np.linalg.inv(a.T @ a)
    return 1.0 - np.einsum("ni,ij,nj->n", a, q, a)


@pytest.mark.parametrize("n,case", [(6, "A"), (12, "M"), (20, "M"), (42, "A")])
def test_redundancy_numbers_and_mdb(n, case):
    lay = paper_layout(n, case, b=90.0, k=80.0, z=152.0, unit="mm")
    res = weight_numbers(lay, sigma0=0.003)
    rec = res.to_dict()
    assert rec["redundancy"] == n - 5
    r = np.array([p["r"] for p in rec["points"]])
    assert np.allclose(r, independent_r(lay), atol=1e-12)
    assert r.sum() == pytest.approx(n - 5, abs=1e-9)
    mdb = np.array([p["mdb"] for p in rec["points"]])
    assert np.allclose(mdb, Levels().delta0 * 0.003 / np.sqrt(r), rtol=1e-12)
    assert [p["point"] for p in rec["points"]] == list(lay.points)
    assert rec["points"][0]["x"] == float(lay.x[0])
    # f = 1: every test value is the same, a blunder is never located
    assert rec["locatable"] is (n > 6)


def test_without_sigma0_no_mdb():
    rec = weight_numbers(paper_layout(12, "M", unit="mm")).to_dict()
    assert all(p["mdb"] is None for p in rec["points"]) and rec["locatable"] is True


def test_design_table_shows_reliability(capsys):
    code, out, _ = run(["design", "--layout", "6", "--format", "table"], capsys)
    assert code == 0 and "reliability: f = 1" in out and "not located" in out
    code, out, _ = run(["design", "--layout", "12", "--case", "M", "--sigma0", "0.003",
                        "--format", "table"], capsys)
    assert "reliability: f = 7; a blunder at any one point could be located" in out
    assert "MDB [mm]" in out and "L0.1" in out
    code, out, _ = run(["design", "--layout", "12", "--case", "M", "--sigma0", "0.003",
                        "--format", "json"], capsys)
    rec = json.loads(out)
    assert rec["redundancy"] == 7 and rec["locatable"] is True


def test_optimize_names_its_objective_and_prints_the_std(capsys):
    args = ["design", "--optimize", "12", "--grid", "7,7", "--sigma0", "0.003",
            "--angle-unit", "mgon"]
    code, out, _ = run([*args, "--format", "json"], capsys)
    doc = json.loads(out)
    std = doc["design"]["std"]
    assert doc["design"]["units"]["angle"] == "mgon" and doc["design"]["sigma0"] == 0.003
    code, table, _ = run([*args, "--format", "table"], capsys)
    assert code == 0
    assert "objective dphi: a_φ² (weight number of dφ, eq. 20)" in table
    assert "std achieved with σ0 = 0.003 mm" in table
    assert f"dφ = {std['dphi']:.4g} mgon" in table
    # the objective is a_phi squared of the chosen layout
    assert doc["value"] == pytest.approx(doc["design"]["coefficients"]["a_phi"] ** 2)


def test_optimize_reads_sigma0_from_the_config(tmp_path, capsys, monkeypatch):
    cfg = tmp_path / "roorient.yaml"
    cfg.write_text("sigma0: 0.002\nangle_unit: gon\n", encoding="utf-8")
    code, out, _ = run(["design", "--optimize", "8", "--grid", "5,5", "--config", str(cfg),
                        "--format", "json"], capsys)
    doc = json.loads(out)
    assert code == 0 and doc["design"]["sigma0"] == 0.002
    assert doc["design"]["units"]["angle"] == "gon"
