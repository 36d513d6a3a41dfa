"""``roorient strip`` with orient's --criterion, --snoop and --robust for every pair: a
blunder in one photo's coordinate is named and kept out of the models and the scale
transfer, and the propagated std of each criterion agree with a small Monte Carlo."""

from __future__ import annotations

import json
from dataclasses import replace

import jsonschema
import numpy as np
import pytest
from _strip_reference import pair_jacobian, solver
from conftest import run

from roorient.relative.iterate import orient_pair
from roorient.strip.orient import orient_strip, pair_of
from roorient.strip.propagate import outputs
from roorient.strip.result import record_schema, to_dict
from roorient.strip.sensitivity import model_jacobian
from roorient.strip.simulate import simulate_strip

BX = 92.0
FOCAL = 152.0
NOISE = 0.005


def _blunder(obs, photo="3", nth=4, dy=0.1):
    """obs with dy added to y of the nth point of ``photo``; the point's name."""
    i = [k for k, ph in enumerate(obs.photos) if ph == photo][nth]
    y = obs.y.copy()
    y[i] += dy
    return replace(obs, y=y), obs.points[i]


@pytest.mark.parametrize("criterion", ["parallax", "coplanarity"])
def test_snooping_names_the_blunder_and_the_strip_keeps_the_truth(criterion):
    obs0, truth = simulate_strip(6, seed=1)
    obs0 = replace(obs0, sigma=np.full(len(obs0.x), NOISE))  # noise-free, sigma 0.005 mm
    obs, bad = _blunder(obs0)
    cen, _, _ = truth.in_strip_system(BX)
    plain = orient_strip(obs, focal=FOCAL, bx=BX, sigma0=1.0, std=False, criterion=criterion)
    assert np.abs(plain.chained.centres - cen).max() > 0.05  # the blunder bends the strip
    res = orient_strip(obs, focal=FOCAL, bx=BX, sigma0=1.0, std=False, criterion=criterion,
                       snoop=True)
    named = [[r["point"] for r in rej] for rej in res.rejected]
    assert named == [[], [bad], [bad], [], []]  # photo 3 is in models 2-3 and 3-4
    assert all(bad not in g.points for g in res.geometry[1:3])
    assert all(bad not in t for t in res.chained.transfer)
    assert np.abs(res.chained.centres - cen).max() < 1e-7 * BX * 6


def test_noisy_strip_with_a_blunder_matches_the_truth_within_its_std():
    obs0, truth = simulate_strip(6, seed=1, noise=NOISE)
    obs, bad = _blunder(obs0)
    res = orient_strip(obs, focal=FOCAL, bx=BX, sigma0=1.0, snoop=True)
    assert [r["point"] for rej in res.rejected for r in rej] == [bad, bad]
    cen, _, _ = truth.in_strip_system(BX)
    k = len(res.models)
    sd = res.std[k + 6 * k:k + 6 * k + 3]
    assert np.all(np.abs(res.chained.centres[-1] - cen[-1]) < 4 * sd)
    rec = to_dict(res)
    jsonschema.validate(rec, record_schema())
    assert [r["point"] for r in rec["models"][1]["rejected"]] == [bad]


def test_pair_jacobian_of_the_parallax_criterion_gives_model_jacobian_std():
    """The criterion-agnostic Jacobian (central differences of orient_pair) against the
    parallax criterion's implicit one: the same std of the elements (0.1 %)."""
    obs, _ = simulate_strip(3, seed=4, noise=NOISE)
    pair = pair_of(obs, "1", "2", FOCAL)
    r = orient_pair(pair, bx=BX, sigma0=1.0, std=False)
    o = np.column_stack([pair.x1, pair.y1, pair.x2, pair.y2])
    a = model_jacobian(o, FOCAL, BX, r.totals, np.asarray(pair.sigma))[:5]
    b = pair_jacobian(solver(pair, r, "parallax"), o, FOCAL)[:5]
    assert np.allclose(np.sqrt(np.sum(a**2, 1)), np.sqrt(np.sum(b**2, 1)), rtol=1e-3)


@pytest.mark.parametrize("criterion", ["coplanarity", "collinearity"])
def test_each_criterion_std_agree_with_a_small_monte_carlo(criterion):
    """20 noisy strips of 4 photos: the spread of the last photo's X, Y, Z, omega, phi,
    kappa against the std propagated under the criterion, within 50 % (3 standard errors
    of a std from 20 runs; 150 runs: benchmarks/strip_montecarlo.py RUNS 6 CRITERION)."""
    obs0, _ = simulate_strip(4, seed=1)
    first = replace(obs0, sigma=np.full(len(obs0.x), NOISE))
    pred = orient_strip(first, focal=FOCAL, bx=BX, sigma0=1.0, criterion=criterion)
    k = len(pred.models)
    last = slice(k + 6 * k, k + 6 * k + 6)
    sd = pred.std[last]
    rng = np.random.default_rng(7)
    runs = []
    for _ in range(20):
        o = replace(first, x=obs0.x + rng.normal(0, NOISE, len(obs0.x)),
                    y=obs0.y + rng.normal(0, NOISE, len(obs0.x)))
        r = orient_strip(o, focal=FOCAL, bx=BX, sigma0=1.0, std=False, criterion=criterion)
        runs.append(outputs(r.geometry, r.q)[last])
    ratio = np.std(np.array(runs), axis=0, ddof=1) / sd
    assert np.all(np.abs(ratio - 1) < 0.5), ratio


def test_cli_strip_snoop_names_the_point(tmp_path, capsys):
    obs0, _ = simulate_strip(5, seed=1, noise=NOISE)
    obs, bad = _blunder(obs0)
    f = tmp_path / "obs.csv"
    lines = ["# focal: 152.0", "# unit: mm", "photo,point,x,y,sigma"]
    for ph, pt, x, y in zip(obs.photos, obs.points, obs.x, obs.y):
        lines.append(f"{ph},{pt},{float(x)!r},{float(y)!r},0.005")
    f.write_text("\n".join(lines) + "\n")
    code, out, err = run(["strip", str(f), "--snoop", "--criterion", "coplanarity",
                          "--sigma0", "1", "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    jsonschema.validate(rec, record_schema())
    assert rec["criterion"] == "coplanarity" and "coplanarity" in rec["propagation"]
    assert [r["point"] for r in rec["models"][1]["rejected"]] == [bad]
    assert f"model 2-3: point {bad}" in err and "scale transfer" in err
    assert bad not in rec["models"][2]["transfer_points"]
