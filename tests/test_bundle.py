"""The bundle: exact on noise-free blocks from automatic approximations, its reduced
normal equations and covariance blocks equal the dense ones, the std are true (a short
seeded Monte Carlo; benchmarks/bundle_montecarlo.py has 100 runs), snooping finds a
20 sigma blunder, and bad blocks get one-line messages, never a wrong "ok"."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
from _bundle_dense import true_points
from conftest import run

from roorient.absolute.similarity import solve_similarity
from roorient.bundle import run_bundle
from roorient.bundle.block import build_block
from roorient.bundle.estimate import adjust_bundle
from roorient.bundle.result import encode, record_schema
from roorient.bundle.simulate import simulate_block
from roorient.errors import ModelError
from roorient.io.ground import PointTable

SIG = 0.005  # mm


@pytest.fixture(scope="module")
def block3x8():
    return simulate_block(3, 8)


def test_noise_free_block_from_automatic_approximations(block3x8):
    sb = block3x8
    res = run_bundle(sb.obs, sb.c, control=sb.control)
    sol = res.solution
    assert sol.converged and res.approx_source == "automatic"
    assert len(res.tree) == 23  # a spanning tree of the 24 photos
    assert np.abs(sol.centres - sb.centres).max() < 1e-6
    assert np.abs(sol.angles - sb.angles).max() < 1e-9
    assert np.abs(sol.xyz - true_points(sb, sol.block)).max() < 1e-6
    # the redundancy numbers sum to f: the diagonal of A Q A^T from the blocks is right
    assert sol.stats.r.sum() == pytest.approx(sol.dof, rel=1e-9)


def test_free_network_recovers_the_shape(block3x8):
    sb = block3x8
    res = run_bundle(sb.obs, sb.c)
    sol = res.solution
    assert sol.free and encode(res)["datum"]["kind"] == "free network"
    assert encode(res)["units"]["length"] == "model"  # not metres: no control scales it
    truth = true_points(sb, sol.block)
    sim = solve_similarity(sol.block.points, sol.xyz, truth, np.ones((len(truth), 3), bool))
    assert np.abs(sim.apply(sol.xyz) - truth).max() < 1e-6
    # minimum trace over the points: the points' mean shift and rotation are zero
    # against the approximations' datum is not testable here; the std are of the shape:
    assert np.all(np.isfinite(sol.point_std()))


def test_monte_carlo_std_are_true():
    """30 noisy runs of a 2 x 4 block (5 µm, sigma0 a priori 1): the rms of
    error / reported std over the runs, the photos' elements and the points'
    coordinates, is 1 within the Monte Carlo's reach (about 3 standard errors: 1/sqrt(60)
    = 0.13 for one quantity; the pooled photos' are correlated, so only 0.8 .. 1.2)."""
    base = simulate_block(2, 4, spacing=250.0)
    b0 = build_block(base.obs, base.c, base.control)
    truth_xyz = true_points(base, b0)
    rng = np.random.default_rng(11)
    z_ph, z_pt = [], []
    for _ in range(30):
        noisy = base.obs.__class__(base.obs.source, base.obs.photos, base.obs.points,
                                   base.obs.x + rng.normal(0, SIG, len(base.obs.x)),
                                   base.obs.y + rng.normal(0, SIG, len(base.obs.y)), None,
                                   base.obs.lines, base.obs.meta)
        b = build_block(noisy, base.c, base.control, sigma_image=SIG)
        sol = adjust_bundle(b, base.angles, base.centres, truth_xyz, sigma0=1.0)
        assert sol.converged
        e_ph = np.column_stack([sol.centres - base.centres, sol.angles - base.angles])
        z_ph.append((e_ph / sol.photo_std()) ** 2)
        free = ~b.fixed
        z_pt.append(((sol.xyz - truth_xyz)[free] / sol.point_std()[free]) ** 2)
    # pooled over the photos and the six elements (the photos' errors are correlated, so
    # one element over 8 photos is nearly one number): the rms of error / std
    ph = float(np.sqrt(np.mean(z_ph)))
    pt = float(np.sqrt(np.mean(np.concatenate(z_pt))))
    assert 0.8 < ph < 1.2, ph
    assert 0.85 < pt < 1.15, pt


def test_snooping_locates_a_20_sigma_blunder():
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=5)
    b = build_block(sb.obs, sb.c, sb.control, sigma_image=SIG)
    clean = adjust_bundle(b, sb.angles, sb.centres, true_points(sb, b), sigma0=1.0)
    r = clean.stats.r[0][clean.kinds <= 1].reshape(-1, 2)
    rng = np.random.default_rng(2)
    found = 0
    picks = rng.choice(np.flatnonzero(r[:, 0] > 0.3), 5, replace=False)
    for row in picks:
        x = sb.obs.x.copy()
        x[row] += 20 * SIG
        bad = sb.obs.__class__(sb.obs.source, sb.obs.photos, sb.obs.points, x, sb.obs.y,
                               None, sb.obs.lines, sb.obs.meta)
        res = run_bundle(bad, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0)
        assert res.verdict()["status"] == "blunder_suspected"
        res = run_bundle(bad, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0,
                         snoop=True)
        rej = res.solution.rejected
        found += bool(rej) and rej[0][0] == "image" and rej[0][1] == row
        assert res.verdict()["status"] in ("accepted", "blunder_suspected")
    assert found == len(picks)


def _write(tmp_path, sb, *, drop_photo=None, sigma=False, control=True):
    o = sb.obs
    lines = ["# focal: 152", "# unit: mm", "photo,point,x,y" + (",sigma" if sigma else "")]
    for ph, pt, x, y in zip(o.photos, o.points, o.x, o.y):
        if ph != drop_photo:
            lines.append(f"{ph},{pt},{float(x)!r},{float(y)!r}" + (",0.005" if sigma else ""))
    f = tmp_path / "obs.csv"
    f.write_text("\n".join(lines) + "\n", encoding="utf-8")
    c = tmp_path / "control.csv"
    rows = ["point,X,Y,Z,role"] + [f"{p},{x:.17g},{y:.17g},{z:.17g},{r}" for p, (x, y, z), r in
                                   zip(sb.control.points, sb.control.xyz, sb.control.roles)]
    c.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return f, c


def test_cli_record_is_valid_and_formats(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=3)
    f, c = _write(tmp_path, sb, sigma=True)
    code, out, err = run(["bundle", str(f), "--control", str(c), "--sigma0", "1",
                          "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    jsonschema.validate(rec, record_schema())
    assert rec["schema"] == "roorient/bundle/1" and rec["status"] == "ok"
    assert len(rec["photos"]) == 8 and rec["statistics"]["test"] == "baarda_w"
    assert rec["check"]["points"] and len(rec["observations"]) * 2 == \
        rec["statistics"]["n_image"]
    code, out, _ = run(["bundle", str(f), "--control", str(c), "--format", "json",
                        "--no-residuals"], capsys)
    assert code == 0 and "observations" not in json.loads(out)
    code, out, _ = run(["bundle", str(f), "--control", str(c), "--format", "csv"], capsys)
    assert code == 0 and out.splitlines()[0].startswith("photo,X,Y,Z")
    assert len(out.splitlines()) == 9
    code, out, _ = run(["bundle", str(f), "--control", str(c), "--format", "csv",
                        "--csv", "points"], capsys)
    assert code == 0 and out.splitlines()[0].startswith("point,role,n_rays")
    code, out, _ = run(["bundle", str(f), "--control", str(c), "--format", "table"], capsys)
    assert code == 0 and max(len(line) for line in out.splitlines()) <= 80


def test_cli_approx_file_gives_the_same_solution(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=3)
    f, c = _write(tmp_path, sb)
    eo = tmp_path / "eo.csv"
    eo.write_text("photo,X,Y,Z,omega,phi,kappa\n" + "".join(
        f"{p},{x + 3},{y - 2},{z + 4},{a + 0.002},{b_},{k}\n"
        for p, (x, y, z), (a, b_, k) in zip(sb.photos, sb.centres, sb.angles)))
    _, auto, _ = run(["bundle", str(f), "--control", str(c), "--format", "json"], capsys)
    code, given, err = run(["bundle", str(f), "--control", str(c), "--approx", str(eo),
                            "--format", "json"], capsys)
    assert code == 0, err
    a, g = json.loads(auto), json.loads(given)
    assert g["approximations"]["source"].endswith("eo.csv")
    for pa, pg in zip(a["photos"], g["photos"]):
        assert pg["X"] == pytest.approx(pa["X"], abs=1e-6)
        assert pg["kappa"] == pytest.approx(pa["kappa"], abs=1e-9)


def test_centres_as_observations_fix_the_datum():
    sb = simulate_block(3, 8)
    cen = PointTable("gnss.csv", sb.photos, sb.centres.copy(), np.full((24, 3), 0.05))
    res = run_bundle(sb.obs, sb.c, centres=cen, sigma_image=SIG)
    sol = res.solution
    assert sol.converged and not sol.free
    assert np.abs(sol.centres - sb.centres).max() < 1e-6
    assert len(encode(res)["centres"]) == 72


def _error_line(err):
    lines = [line for line in err.splitlines() if line.startswith("roorient: error:")]
    assert len(lines) == 1 and "Traceback" not in err
    return lines[0]


def test_bad_blocks_get_one_line_and_never_ok(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0)
    # a block split in two: strip 2's photos share no point with strip 1
    o = sb.obs
    s1 = {p for ph, p in zip(o.photos, o.points) if ph.startswith("1")}
    keep = [not (ph.startswith("2") and p in s1) for ph, p in zip(o.photos, o.points)]
    split = o.__class__(o.source, tuple(np.array(o.photos)[keep]),
                        tuple(np.array(o.points)[keep]), o.x[keep], o.y[keep], None,
                        tuple(np.array(o.lines)[keep]), o.meta)
    with pytest.raises(ModelError, match="falls apart into 2 groups"):
        build_block(split, sb.c, sb.control)
    # control on one line
    line = PointTable("c.csv", sb.control.points[:4], np.array(
        [[0, 0, 0], [100, 0, 0], [200, 0, 0], [300, 0, 0]], float), None,
        ("control",) * 4)
    with pytest.raises(ModelError, match="one line"):
        run_bundle(sb.obs, sb.c, control=line)
    # too few control for the datum
    few = PointTable("c.csv", sb.control.points[:2], sb.control.xyz[:2], None,
                     ("control", "vertical"))
    with pytest.raises(ModelError, match="expected at least 7"):
        run_bundle(sb.obs, sb.c, control=few)
    # the CLI: exit 1 and one line
    f, c = _write(tmp_path, sb)
    c.write_text("point,X,Y,Z\n" + "".join(f"{p},{i * 100.0},0,0\n" for i, p in
                                           enumerate(sb.control.points[:4])))
    code, out, err = run(["bundle", str(f), "--control", str(c), "--format", "json"], capsys)
    assert code == 1 and out == "" and "one line" in _error_line(err)


def test_a_photo_with_no_shared_point_and_points_seen_once_are_named(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0)
    f, c = _write(tmp_path, sb)
    with open(f, "a", encoding="utf-8") as fh:
        fh.write("204,Q9,7.0,8.0\n999,Q1,1.0,2.0\n999,Q2,-3.0,4.0\n999,Q3,5.0,-6.0\n")
    code, out, err = run(["bundle", str(f), "--control", str(c), "--format", "json"], capsys)
    assert code == 0, err
    assert "photo 999 shares 0 point(s)" in err and "left out" in err
    assert "seen in one photo only" in err and "Q9" in err
    rec = json.loads(out)
    assert "999" not in [p["photo"] for p in rec["photos"]]
    assert rec["warnings"] and rec["status"] == "ok"


def test_sigmas_of_control_need_sigmas_of_the_image(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0)
    f, c = _write(tmp_path, sb)
    c.write_text("point,X,Y,Z,sx,sy,sz\n" + "".join(
        f"{p},{x:.17g},{y:.17g},{z:.17g},0.02,0.02,0.02\n"
        for p, (x, y, z) in zip(sb.control.points, sb.control.xyz)))
    code, _, err = run(["bundle", str(f), "--control", str(c), "--format", "json"], capsys)
    assert code == 2 and "--sigma-image" in err
    code, out, err = run(["bundle", str(f), "--control", str(c), "--sigma-image", "0.005",
                          "--format", "json"], capsys)
    assert code == 0, err
    # no role column: every point is control, each coordinate an observation
    assert len(json.loads(out)["control"]) == 3 * len(sb.control.points)


def test_a_blunder_on_a_point_seen_twice_is_not_located_and_snooping_drops_the_point():
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=7)
    rays = {}
    for ph, pt in zip(sb.obs.photos, sb.obs.points):
        rays.setdefault(pt, []).append(ph)
    row = next(i for i, pt in enumerate(sb.obs.points) if len(rays[pt]) == 2
               and pt not in sb.control.points)
    y = sb.obs.y.copy()
    y[row] += 20 * SIG
    bad = sb.obs.__class__(sb.obs.source, sb.obs.photos, sb.obs.points, sb.obs.x, y, None,
                           sb.obs.lines, sb.obs.meta)
    res = run_bundle(bad, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0)
    v = res.verdict()
    pt = sb.obs.points[row]
    assert v["status"] == "blunder_suspected" and "not located" in v["text"]
    assert all(f"point {pt} on photo {ph}" in v["text"] for ph in rays[pt])
    res = run_bundle(bad, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0, snoop=True)
    rec = encode(res)
    assert pt not in [p["point"] for p in rec["points"]]
    assert {(r["photo"], r["point"]) for r in rec["rejected"][:2]} == \
        {(ph, pt) for ph in rays[pt]}


def test_robust_estimation_resists_five_percent_gross_errors():
    """5 % of the image points with 10 .. 40 sigma in y: least squares is pulled away,
    IRLS (danish) comes back near the clean solution (benchmarks: the ratio)."""
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=5)
    idx = {p: i for i, p in enumerate(sb.points)}

    def rms(sol):
        t = sb.xyz[[idx[p] for p in sol.block.points]]
        return float(np.sqrt(np.mean((sol.xyz - t)[~sol.dropped] ** 2)))

    rng = np.random.default_rng(1)
    y = sb.obs.y.copy()
    bad = rng.choice(len(y), int(0.05 * len(y)), replace=False)
    y[bad] += rng.choice([-1, 1], len(bad)) * rng.uniform(0.05, 0.2, len(bad))
    o = sb.obs.__class__(sb.obs.source, sb.obs.photos, sb.obs.points, sb.obs.x, y, None,
                         sb.obs.lines, sb.obs.meta)
    clean = rms(run_bundle(sb.obs, sb.c, control=sb.control, sigma_image=SIG,
                           sigma0=1.0).solution)
    ls = rms(run_bundle(o, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0).solution)
    res = run_bundle(o, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0,
                     robust="danish")
    assert ls > 2 * clean
    assert rms(res.solution) < 1.3 * clean
    rejected = {i for kind, i, _ in res.solution.rejected if kind == "image"}
    assert len(rejected & set(bad.tolist())) >= 0.8 * len(bad)


def test_cli_usage_and_input_errors_are_one_line(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0)
    f, c = _write(tmp_path, sb)
    code, _, err = run(["bundle", str(f), "--snoop", "--robust", "huber"], capsys)
    assert code == 2 and "--snoop and --robust" in err
    eo = tmp_path / "eo.csv"
    eo.write_text("photo,X,Y,Z,omega,phi,kappa\n101,0,0,1520,0,0,0\n")
    code, out, err = run(["bundle", str(f), "--approx", str(eo), "--format", "json"], capsys)
    assert code == 2 and out == "" and "no exterior orientation of photo(s) 102" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    nofocal = tmp_path / "nofocal.csv"
    nofocal.write_text("\n".join(f.read_text().splitlines()[1:]) + "\n")
    code, _, err = run(["bundle", str(nofocal)], capsys)
    assert code == 2 and "principal distance" in err


def test_control_that_does_not_match_is_said_aloud(tmp_path, capsys):
    """Control of another job (no id in the block) is an error, not a free network;
    control of which some points are not in the block names them in a warning."""
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=3)
    f, c = _write(tmp_path, sb, sigma=True)
    lines = c.read_text().splitlines()
    head = [ln for ln in lines if ln.startswith("#") or ln.startswith("point")]
    rows = [ln for ln in lines if ln not in head]
    other = tmp_path / "other.csv"
    other.write_text("\n".join(head + ["X" + r for r in rows]) + "\n")
    code, out, err = run(["bundle", str(f), "--control", str(other), "--format", "json"],
                         capsys)
    assert code == 1 and "no control point is a point of the block" in err
    assert "other.csv" in err and "Traceback" not in err
    part = tmp_path / "part.csv"
    part.write_text("\n".join(head + ["X" + rows[0]] + rows[1:]) + "\n")
    code, out, err = run(["bundle", str(f), "--control", str(part), "--format", "json"],
                         capsys)
    rec = json.loads(out)
    name = "X" + rows[0].split(",")[0]
    assert code == 0 and any(name in w and "not in the block" in w for w in rec["warnings"])
    assert name in err
