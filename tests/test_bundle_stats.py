"""The bundle's statistics and reliability (issue 23): data snooping over many positions
of a block, the table's test heading (w or τ), and the bad blocks of the issue at the
command line (one line, the documented exit code, never a wrong "ok")."""

from __future__ import annotations

import functools
import json
from dataclasses import replace

import numpy as np
import pytest
from conftest import run

from roorient.bundle.block import build_block
from roorient.bundle.estimate import adjust_bundle
from roorient.bundle.simulate import simulate_block

SIG = 0.005  # mm


def _write(tmp_path, sb, rows=None):
    o = sb.obs
    keep = range(len(o.x)) if rows is None else rows
    lines = ["# focal: 152", "# unit: mm", "photo,point,x,y"] + [
        f"{o.photos[i]},{o.points[i]},{float(o.x[i])!r},{float(o.y[i])!r}" for i in keep]
    f = tmp_path / "obs.csv"
    f.write_text("\n".join(lines) + "\n", encoding="utf-8")
    c = tmp_path / "control.csv"
    c.write_text("point,X,Y,Z,role\n" + "".join(
        f"{p},{x!r},{y!r},{z!r},{r}\n" for p, (x, y, z), r in
        zip(sb.control.points, sb.control.xyz.tolist(), sb.control.roles)), encoding="utf-8")
    return f, c


@pytest.fixture(scope="module")
def snoop_block():
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=5)
    b = build_block(sb.obs, sb.c, sb.control, sigma_image=SIG)
    idx = {p: i for i, p in enumerate(sb.points)}
    clean = adjust_bundle(b, sb.angles, sb.centres, sb.xyz[[idx[p] for p in b.points]],
                          sigma0=1.0)
    assert clean.converged
    return b, clean


@pytest.mark.parametrize("rays", ["three or more", "two"])
def test_snooping_finds_a_20_sigma_blunder_wherever_r_is_over_0_3(snoop_block, rays):
    """20 image coordinates with r > 0.3, drawn at random over the block, each given a
    20 sigma blunder in turn (the issue: located in at least 95 % of cases).

    On a point seen on three photos or more the blunder is located: the first
    observation snooping rejects is that image point, and nothing else is rejected.
    On a point seen on two photos the coordinate across the base is its y-parallax,
    whose two residuals are perfectly correlated: no test can tell which ray is wrong
    (docs/bundle.md), the verdict says "not located" and snooping leaves both rays
    out; what must hold there is that the blunder is among them and nothing else is
    snooped (on a control point held fixed the two are not tied, and the blunder is
    located: its partner is then left out as a point's only ray)."""
    b, clean = snoop_block
    r = clean.stats.r[0][clean.kinds <= 1].reshape(-1, 2)
    n_rays = b.n_rays[b.point]
    want = n_rays >= 3 if rays == "three or more" else n_rays == 2
    cand = np.argwhere((r > 0.3) & want[:, None])
    rng = np.random.default_rng(3)
    picks = cand[rng.choice(len(cand), 20, replace=False)]
    hits = 0
    for row, c in picks:
        xy = b.xy.copy()
        xy[row, c] += 20 * SIG * rng.choice([-1, 1])
        bad = replace(b, xy=xy)
        sol = adjust_bundle(bad, clean.angles, clean.centres, clean.xyz, sigma0=1.0,
                            snoop=True)
        snooped = [(i, cc) for kind, i, cc in sol.rejected if kind == "image" and cc >= 0]
        if rays == "three or more":
            hits += snooped == [(row, c)]
        else:
            hits += (row in [i for i, _ in snooped]) and len(snooped) <= 2
        assert sol.converged
    assert hits >= 19, hits  # at least 95 % of 20


def test_the_table_heads_the_test_w_or_tau(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=3)
    f, c = _write(tmp_path, sb)
    base = ["bundle", str(f), "--control", str(c), "--sigma-image", "0.005",
            "--format", "table"]
    code, out, err = run(base, capsys)  # no --sigma0: Pope's tau
    assert code == 0, err
    head = next(line for line in out.splitlines() if line.startswith("photo") and "vx" in line)
    assert "τx" in head and "τy" in head and "wx" not in head
    code, out, err = run([*base, "--sigma0", "1"], capsys)  # Baarda's w
    assert code == 0, err
    head = next(line for line in out.splitlines() if line.startswith("photo") and "vx" in line)
    assert "wx" in head and "wy" in head and "τ" not in head


def _one_error_line(err, output=None):
    """The one line of the cause; with -o FILE, the line of docs/output.md's rule after
    it ("...; FILE left unchanged")."""
    lines = [line for line in err.splitlines() if line.startswith("roorient: error:")]
    assert "Traceback" not in err, err
    if output is not None:
        assert len(lines) == 2 and lines[1].endswith(f"{output} left unchanged"), err
        lines = lines[:1]
    assert len(lines) == 1, err
    return lines[0]


def test_a_block_split_in_two_is_exit_1_in_one_line(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0)
    o = sb.obs
    s1 = {p for ph, p in zip(o.photos, o.points) if ph.startswith("1")}
    keep = [i for i, (ph, p) in enumerate(zip(o.photos, o.points))
            if not (ph.startswith("2") and p in s1)]
    f, c = _write(tmp_path, sb, keep)
    out_file = tmp_path / "out.json"
    out_file.write_text("old", encoding="utf-8")
    code, out, err = run(["bundle", str(f), "--control", str(c), "--format", "json",
                          "-o", str(out_file)], capsys)
    assert code == 1 and out == ""
    assert "falls apart into 2 groups" in _one_error_line(err, out_file)
    assert out_file.read_text(encoding="utf-8") == "old"  # -o not damaged


def test_too_few_control_for_the_datum_is_exit_1_in_one_line(tmp_path, capsys):
    sb = simulate_block(2, 4, spacing=250.0)
    f, c = _write(tmp_path, sb)
    p, (x, y, z) = sb.control.points[0], sb.control.xyz[0].tolist()
    q, (x2, y2, z2) = sb.control.points[1], sb.control.xyz[1].tolist()
    c.write_text(f"point,X,Y,Z,role\n{p},{x!r},{y!r},{z!r},control\n"
                 f"{q},{x2!r},{y2!r},{z2!r},vertical\n", encoding="utf-8")
    code, out, err = run(["bundle", str(f), "--control", str(c), "--format", "json"], capsys)
    assert code == 1 and out == ""
    assert "expected at least 7" in _one_error_line(err)


def test_a_point_seen_once_and_a_photo_without_ties_never_give_a_wrong_ok(tmp_path, capsys):
    """The photo and the point are named and left out; the rest is adjusted as without
    them (the same photos, to 1e-6 m)."""
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=3)
    f, c = _write(tmp_path, sb)
    args = ["bundle", str(f), "--control", str(c), "--sigma-image", "0.005", "--format",
            "json"]
    code, plain, err = run(args, capsys)
    assert code == 0, err
    with open(f, "a", encoding="utf-8") as fh:
        fh.write("203,Q9,7.0,8.0\n999,Q1,1.0,2.0\n999,Q2,-3.0,4.0\n999,Q3,5.0,-6.0\n")
    code, out, err = run(args, capsys)
    assert code == 0, err
    assert "photo 999 shares 0 point(s)" in err and "Q9" in err
    a, b = json.loads(plain), json.loads(out)
    assert [p["photo"] for p in b["photos"]] == [p["photo"] for p in a["photos"]]
    for pa, pb in zip(a["photos"], b["photos"]):
        assert pb["X"] == pytest.approx(pa["X"], abs=1e-6)


def _mismatched(seed, frac=0.05):
    """A noisy 2 x 4 block and the same with ``frac`` of its image points mismatched:
    moved by 10 .. 40 sigma in a random direction (x and y)."""
    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=seed)
    rng = np.random.default_rng(seed + 100)
    o = sb.obs
    bad = rng.choice(len(o.x), int(frac * len(o.x)), replace=False)
    ang = rng.uniform(0.0, 2 * np.pi, len(bad))
    size = rng.uniform(10 * SIG, 40 * SIG, len(bad))
    x, y = o.x.copy(), o.y.copy()
    x[bad] += size * np.cos(ang)
    y[bad] += size * np.sin(ang)
    return sb, replace(o, x=x, y=y), bad


@functools.lru_cache(maxsize=1)
def _robust_ratios():
    """5 % gross mismatches in 20 blocks: ``--robust danish`` (automatic approximations
    from the mismatched observations) against least squares of the observations without
    the mismatches (the best any estimator can do: it knows them), pooled rms errors of
    the projection centres, the angles and the tie and check points both keep.  Least
    squares of all observations is pulled far away (the test can fail).

    Measured: 1.079, 1.074, 1.038 (centres, angles, points; docs/bundle.md).  Twenty
    blocks, because the ratio of a few is noisy: seeds 1-4 give 1.108, 1.106, 1.037,
    seeds 13-20 1.124, 1.116, 1.072, seeds 5-12 1.029, 1.030, 1.007."""
    from roorient.bundle import run_bundle

    sums = np.zeros((3, 3))  # robust, without the mismatches, least squares of all
    for seed in range(1, 21):
        sb, obs, bad = _mismatched(seed)
        b = build_block(obs, sb.c, sb.control, sigma_image=SIG)
        idx = {p: i for i, p in enumerate(sb.points)}
        truth = sb.xyz[[idx[p] for p in b.points]]
        rob = run_bundle(obs, sb.c, control=sb.control, sigma_image=SIG, sigma0=1.0,
                         robust="danish").solution
        keep = np.ones(len(b.photo), bool)
        keep[bad] = False
        best = adjust_bundle(b, sb.angles, sb.centres, truth, sigma0=1.0, active=keep)
        ls = adjust_bundle(b, sb.angles, sb.centres, truth, sigma0=1.0)
        assert rob.converged and best.converged and ls.converged
        both = ~rob.dropped & ~best.dropped & (np.array(b.roles) != "control")
        for j, sol in enumerate((rob, best, ls)):
            sums[j] += [np.sum((sol.centres - sb.centres) ** 2),
                        np.sum((sol.angles - sb.angles) ** 2),
                        np.sum((sol.xyz - truth)[both] ** 2)]
    return np.sqrt(sums[0] / sums[1]), np.sqrt(sums[2] / sums[1])


def test_robust_comes_within_1_1_of_the_solution_without_the_mismatches():
    ratio, ls = _robust_ratios()
    assert np.all(ratio < 1.1), ratio
    assert np.all(ls > 2.0), ls  # least squares of all is pulled far away: the test can fail


def test_the_local_check_of_a_point_finds_the_mismatched_ray_and_nothing_in_a_clean_block():
    """``roorient.bundle.local`` with the true photos: nothing over the critical value in
    a clean block (alpha0 = 0.001 over its 138 checked image points), a 20 sigma
    mismatch on a point seen four times is that ray alone."""
    from roorient.bundle.local import checked, local_check

    sb = simulate_block(2, 4, spacing=250.0, noise=SIG, seed=5)
    b = build_block(sb.obs, sb.c, sb.control, sigma_image=SIG)
    idx = {p: i for i, p in enumerate(sb.points)}
    truth = sb.xyz[[idx[p] for p in b.points]]
    assert not local_check(b, sb.angles, sb.centres, truth, 1.0, 3.29).any()
    mine = checked(b)[b.point]
    assert mine.sum() > 100 and not checked(b)[b.n_rays < 3].any()
    for row in np.flatnonzero(mine & (b.n_rays[b.point] >= 4))[:3]:
        xy = b.xy.copy()
        xy[row] += [12 * SIG, 16 * SIG]
        out = local_check(replace(b, xy=xy), sb.angles, sb.centres, truth, 1.0, 3.29)
        assert np.flatnonzero(out).tolist() == [row]


def _clean_block():
    """A clean 4 x 10 design block (5 µm noise, seed 1), its true photos and points."""
    from roorient.design.block import BlockPlan

    plan = BlockPlan(4, 10)
    sim = plan.simulate(noise=plan.sigma_image, seed=1)
    b = plan.build(sim)
    rows = [sim.photos.index(p) for p in b.photos]
    kw = {p: i for i, p in enumerate(sim.points)}
    return b, sim.angles[rows], sim.centres[rows], sim.xyz[[kw[p] for p in b.points]]


def test_robust_scale_of_a_clean_block_is_sigma(monkeypatch):
    """Without --sigma0 the robust scale is 1.4826 median |w| of the least-squares
    solution over the coordinates with a residual (r > 0), held through IRLS: about 1 on
    a clean block of sigma = sigma_image.  It was 0.76 (the x of points seen twice,
    r = 0, counted as zeros, and the scale re-estimated from the reweighted solutions)."""
    import roorient.bundle.robust as rb

    seen = []
    orig = rb.local_check

    def spy(b, angles, centres, xyz, scale, critical):
        seen.append(scale)
        return orig(b, angles, centres, xyz, scale, critical)

    monkeypatch.setattr(rb, "local_check", spy)
    b, angles, centres, truth = _clean_block()
    with np.errstate(divide="ignore", invalid="ignore"):
        rb.robust_bundle(b, angles, centres, truth, "danish")
    # 656 coordinates: the median's standard error is about 5 %
    assert seen and abs(seen[0] - 1.0) < 0.15, seen


@pytest.mark.xfail(strict=True, reason="issue 23: --robust danish rejects 7 of 336 good "
                   "image points of a clean 4 x 10 block (roorient.bundle.local's check)")
def test_robust_rejects_next_to_nothing_in_a_clean_block():
    from roorient.bundle.robust import robust_bundle

    b, angles, centres, truth = _clean_block()
    with np.errstate(divide="ignore", invalid="ignore"):
        sol = robust_bundle(b, angles, centres, truth, "danish")
    assert len(sol.rejected) <= 2, len(sol.rejected)  # alpha0 = 0.001 over 672 tests


def test_check_points_of_a_free_network_are_not_compared(tmp_path, capsys):
    # every role check: no control, a free network in the approximations' frame, so a
    # comparison with the check points' ground coordinates would mix two frames
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent / "samples" / "bundle"
    text = (root / "control.csv").read_text(encoding="utf-8").splitlines()
    rows = [text[0]] + [",".join(line.split(",")[:-1] + ["check"]) for line in text[1:]
                        if line.strip()]
    c = tmp_path / "allcheck.csv"
    c.write_text("\n".join(rows) + "\n", encoding="utf-8")
    code, out, err = run(["bundle", str(root / "obs.csv"), "--control", str(c),
                          "--sigma-image", "0.005", "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["datum"]["kind"] == "free network" and "check" not in rec
    assert "check points are not compared" in err


def test_no_focal_length_names_the_file(tmp_path, capsys):
    f = tmp_path / "nf.csv"
    f.write_text("photo,point,x,y\n1,a,0,0\n", encoding="utf-8")
    code, out, err = run(["bundle", str(f)], capsys)
    assert code == 2 and out == ""
    assert _one_error_line(err).endswith(f"{f}: no principal distance; expected --focal C, "
                                         "--camera or a '# focal: C' line in it")
