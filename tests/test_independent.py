"""Issue 25: independent relative orientation (κ′, φ′ of the left projector, κ″, φ″, ω″ of
the right; the base fixed), eq. (1i) of roorient.elements, beside the dependent elements."""

from __future__ import annotations

import jsonschema
import numpy as np
import pytest
from conftest import SAMPLES, parse_jsonl, run

from roorient.adjustment.options import AdjustOptions
from roorient.adjustment.stream import adjust, adjust_many
from roorient.elements import (
    DEPENDENT,
    INDEPENDENT,
    base_to_independent,
    independent_design_matrix,
    independent_to_base,
    to_dependent,
    to_independent,
)
from roorient.io.parallax import read_models
from roorient.model import base_centre, design_matrix, to_base_matrix
from roorient.rotation import small_rotation

SAMPLE_FILES = ("gruber6.csv", "model20.csv", "blunder20.csv")


def _points(seed=3, n=25, b=90.0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-5, b + 5, n)
    y = rng.uniform(-85, 85, n)
    z = 152.0 + rng.uniform(-12, 12, n)
    return b, x, y, z


def _y_at_depth(centre, direction, depth):
    """y where the ray from ``centre`` along ``direction`` reaches z = depth."""
    t = (depth - centre[2]) / direction[2]
    return centre[1] + t * direction[1]


def _turn(dkappa, dphi, domega):
    """The active turn of a bundle by the elements of that name: dkappa about +z,
    dphi about +y, domega about -x (the parallaxes of eq. (1), docs/conventions.md)."""
    return small_rotation(np.array([-domega, dphi, dkappa]))


def _parallax(b, x, y, z, left, right, shift=(0.0, 0.0)):
    """The y-parallax at each point's depth after turning the left bundle by ``left``
    (dkappa, dphi, domega) about O′ and the right by ``right`` about O″ shifted by
    (db_y, db_z): exact ray geometry, no linearisation."""
    o1 = np.zeros(3)
    o2 = np.array([b, shift[0], shift[1]])
    r1, r2 = _turn(*left), _turn(*right)
    out = []
    for p in np.column_stack([x, y, z]):
        y1 = _y_at_depth(o1, r1 @ (p - np.zeros(3)), p[2])
        y2 = _y_at_depth(o2, r2 @ (p - np.array([b, 0.0, 0.0])), p[2])
        out.append(y2 - y1)
    return np.array(out)


def test_eq_1i_is_the_first_order_parallax_of_turning_both_bundles():
    """The derivation: eq. (1i) is the linear part of the exact parallax of small turns
    of the left bundle (κ′, φ′) about O′ and the right (κ″, φ″, ω″) about O″."""
    b, x, y, z = _points()
    a = independent_design_matrix(x, y, z, None, b)
    for k in range(5):
        e = np.zeros(5)
        e[k] = 1e-6
        left, right = (e[0], e[1], 0.0), (e[2], e[3], e[4])
        exact = _parallax(b, x, y, z, left, right)
        # second order: |error| ~ 1e-12 * size; the first-order term ~ 1e-6 * size
        np.testing.assert_allclose(exact, a @ e, rtol=0, atol=1e-4 * np.max(np.abs(a @ e)))


def test_dependent_base_centred_eq_1_from_the_same_geometry():
    """The dependent elements about the base from the same ray geometry: db_y shifts the
    right centre to +y, db_z down, the angles turn the right bundle (the conventions the
    relation (2i) compares with)."""
    b, x, y, z = _points(4)
    a = design_matrix(x, y, z, base_centre(b))
    for k in range(5):
        e = np.zeros(5)
        e[k] = 1e-6
        exact = _parallax(b, x, y, z, (0.0, 0.0, 0.0), (e[2], e[3], e[4]), (e[0], e[1]))
        np.testing.assert_allclose(exact, a @ e, rtol=0, atol=1e-4 * np.max(np.abs(a @ e)))


def test_the_relation_2i_is_exact_for_the_design_matrices():
    """A_independent = A_base J: the two sets span the same correction space."""
    b, x, y, z = _points(5)
    j = independent_to_base(b)
    np.testing.assert_allclose(independent_design_matrix(x, y, z, None, b),
                               design_matrix(x, y, z, base_centre(b)) @ j,
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(j @ base_to_independent(b), np.eye(5), atol=1e-15)
    e = np.array([1e-4, -2e-4, 3e-4, 4e-4, -5e-4])
    np.testing.assert_allclose(to_independent(to_dependent(e, b), b), e, rtol=1e-12)
    # the printed relation, element by element
    d = to_dependent(e, b)
    np.testing.assert_allclose(d, [-b * e[0], b * e[1], e[2] - e[0], e[3] - e[1], e[4]],
                               rtol=1e-12)


@pytest.mark.parametrize("name", SAMPLE_FILES)
def test_same_residuals_m0_and_corrections_on_the_samples(name):
    (model,) = read_models(SAMPLES / name)
    dep = adjust(model, options=AdjustOptions())
    ind = adjust(model, options=AdjustOptions(elements="independent"))
    assert ind.element_set is INDEPENDENT and dep.element_set is DEPENDENT
    assert ind.m0 == pytest.approx(dep.m0, rel=1e-9)
    scale = float(np.max(np.abs(model.py)))
    np.testing.assert_allclose(ind.v, dep.v, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(ind.obs_stats.r, dep.obs_stats.r, rtol=0, atol=1e-9)
    # the independent elements and cofactors are eq. (2i) of the base-centred ones
    ji = base_to_independent(dep.base)
    np.testing.assert_allclose(ind.x, ji @ dep.base_x, rtol=1e-9,
                               atol=1e-9 * np.max(np.abs(ind.x)))
    np.testing.assert_allclose(ind.Q, ji @ dep.base_Q @ ji.T, rtol=1e-8,
                               atol=1e-9 * np.max(np.abs(ind.Q)))
    np.testing.assert_allclose(ind.base_x, ind.x, rtol=0, atol=0)
    np.testing.assert_allclose(ind.corrections, -ind.x, rtol=0, atol=0)


def test_same_statistics_with_sigma0_snooping_and_robust():
    (model,) = read_models(SAMPLES / "blunder20.csv")
    for extra in ({"sigma0": 1.0}, {"sigma0": 1.0, "snoop": True},
                  {"sigma0": 1.0, "robust": "huber"}, {"robust": "danish"}):
        dep = adjust(model, options=AdjustOptions(**extra))
        ind = adjust(model, options=AdjustOptions(elements="independent", **extra))
        assert ind.m0 == pytest.approx(dep.m0, rel=1e-9), extra
        assert ind.points == dep.points, extra
        for key in ("r", "w", "mdb", "blunder"):
            np.testing.assert_allclose(getattr(ind.obs_stats, key), getattr(dep.obs_stats, key),
                                       rtol=1e-7, atol=1e-9, err_msg=f"{extra} {key}")
        gd, gi = dep.global_test, ind.global_test
        assert (gd is None) == (gi is None)
        if gd is not None:
            assert gi.statistic == pytest.approx(gd.statistic, rel=1e-9)
            assert gi.passed == gd.passed
        assert ind.verdict["status"] == dep.verdict["status"]
        assert ind.verdict["point"] == dep.verdict["point"]


def test_a_strip_of_models_at_once():
    dep = list(adjust_many(read_models(SAMPLES / "strip.csv"), AdjustOptions()))
    ind = list(adjust_many(read_models(SAMPLES / "strip.csv"),
                           AdjustOptions(elements="independent")))
    assert len(dep) == len(ind) == 5
    for d, i in zip(dep, ind):
        assert i.m0 == pytest.approx(d.m0, rel=1e-9)
        ji = base_to_independent(d.base)
        np.testing.assert_allclose(i.x, ji @ d.base_x, rtol=1e-8,
                                   atol=1e-9 * np.max(np.abs(i.x)))


def test_the_mdb_effects_are_those_of_the_dependent_ones_through_2i():
    (model,) = read_models(SAMPLES / "model20.csv")
    dep = adjust(model, options=AdjustOptions(sigma0=1.0))
    ind = adjust(model, options=AdjustOptions(sigma0=1.0, elements="independent"))
    ji = base_to_independent(dep.base)
    np.testing.assert_allclose(ind.obs_stats.effect, dep.obs_stats.base_effect @ ji.T,
                               rtol=1e-7, atol=1e-12)


def test_the_record_names_its_elements(capsys, schema):
    code, out, err = run(["adjust", str(SAMPLES / "model20.csv"), "--elements", "independent",
                          "--sigma0", "1", "--effects", "--format", "jsonl",
                          "--angle-unit", "mgon"], capsys)
    assert code == 0, err
    rec = parse_jsonl(out)[0]
    jsonschema.validate(rec, schema)
    assert rec["element_set"] == "independent"
    names = ["dkappa1", "dphi1", "dkappa2", "dphi2", "domega2"]
    assert list(rec["elements"]) == names == list(rec["corrections"])
    assert rec["centre"]["mode"] == "projection centres"
    assert rec["centre"]["x_d"] == rec["base"]
    for n in names:
        assert rec["corrections"][n] == -rec["elements"][n]["value"]
        assert rec["elements"][n]["std"] > 0
    assert list(rec["residuals"][0]["mdb_effect"]) == names
    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), "--sigma0", "1",
                        "--format", "jsonl"], capsys)
    dep = parse_jsonl(out)[0]
    assert dep["element_set"] == "dependent"
    assert rec["m0"] == pytest.approx(dep["m0"], rel=1e-9)
    assert rec["global_test"]["statistic"] == pytest.approx(dep["global_test"]["statistic"],
                                                            rel=1e-9)
    # a correlation of the independent cofactor, against eq. (2i) of the dependent one
    q = np.array(dep["base_cofactor"])
    ji = base_to_independent(dep["base"])
    qi = ji @ q @ ji.T
    np.testing.assert_allclose(np.array(rec["cofactor"]), qi, rtol=1e-7,
                               atol=1e-9 * np.max(np.abs(qi)))
    d = np.sqrt(np.diag(qi))
    np.testing.assert_allclose(np.array(rec["correlation"]), qi / np.outer(d, d), atol=1e-9)


def test_table_and_csv(capsys):
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--elements", "independent",
                          "--format", "table", "-v"], capsys)
    assert code == 0, err
    assert "κ′ left" in out and "ω″ right" in out and "each projector" in out
    assert "O″ = (b, 0, 0)" in out
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--elements", "independent",
                          "--format", "table"], capsys)
    assert max(len(line) for line in out.splitlines()) <= 80
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--elements", "independent",
                          "--format", "csv"], capsys)
    assert code == 0, err
    head = out.splitlines()[0].split(",")
    assert "dkappa1" in head and "correction_domega2" in head and "db_y" not in head


def test_centre_is_for_the_dependent_elements(capsys):
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--elements", "independent",
                          "--centre", "base"], capsys)
    assert code == 2 and out == ""
    assert "--centre" in err and "independent" in err and "Traceback" not in err


def test_an_undetermined_layout_names_independent_elements():
    from roorient.adjustment.explain import explain_singular

    x = np.array([0.0, 20, 40, 60, 80, 90])
    y = np.zeros(6)
    z = np.full(6, 150.0)
    msg = explain_singular(x, y, z, np.ones(6), base_centre(90.0), 1e17, INDEPENDENT, 90.0)
    assert "φ′" in msg and "base line" in msg
    assert to_base_matrix(base_centre(90.0), 90.0).shape == (5, 5)


@pytest.mark.parametrize("k, z", [(80.0, 152.0), (30.0, 150.0), (100.0, 90.0)])
def test_von_gruber_correlations_closed_form(k, z):
    """docs/conventions.md: on the six von Gruber points no centre decorrelates the
    independent elements; rho(κ′, ω″) = (3 + 2t)/sqrt((3 + 2t)^2 + 4t^2), t = k^2/z^2,
    rho(κ′, κ″) = rho(κ′, ω″)^2, whatever b; φ′ and φ″ are uncorrelated."""
    for b in (90.0, 60.0):
        x = np.array([0.0, b, 0.0, b, 0.0, b])
        y = np.array([0.0, 0.0, k, k, -k, -k])
        res = adjust(x, y, np.full(6, z), np.zeros(6), base=b, elements="independent")
        c = res.correlation
        t = k * k / (z * z)
        rho = (3 + 2 * t) / np.sqrt((3 + 2 * t) ** 2 + 4 * t * t)
        assert c[0, 4] == pytest.approx(rho, rel=1e-9)
        assert c[2, 4] == pytest.approx(rho, rel=1e-9)
        assert c[0, 2] == pytest.approx(rho * rho, rel=1e-9)
        for i in (1, 3):
            assert np.all(np.abs(np.delete(c[i], i)) < 1e-12)


def test_table_1i_against_the_dependent_weights_through_2i():
    from roorient.design.table1 import table1
    from roorient.design.table_independent import table1_independent

    ti = table1_independent()
    t1 = table1()
    assert len(ti.rows) == 10
    for r, r1 in zip(ti.rows, t1.rows):
        assert (r.n, r.case) == (r1.n, r1.case)
        for name, v in r.computed.items():
            assert v == pytest.approx(r.from_dependent[name], rel=1e-9), (r.n, r.case, name)
        # dω = ω″ and the angles' cofactor does not depend on the centre
        assert r.computed["a_omega2"] == pytest.approx(r1.computed["a_omega"], rel=1e-9)
    # N = 6: a_kappa1 = 1/sqrt(3 (1 - rho)), rho = rho(κ′, κ″) of the closed form
    t = (80.0 / 152.0) ** 2
    rho = (3 + 2 * t) ** 2 / ((3 + 2 * t) ** 2 + 4 * t * t)
    assert ti.rows[0].computed["a_kappa1"] == pytest.approx(1 / np.sqrt(3 * (1 - rho)),
                                                            rel=1e-9)
    assert ti.rows[0].computed["a_phi1"] == pytest.approx(np.sqrt(0.5), rel=1e-9)
    # a_phi and a_omega2 are pure numbers; a_kappa depends on k/z
    other = table1_independent(60.0, 40.0, 150.0)
    for r, o in zip(ti.rows, other.rows):
        for name in ("a_phi1", "a_phi2", "a_omega2"):
            assert o.computed[name] == pytest.approx(r.computed[name], rel=1e-9)
    assert other.rows[0].computed["a_kappa1"] > 2 * ti.rows[0].computed["a_kappa1"]


def test_design_cli_independent(capsys):
    import json

    code, out, err = run(["design", "--table1", "--elements", "independent", "--format",
                          "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["schema"] == "roorient/table1i/1" and doc["largest_difference"] < 1e-9
    code, out, err = run(["design", "--table1", "--elements", "independent", "--format",
                          "table"], capsys)
    assert code == 0 and "Table 1i" in out and "agree within 1e-9" in out
    assert max(len(line) for line in out.splitlines()) <= 80
    code, out, err = run(["design", "--layout", "20", "--elements", "independent",
                          "--sigma0", "0.003", "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["element_set"] == "independent"
    assert list(rec["Q"]) == ["dkappa1", "dphi1", "dkappa2", "dphi2", "domega2"]
    code, out, err = run(["design", "--layout", "20", "--sigma0", "0.003", "--format",
                          "json"], capsys)
    dep = json.loads(out)
    # the first-order relation: Q_φ′ = Q_db_z(base) / b^2
    assert rec["Q"]["dphi1"] == pytest.approx(dep["base_Q"]["db_z"] / 90.0**2, rel=1e-9)
    assert rec["Q"]["domega2"] == pytest.approx(dep["Q"]["domega"], rel=1e-9)


TRUTH_I = {"dkappa1": -1.3e-4, "dphi1": -2.0e-4, "dkappa2": 2.5e-5, "dphi2": -4.1e-4,
           "domega2": 1.6e-4}


def test_simulate_independent_noise_free_comes_back_to_1e_10():
    from roorient.design.layouts import paper_layout
    from roorient.design.simulate import simulate

    for n, relief in ((20, 0.0), (42, 12.0), (6, 0.0)):
        lay = paper_layout(n, "M")
        sim = simulate(lay, TRUTH_I, sigma=0.0, relief=relief, seed=4, elements="independent")
        m = sim.models[0]
        res = adjust(m.x, m.y, m.z, m.py, base=lay.base, elements="independent")
        truth = np.array([TRUTH_I[k] for k in INDEPENDENT.names])
        np.testing.assert_allclose(res.x, truth, rtol=1e-10, atol=1e-10 * np.abs(truth).max())
        assert sim.metadata()["truth_elements"] == "independent"
        # the dependent truth beside it, by (2i)
        np.testing.assert_allclose(m.truth_base, to_dependent(truth, lay.base), rtol=1e-12)


def test_simulate_independent_cli_round_trip(tmp_path, capsys):
    target = tmp_path / "sim.csv"
    code, _, err = run(["simulate", "--layout", "20", "--elements", "independent", "--sigma",
                        "0", "--truth", "dkappa1=-0.13,dphi1=-0.2,domega2=0.16",
                        "--truth-angle-unit", "mrad", "-o", str(target)], capsys)
    assert code == 0, err
    code, out, err = run(["adjust", str(target), "--elements", "independent",
                          "--format", "jsonl"], capsys)
    assert code == 0, err
    els = parse_jsonl(out)[0]["elements"]
    for name, v in (("dkappa1", -1.3e-4), ("dphi1", -2e-4), ("dkappa2", 0.0),
                    ("dphi2", 0.0), ("domega2", 1.6e-4)):
        assert els[name]["value"] == pytest.approx(v, abs=1e-9)  # py rounded to 1e-8 mm
    code, _, err = run(["simulate", "--layout", "20", "--elements", "independent",
                        "--truth", "db_y=0.01"], capsys)
    assert code == 2 and "dkappa1" in err
    code, _, err = run(["simulate", "--layout", "20", "--elements", "independent",
                        "--truth-frame", "centre"], capsys)
    assert code == 2 and "--truth-frame" in err


def test_simulate_independent_monte_carlo_std_ratio():
    """Seeded Monte Carlo: the spread of the independent elements over K models is the
    std the design predicts (ratio within 3 MC standard errors of 1, and in 0.9-1.1)."""
    from roorient.design.layouts import paper_layout
    from roorient.design.simulate import simulate
    from roorient.design.weights import weight_numbers

    k_models, sigma = 1000, 0.003
    lay = paper_layout(20, "M")
    sim = simulate(lay, TRUTH_I, sigma=sigma, seed=25, models=k_models,
                   elements="independent")
    from roorient.io.parallax import ParsedModel

    models = [ParsedModel(name=m.name, source=None, points=m.points, x=m.x, y=m.y, z=m.z,
                          py=m.py, base=lay.base) for m in sim.models]
    est = np.array([r.x for r in adjust_many(models, AdjustOptions(elements="independent"))])
    pred = weight_numbers(lay, sigma0=sigma, elements="independent").std()
    truth = np.array([TRUTH_I[k] for k in INDEPENDENT.names])
    ratio = (est - truth).std(axis=0, ddof=1) / np.array([pred[k] for k in INDEPENDENT.names])
    se = 1 / np.sqrt(2 * (k_models - 1))
    assert np.all(np.abs(ratio - 1) < 3 * se), ratio
    assert np.all((0.9 < ratio) & (ratio < 1.1)), ratio
    mean = (est - truth).mean(axis=0) / np.array([pred[k] for k in INDEPENDENT.names])
    assert np.all(np.abs(mean) < 3 / np.sqrt(k_models)), mean


def test_summary_tabulates_the_independent_elements(capsys):
    """adjust --summary --elements independent: one row per model with dkappa1 .. domega2
    (the records' elements, already about the projection centres) and the same m0 as
    the dependent summary (it was refused with exit 2)."""
    import csv
    import io
    import json

    strip = str(SAMPLES / "strip.csv")
    code, out, err = run(["adjust", strip, "--elements", "independent", "--summary",
                          "--format", "json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["strip"]["element_set"] == "independent"
    assert doc["strip"]["elements_frame"] == "projection centres"
    assert list(doc["strip"]["elements"]) == list(INDEPENDENT.names)
    code, out, _ = run(["adjust", strip, "--elements", "independent", "--format", "jsonl"],
                       capsys)
    recs = parse_jsonl(out)
    code, out, _ = run(["adjust", strip, "--summary", "--format", "json"], capsys)
    dep = json.loads(out)
    assert dep["strip"]["element_set"] == "dependent"
    assert len(doc["models"]) == len(recs) == len(dep["models"]) == 5
    for row, rec, d in zip(doc["models"], recs, dep["models"]):
        assert row["m0"] == pytest.approx(d["m0"], rel=1e-9)
        for name in INDEPENDENT.names:
            assert row[name] == pytest.approx(rec["elements"][name]["value"], rel=1e-12)
        assert "db_y" not in row
    med = doc["strip"]["elements"]["dkappa1"]["median"]
    assert med == pytest.approx(float(np.median([r["dkappa1"] for r in doc["models"]])))
    code, out, err = run(["adjust", strip, "--elements", "independent", "--summary",
                          "--format", "csv"], capsys)
    assert code == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert list(rows[0])[5:10] == list(INDEPENDENT.names)
    assert float(rows[2]["dphi2"]) == pytest.approx(doc["models"][2]["dphi2"], rel=1e-12)
    code, out, err = run(["adjust", strip, "--elements", "independent", "--summary",
                          "--format", "table"], capsys)
    assert code == 0, err
    assert "κ′" in out and "ω″" in out and "db_y" not in out
    assert "about the projection centres" in out


def test_csv_of_a_failed_model_names_the_independent_elements(tmp_path, capsys):
    """A model that fails (4 points) writes the independent columns, empty, under
    --elements independent (it wrote db_y ... and so misaligned the header)."""
    import csv
    import io

    lines = (SAMPLES / "strip.csv").read_text().splitlines()
    body = [ln for ln in lines if ln.startswith("M01,")]
    bad = [ln.replace("M01,", "BAD,", 1) for ln in body[:4]]
    path = tmp_path / "m.csv"
    path.write_text("\n".join([lines[2], *bad, *body]) + "\n")
    code, out, err = run(["adjust", str(path), "--elements", "independent", "--format",
                          "csv"], capsys)
    assert code == 1, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [r["model"] for r in rows] == ["BAD", "M01"]
    head = list(rows[0])
    assert "dkappa1" in head and "correction_domega2" in head
    assert not any(h == "db_y" or h.startswith(("db_y", "base_db_y")) for h in head)
    assert rows[0]["status"] == "failed" and rows[0]["dkappa1"] == ""
    assert float(rows[1]["dkappa1"]) != 0.0
