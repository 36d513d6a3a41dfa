"""`absolute` weights the fit by the model's covariance and carries it into every
object-space std (issue 22, item 3): an orient record's precision is rebuilt into the
full covariance of its cameras and points (roorient.absolute.model_cov), checked against
a seeded Monte Carlo of the whole chain (noisy images -> orient -> absolute)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

from roorient.absolute.result import orient_absolute
from roorient.absolute.similarity import transform
from roorient.io.ground import PointTable
from roorient.io.model_input import model_of_record, read_model
from roorient.relative.iterate import orient, project_pair

NOISE = 0.005  # mm, image
CTRL = 0.05  # object unit, control
TRUE = np.array([10.0, *np.radians([3.0, -4.0, 120.0]), 5000.0, 8000.0, 900.0])
N = 15
CONTROL = (0, 1, 2, 3, 4, 5, 6)


def _pair():
    rng = np.random.default_rng(3)
    X, Y = rng.uniform(-5, 95, N), rng.uniform(-85, 85, N)
    Z = -152 + rng.uniform(-12, 12, N)
    totals = np.array([2.0, -1.5, *np.radians([2.0, -1.0, 3.0])])
    u = project_pair(X, Y, Z, focal=152.0, bx=92.0, totals=totals)
    return np.array(u), transform(TRUE, np.column_stack([X, Y, Z]))


POINTS = tuple(f"P{i:02d}" for i in range(N))
ROLES = tuple("control" if i in CONTROL else "check" for i in range(N))


def _record(u):
    return orient(*u, focal=152.0, bx=92.0, sigma=NOISE, sigma0=1.0,
                  points=POINTS).to_dict()


def _control(known):
    return PointTable("<control>", POINTS, known, np.full((N, 3), CTRL), ROLES)


def test_check_points_spread_matches_their_std_with_the_model_covariance():
    """60 runs: the check points' errors over their reported std (pooled over the 24
    check coordinates, sqrt(mean((e/s)^2))) within 0.15 of 1; 0.15 is 3 standard errors
    of this pooled ratio, found from its spread over independent seeds (the check
    points' errors are correlated through the fit).  benchmarks/absolute_montecarlo.py
    runs more (0.9-1.1 for every coordinate).  The check points' known coordinates are
    exact, so e is the transformed point's own error."""
    u0, obj = _pair()
    chk = [i for i in range(N) if i not in CONTROL]
    rng = np.random.default_rng(20261218)
    z = []
    for _ in range(60):
        model = model_of_record(_record(u0 + rng.normal(0, NOISE, u0.shape)), "<mc>")
        known = obj + rng.normal(0, CTRL, obj.shape)
        known[chk] = obj[chk]
        res = orient_absolute(model, _control(known), sigma0=1.0)
        assert res.precision is not None and res.precision.with_model
        z.append(res.check_errors / res.precision.point_std[chk])
    pooled = float(np.sqrt(np.mean(np.square(z))))
    assert abs(pooled - 1) < 0.15, pooled


def test_the_model_part_dominates_here_and_the_parts_add_up(tmp_path, capsys):
    """The record gives every point's std and its two parts (sX_control, sX_model):
    sX^2 = sX_control^2 + sX_model^2.  At this scale the model's part is the larger, so
    the control's alone (today's std) would be too small."""
    u0, obj = _pair()
    f = tmp_path / "pair.json"
    f.write_text(json.dumps(_record(u0)))
    ctl = tmp_path / "c.csv"
    ctl.write_text("# unit: m\npoint,X,Y,Z,sx,sy,sz,role\n" + "".join(
        f"{p},{x!r},{y!r},{z!r},{CTRL},{CTRL},{CTRL},{r}\n"
        for p, (x, y, z), r in zip(POINTS, obj.tolist(), ROLES)))
    code, out, err = run(["absolute", str(f), "--control", str(ctl), "--sigma0", "1",
                          "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["model_precision"].startswith("rebuilt from the orient record")
    for p in rec["points"]:
        for a in "XYZ":
            total = p[f"s{a}_control"] ** 2 + p[f"s{a}_model"] ** 2
            assert np.isclose(p[f"s{a}"] ** 2, total, rtol=1e-9)
    chk = [p for p in rec["points"] if p["point"] not in [POINTS[i] for i in CONTROL]]
    assert all(p["sZ_model"] > p["sZ_control"] for p in chk)
    right = rec["photos"][1]
    assert right["sX_model"] > 0 and right["sX"] ** 2 == pytest.approx(
        right["sX_control"] ** 2 + right["sX_model"] ** 2, rel=1e-9)


def test_rebuilt_covariance_reproduces_the_records_point_std():
    """The rebuilt Sigma_z's diagonal gives back each point's sX, sY, sZ of the record
    (their image part is fitted to them, the elements' part is exact)."""
    from roorient.absolute.model_cov import orient_model_cov

    u0, _ = _pair()
    rng = np.random.default_rng(5)
    model = model_of_record(_record(u0 + rng.normal(0, NOISE, u0.shape)), "<r>")
    assert model.precision is not None
    cov = orient_model_cov(model.precision, model.xyz)
    assert cov is not None
    sd = np.sqrt(np.diag(cov)[12:]).reshape(-1, 3)
    assert np.allclose(sd, model.precision.point_sd, rtol=0.02)
    # the points are correlated through the shared elements
    corr = cov[12:15, 15:18] / np.outer(sd[0], sd[1])
    assert np.abs(corr).max() > 0.3


def test_a_model_csv_is_taken_as_error_free_and_says_so(tmp_path, capsys):
    u0, obj = _pair()
    model = model_of_record(_record(u0), "<r>")
    m = tmp_path / "model.csv"
    m.write_text("point,X,Y,Z\n" + "".join(f"{p},{x!r},{y!r},{z!r}\n"
                                           for p, (x, y, z) in zip(POINTS, model.xyz.tolist())))
    ctl = tmp_path / "c.csv"
    ctl.write_text("point,X,Y,Z,sx,sy,sz,role\n" + "".join(
        f"{p},{x!r},{y!r},{z!r},{CTRL},{CTRL},{CTRL},{r}\n"
        for p, (x, y, z), r in zip(POINTS, obj.tolist(), ROLES)))
    code, out, err = run(["absolute", str(m), "--control", str(ctl), "--format", "json"],
                         capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert "taken as error-free" in rec["model_precision"]
    assert "with_model" not in rec and all(p["sX_model"] == 0 for p in rec["points"])
    assert read_model(str(m)).precision is None


def test_the_rebuild_takes_the_pairs_one_point_jacobians(monkeypatch):
    """The rebuilt covariance's J_theta and J_u are relative.precision.point_jacobians,
    the derivatives the pair's own point std come from (one function, not a copy)."""
    import roorient.absolute.model_cov as mc
    from roorient.relative import precision

    calls = []

    def spy(*args, **kwargs):
        calls.append(args)
        return precision.point_jacobians(*args, **kwargs)

    monkeypatch.setattr(mc, "point_jacobians", spy)
    u0, _ = _pair()
    model = model_of_record(_record(u0), "<r>")
    assert model.precision is not None
    assert mc.orient_model_cov(model.precision, model.xyz) is not None
    assert len(calls) == 1 and len(calls[0][0][0]) == len(model.xyz)
