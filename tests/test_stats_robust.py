"""Blunder handling: iterative data snooping and robust IRLS."""

from __future__ import annotations

import jsonschema
import numpy as np
import pytest
from conftest import TRUTH, gruber, parse_jsonl, random_model, run, write_csv

from roorient import adjust
from roorient.adjustment.robust import TUNING, weight_factor
from roorient.adjustment.stream import AdjustOptions, adjust_many
from roorient.io.parallax import ParsedModel
from roorient.model import base_centre, predicted_parallax


def parsed(n=20, seed=3, blunders=(), name="m"):
    b, x, y, z, py, sigma = random_model(n, seed)
    for i, k in blunders:
        py[i] += k * sigma[i]
    return ParsedModel(name=name, source=None, points=tuple(f"P{i:02d}" for i in range(n)),
                       x=x, y=y, z=z, py=py, sigma=sigma, weight=None, base=b, height=None)


def one(model, **kw):
    (res,) = list(adjust_many([model], AdjustOptions(**kw)))
    return res


def test_snooping_removes_the_blunder_and_logs_it(schema):
    m = parsed(blunders=[(6, 12.0)])
    res = one(m, sigma0=1.0, snoop=True)
    log = res.extra["snooping"]
    assert [s["point"] for s in log] == ["P06"]
    step = log[0]
    assert abs(step["w"]) > step["critical"] and step["m0_before"] > step["m0_after"]
    assert res.n == 19 and res.extra["n_input"] == 20 and "P06" not in res.points
    assert res.m0 == pytest.approx(step["m0_after"])
    # the final adjustment is the ordinary one without the point
    keep = np.arange(20) != 6
    ref = adjust(m.x[keep], m.y[keep], m.z[keep], m.py[keep], base=m.base,
                 sigma=m.sigma[keep], sigma0=1.0)
    np.testing.assert_allclose(res.base_x, ref.base_x, rtol=1e-10)
    assert not res.obs_stats.outlier.any()
    rec = res.to_dict()
    jsonschema.validate(rec, schema)
    assert rec["rejected"][0]["point"] == "P06"
    # its residual against the final solution is about the blunder
    assert rec["rejected"][0]["v"] == pytest.approx(-12.0 * m.sigma[6], rel=0.35)


def test_snooping_two_blunders_and_stop_rule():
    m = parsed(blunders=[(3, 15.0), (11, -10.0)])
    res = one(m, sigma0=1.0, snoop=True)
    assert sorted(s["point"] for s in res.extra["snooping"]) == ["P03", "P11"]
    m0s = [s["m0_before"] for s in res.extra["snooping"]] + [res.m0]
    assert all(a > b for a, b in zip(m0s, m0s[1:]))
    # 8 points (f = 3) with three blunders: at most one removal, f never below 2
    small = parsed(n=8, seed=5, blunders=[(0, 20.0), (3, -25.0), (5, 30.0)])
    res = one(small, sigma0=1.0, snoop=True)
    assert res.redundancy >= 2 and len(res.extra["snooping"]) <= 1
    assert "f < 2" in res.extra["snooping_stop"] or not res.obs_stats.outlier.any()


def test_snooping_cannot_locate_in_the_six_point_case():
    x, y = gruber()
    z = np.full(6, 150.0)
    py = predicted_parallax(TRUTH, x, y, z, base_centre(90.0))
    py[2] += 0.05
    m = ParsedModel(name="g", source=None, points=tuple("123456"), x=x, y=y, z=z, py=py,
                    sigma=None, weight=None, base=90.0, height=None)
    res = one(m, sigma0=0.003, snoop=True)
    assert res.extra["snooping"] == [] and res.n == 6
    assert "cannot be located" in res.extra["snooping_stop"]
    assert res.obs_stats.outlier.all()


def test_weight_functions():
    u = np.linspace(0, 10, 2001)
    for method in TUNING:
        w = weight_factor(method, u)
        assert np.all((w >= 0) & (w <= 1))
        assert np.all(np.diff(w) <= 1e-12)  # non-increasing in |u|
        np.testing.assert_array_equal(weight_factor(method, -u), w)  # symmetric
        assert w[0] == 1.0
    k = TUNING["huber"]["k"]
    assert weight_factor("huber", np.array([2 * k]))[0] == pytest.approx(0.5)
    c = TUNING["danish"]["c"]
    assert weight_factor("danish", np.array([c]))[0] == pytest.approx(1.0)
    assert weight_factor("danish", np.array([2 * c]))[0] == pytest.approx(np.exp(-3))
    k0, k1 = TUNING["igg3"]["k0"], TUNING["igg3"]["k1"]
    assert weight_factor("igg3", np.array([k1 + 1e-9]))[0] == 0.0
    mid = (k0 + k1) / 2
    assert weight_factor("igg3", np.array([mid]))[0] == pytest.approx(k0 / mid * 0.25)
    with pytest.raises(ValueError):
        weight_factor("tukey", u)


@pytest.mark.parametrize("method", ["huber", "danish", "igg3"])
@pytest.mark.parametrize("sigma0", [None, 1.0])
def test_robust_rejects_the_blunder(method, sigma0, schema):
    m = parsed(blunders=[(9, 15.0)])
    res = one(m, sigma0=sigma0, robust=method)
    info = res.extra["robust"]
    assert info["method"] == method and info["converged"] and info["iterations"] >= 2
    factors = {w["point"]: w["factor"] for w in info["weights"]}
    assert factors["P09"] < 0.3
    assert [r["point"] for r in res.extra["rejected"]] == ["P09"]
    # final statistics are those of an ordinary adjustment of the accepted observations
    keep = np.arange(20) != 9
    ref = adjust(m.x[keep], m.y[keep], m.z[keep], m.py[keep], base=m.base,
                 sigma=m.sigma[keep], sigma0=sigma0)
    np.testing.assert_allclose(res.base_x, ref.base_x, rtol=1e-10)
    np.testing.assert_allclose(res.obs_stats.w, ref.obs_stats.w, rtol=1e-9)
    jsonschema.validate(res.to_dict(), schema)


def test_robust_on_clean_data_keeps_everything():
    m = parsed(seed=8)
    res = one(m, sigma0=1.0, robust="danish")
    assert res.n == 20 and res.extra["rejected"] == []


def test_snooping_and_robust_locate_8_sigma_blunders_in_a_batch():
    """Seeded batch of 200 models, one 8-sigma blunder each, solved as stacks."""
    rng = np.random.default_rng(99)
    models, where = [], []
    for s in range(200):
        i = int(rng.integers(20))
        models.append(parsed(seed=1000 + s, blunders=[(i, 8.0 * rng.choice([-1, 1]))],
                             name=f"m{s}"))
        where.append(f"P{i:02d}")
    # the tests' own false alarms (alpha0 = 0.001 on 19 good observations, ~2 %) and
    # the 8-sigma blunders on weakly controlled points (~0.5 % undetected) bound the rate
    for opts in (AdjustOptions(sigma0=1.0, snoop=True),
                 AdjustOptions(sigma0=1.0, robust="huber"),
                 AdjustOptions(sigma0=1.0, robust="danish"),
                 AdjustOptions(sigma0=1.0, robust="igg3")):
        results = list(adjust_many(models, opts))
        hit = [[r["point"] for r in res.extra["rejected"]] == [w]
               for res, w in zip(results, where)]
        # detection and location "almost always" (theory for the w test: > 0.97)
        assert np.mean(hit) > 0.95, (opts, np.mean(hit))


def test_cli_snoop_and_robust(tmp_path, capsys, schema):
    m = parsed(blunders=[(6, 12.0)])
    lines = ["# base: 90", "point,x,y,z,py,sigma"]
    for i in range(20):
        lines.append(",".join([m.points[i]] + [repr(float(a[i])) for a in
                                               (m.x, m.y, m.z, m.py, m.sigma)]))
    path = write_csv(tmp_path / "b.csv", "\n".join(lines) + "\n")
    code, out, err = run(["adjust", str(path), "--sigma0", "1", "--snoop"], capsys)
    assert code == 0, err
    rec = parse_jsonl(out)[0]
    jsonschema.validate(rec, schema)
    assert rec["snooping"][0]["point"] == "P06" and rec["snooping"][0]["line"] == 9
    code, out, err = run(["adjust", str(path), "--sigma0", "1", "--snoop", "--format",
                          "table"], capsys)
    assert code == 0 and "snooping step" in out and "P06" in out
    code, out, err = run(["adjust", str(path), "--robust", "huber", "--format", "table"],
                         capsys)
    assert code == 0 and "robust IRLS (huber, k = 1.5)" in out
    code, out, err = run(["adjust", str(path), "--robust", "tukey"], capsys)
    assert code == 2 and "Traceback" not in err
    cfg = tmp_path / "c.yaml"
    cfg.write_text("robust: igg3\nsnoop: true\n", encoding="utf-8")
    code, out, err = run(["adjust", str(path), "--config", str(cfg)], capsys)
    assert code == 0
    rec = parse_jsonl(out)[0]
    assert rec["robust"]["method"] == "igg3" and "snooping" in rec
    jsonschema.validate(rec, schema)


def test_csv_has_the_statistics_columns(capsys):
    import csv
    import io

    from conftest import SAMPLES

    code, out, _ = run(["adjust", str(SAMPLES / "model20.csv"), str(SAMPLES / "blunder20.csv"),
                        "--sigma0", "1", "--snoop", "--format", "csv"], capsys)
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert rows[0]["sigma0_source"] == "a priori" and rows[0]["snooped"] == ""
    assert rows[1]["snooped"] == "P07" and rows[1]["rejected"] == "P07"
    assert rows[1]["global_passed"] == "True" and float(rows[1]["global_p"]) > 0.05
