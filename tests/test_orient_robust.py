"""Robust orient: --snoop / --robust through the adjust code, on pairs with gross
mismatches (a small seeded version of benchmarks/orient_robust.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

from roorient.io.images import ImagePair
from roorient.relative.iterate import orient_pair, project_pair

FOCAL, BX, SIGMA = 153.0, 90.0, 0.005


def simulate(rng: np.random.Generator, n: int, share: float):
    """Truth, the pair with mismatches, the clean points alone, the mismatch mask
    (the same model as benchmarks/orient_robust.py)."""
    truth = np.concatenate([rng.uniform(-5, 5, 2), np.radians(rng.uniform(-4, 4, 3))])
    X = rng.uniform(-0.1 * BX, 1.1 * BX, n)
    Y = rng.uniform(-90.0, 90.0, n)
    Z = -FOCAL * (1 + rng.uniform(-0.1, 0.1, n))
    x1, y1, x2, y2 = (c + rng.normal(0, SIGMA, n)
                      for c in project_pair(X, Y, Z, focal=FOCAL, bx=BX, totals=truth))
    bad = np.zeros(n, bool)
    bad[rng.choice(n, int(round(share * n)), replace=False)] = True
    size = rng.uniform(0.5, 20.0, bad.sum())
    angle = rng.uniform(0, 2 * np.pi, bad.sum())
    x2, y2 = x2.copy(), y2.copy()
    x2[bad] += size * np.cos(angle)
    y2[bad] += size * np.sin(angle)
    pts = tuple(f"P{i}" for i in range(n))

    def pair(keep):
        return ImagePair(name="mc", source=None, points=tuple(p for p, k in zip(pts, keep) if k),
                         x1=x1[keep], y1=y1[keep], x2=x2[keep], y2=y2[keep], sigma=None,
                         focal=FOCAL)

    return truth, pair(np.ones(n, bool)), pair(~bad), bad


def test_robust_reaches_the_clean_least_squares_accuracy():
    # benchmarks/orient_robust.py runs 100 pairs of 500 points and each weight function
    rng = np.random.default_rng(2026)
    err_r, err_c = [], []
    for _ in range(10):
        truth, dirty, clean, bad = simulate(rng, 120, 0.2)
        r = orient_pair(dirty, bx=BX, robust="huber", std=False)
        c = orient_pair(clean, bx=BX, std=False)
        assert r.converged
        err_r.append(r.totals - truth)
        err_c.append(c.totals - truth)
    ratio = np.sqrt(np.mean(np.square(err_r), 0) / np.mean(np.square(err_c), 0))
    assert np.all(ratio <= 1.10), ratio


def test_rejected_points_are_the_mismatches_with_their_test_values():
    truth, dirty, _, bad = simulate(np.random.default_rng(8), 100, 0.2)
    res = orient_pair(dirty, bx=BX, robust="huber")
    assert res.accepted is not None
    # no good point is lost, and nearly every mismatch is caught (one moved along the
    # base makes no y-parallax and cannot be)
    assert not np.any(~bad & ~res.accepted)
    assert np.count_nonzero(bad & ~res.accepted) >= 0.9 * np.count_nonzero(bad)
    names = {e["point"] for e in res.rejected}
    assert names == {p for p, a in zip(dirty.points, res.accepted) if not a}
    crit = res.robust["irls"]["reject_above"] if res.robust else None
    assert crit == pytest.approx(3.2905, abs=1e-4)
    assert all(e["w"] is None or abs(e["w"]) > crit for e in res.rejected)
    rec = res.to_dict()
    assert rec["n_accepted"] == res.n == int(np.count_nonzero(res.accepted))
    assert len(rec["points"]) == 100 and rec["redundancy"] == res.n - 5
    assert {p["point"] for p in rec["points"] if not p["accepted"]} == names


def test_snooping_removes_a_blunder_one_by_one():
    truth, dirty, clean, bad = simulate(np.random.default_rng(4), 40, 0.05)
    res = orient_pair(dirty, bx=BX, snoop=True)
    ref = orient_pair(clean, bx=BX)
    assert res.accepted is not None and np.array_equal(~res.accepted, bad)
    assert res.robust is not None and len(res.robust["snooping"]) == 2
    assert np.allclose(res.totals, ref.totals, atol=1e-9)
    assert res.std is not None and np.allclose(res.std, ref.std, rtol=1e-6)


def test_robust_goes_through_the_adjust_weight_functions(monkeypatch):
    import roorient.adjustment.robust as rob

    calls = []
    real = rob.weight_factor

    def counting(method, u):
        calls.append(method)
        return real(method, u)

    monkeypatch.setattr(rob, "weight_factor", counting)
    _, dirty, _, _ = simulate(np.random.default_rng(1), 60, 0.2)
    orient_pair(dirty, bx=BX, robust="danish", std=False)
    assert calls and set(calls) == {"danish"}


@pytest.mark.parametrize("criterion", ["coplanarity", "collinearity"])
def test_robust_with_another_criterion_fits_it_on_the_accepted_points(criterion):
    _, dirty, clean, bad = simulate(np.random.default_rng(12), 80, 0.2)
    res = orient_pair(dirty, bx=BX, robust="huber", criterion=criterion)
    ref = orient_pair(clean, bx=BX, criterion=criterion)
    assert res.criterion == criterion and res.accepted is not None
    assert np.array_equal(res.accepted, ~bad)
    assert np.allclose(res.totals, ref.totals, atol=1e-9)


def test_the_least_median_start_finds_a_contaminated_pair():
    from roorient.relative.iterate import _ransac  # noqa: PLC2701  (a test of the start)
    from roorient.relative.rays import check_pair

    truth, dirty, clean, _ = simulate(np.random.default_rng(21), 150, 0.4)
    start = _ransac(check_pair(dirty, bx=BX))["totals"]
    ref = orient_pair(clean, bx=BX)
    assert ref.std is not None
    assert np.all(np.abs(start - ref.totals) < 20 * ref.std)
    res = orient_pair(dirty, bx=BX, robust="huber", start=start)
    assert np.allclose(res.totals, ref.totals, atol=1e-9)


def test_cli_names_rejected_points_on_stderr_and_in_the_record(tmp_path, capsys):
    _, dirty, _, bad = simulate(np.random.default_rng(8), 30, 0.1)
    f = tmp_path / "pair.csv"
    rows = ["# focal: 153", "point,x1,y1,x2,y2"]
    rows += [f"{p},{a:.4f},{b:.4f},{c:.4f},{d:.4f}"
             for p, a, b, c, d in zip(dirty.points, dirty.x1, dirty.y1, dirty.x2, dirty.y2)]
    f.write_text("\n".join(rows) + "\n")
    code, out, err = run(["orient", str(f), "--bx", "90", "--robust", "huber",
                          "--format", "json"], capsys)
    assert code == 0
    rec = json.loads(out)
    names = sorted(e["point"] for e in rec["rejected"])
    assert names == sorted(p for p, b in zip(dirty.points, bad) if b)
    for e in rec["rejected"]:
        assert f"point {e['point']} (line " in err and "test value" in err
    code, out, _ = run(["orient", str(f), "--bx", "90", "--snoop", "--format", "table"],
                       capsys)
    assert code == 0 and "rejected" in out


def test_robust_collinearity_keeps_the_bundle_point_sigmas():
    _, dirty, clean, bad = simulate(np.random.default_rng(12), 60, 0.2)
    res = orient_pair(dirty, bx=BX, robust="huber", criterion="collinearity")
    ref = orient_pair(clean, bx=BX, criterion="collinearity")
    assert res.point_std is not None and ref.point_std is not None
    assert res.point_std.shape == (60, 3) and np.all(np.isfinite(res.point_std))
    assert np.allclose(res.point_std[~bad], ref.point_std, rtol=1e-6)
