"""Strips: successive model connection recovers a noise-free strip exactly, the propagated
std match a (small) Monte Carlo and grow as the theory of successive connection says,
failures stop the strip with the part before it, and the CLI writes a valid record.
The full Monte Carlo (100+ runs) is benchmarks/strip_montecarlo.py."""

from __future__ import annotations

import json
from dataclasses import replace

import jsonschema
import numpy as np
import pytest
from conftest import run

from roorient.io.images import ImagePair
from roorient.io.observations import read_observations
from roorient.relative.iterate import orient_pair
from roorient.rotation import angles_from_matrix
from roorient.strip.orient import orient_strip, pair_of
from roorient.strip.propagate import outputs
from roorient.strip.result import record_schema
from roorient.strip.sensitivity import model_jacobian
from roorient.strip.simulate import simulate_strip

BX = 92.0
FOCAL = 152.0


def test_noise_free_strip_is_recovered_exactly():
    obs, truth = simulate_strip(7, seed=3)
    res = orient_strip(obs, focal=FOCAL, bx=BX, std=False)
    assert res.stopped is None and len(res.models) == 6
    assert all(len(t) >= 2 for t in res.chained.transfer[1:])
    cen, rot, pts = truth.in_strip_system(BX)
    assert np.abs(res.chained.centres - cen).max() < 1e-8 * BX * 7
    for a, b in zip(res.chained.rotations, rot):
        assert np.abs(np.subtract(angles_from_matrix(a), angles_from_matrix(b))).max() < 1e-10
    idx = {p: i for i, p in enumerate(truth.points)}
    assert np.abs(res.chained.xyz - pts[[idx[p] for p in res.chained.points]]).max() < 1e-7


def test_model_block_matches_orient_own_covariance():
    """Step 1 of the propagation reproduces orient's std of the relative orientation."""
    obs, _ = simulate_strip(3, seed=4, noise=0.005)
    pair = pair_of(obs, "1", "2", FOCAL)
    r = orient_pair(pair, bx=BX, sigma0=1.0)
    o = np.column_stack([pair.x1, pair.y1, pair.x2, pair.y2])
    d = model_jacobian(o, FOCAL, BX, r.totals, np.asarray(pair.sigma))
    s = np.sqrt(np.diag((d[:5] * pair.sigma.repeat(4)) @ (d[:5] * pair.sigma.repeat(4)).T))
    assert r.std is not None
    assert np.allclose(s, r.std, rtol=1e-3)


def test_small_monte_carlo_of_the_last_photo():
    """30 runs: the spread of the last photo's X, Y, Z, omega, phi, kappa against the
    predicted std within 40 % (3 standard errors of a std from 30 runs; the 15 % test
    with 100+ runs is benchmarks/strip_montecarlo.py)."""
    obs0, _ = simulate_strip(6, seed=1)
    noise = 0.005
    rng = np.random.default_rng(20261215)
    first = replace(obs0, sigma=np.full(len(obs0.x), noise))
    pred = orient_strip(first, focal=FOCAL, bx=BX, sigma0=1.0)
    k = len(pred.models)
    last = slice(k + 6 * k, k + 6 * k + 6)
    sd = pred.std[last]
    runs = []
    for _ in range(30):
        o = replace(first, x=obs0.x + rng.normal(0, noise, len(obs0.x)),
                    y=obs0.y + rng.normal(0, noise, len(obs0.x)))
        r = orient_strip(o, focal=FOCAL, bx=BX, sigma0=1.0, std=False)
        runs.append(outputs(r.geometry, r.q)[last])
    ratio = np.std(np.array(runs), axis=0, ddof=1) / sd
    assert np.all(np.abs(ratio - 1) < 0.40), ratio


def test_std_grow_as_successive_connection_predicts():
    """Random-walk growth: the angles' std like sqrt(k), the height like k^1.5 (an angle
    error carried along the strip tilts every later base), the scale like sqrt(k)."""
    obs, _ = simulate_strip(9, seed=2, noise=0.005)
    res = orient_strip(obs, focal=FOCAL, bx=BX, sigma0=1.0)
    k = len(res.models)
    sd = res.std
    photo = np.array([sd[k + 6 * j:k + 6 * j + 6] for j in range(2, k + 1)])
    steps = np.arange(2, k + 1, dtype=float)  # photo j is j - 1 models from the first
    omega_slope = np.polyfit(np.log(steps), np.log(photo[:, 3]), 1)[0]
    z_slope = np.polyfit(np.log(steps), np.log(photo[:, 2]), 1)[0]
    assert 0.3 < omega_slope < 0.7, omega_slope
    assert 1.2 < z_slope < 1.8, z_slope
    assert np.all(np.diff(photo[:, 2]) > 0) and np.all(np.diff(photo[:, 0]) > 0)


def test_a_failed_model_stops_the_strip_and_keeps_the_part_before(tmp_path):
    obs, _ = simulate_strip(5, seed=1)
    res = orient_strip(obs, ("1", "2", "3", "5"), focal=FOCAL, bx=BX, std=False)
    assert res.stopped is not None and "3-5" in res.stopped
    assert res.photos == ("1", "2", "3") and len(res.models) == 2


def test_a_transfer_with_fewer_than_two_points_stops():
    obs, _ = simulate_strip(4, seed=1)
    # drop from photo 3 every point also seen on photo 1 but one
    seen1 = {p for ph, p in zip(obs.photos, obs.points) if ph == "1"}
    on2 = [p for ph, p in zip(obs.photos, obs.points) if ph == "2" and p in seen1]
    keep = [i for i, (ph, p) in enumerate(zip(obs.photos, obs.points))
            if not (ph == "3" and p in seen1 and p != on2[0])]
    o = replace(obs, photos=tuple(obs.photos[i] for i in keep),
                points=tuple(obs.points[i] for i in keep), x=obs.x[keep], y=obs.y[keep],
                lines=tuple(obs.lines[i] for i in keep))
    res = orient_strip(o, focal=FOCAL, std=False)
    assert res.stopped is not None and "expected at least 2 points" in res.stopped
    assert len(res.models) == 1


def _write(path, obs, sigma=True, bx=None):
    lines = ["# focal: 152.0", "# unit: mm", *([f"# bx: {bx}"] if bx else []),
             "photo,point,x,y" + (",sigma" if sigma else "")]
    for ph, pt, x, y in zip(obs.photos, obs.points, obs.x, obs.y):
        lines.append(f"{ph},{pt},{float(x)!r},{float(y)!r}" + (",0.005" if sigma else ""))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_cli_record_is_valid(tmp_path, capsys):
    obs, truth = simulate_strip(6, seed=1, noise=0.005)
    f = _write(tmp_path / "obs.csv", obs, bx=BX)
    code, out, err = run(["strip", str(f), "--format", "json",
                          "--angle-unit", "deg"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    jsonschema.validate(rec, record_schema())
    assert [p["photo"] for p in rec["photos"]] == ["1", "2", "3", "4", "5", "6"]
    assert rec["photos"][0]["X"] == 0 and rec["photos"][-1]["sX"] > rec["photos"][2]["sX"]
    assert rec["models"][0]["scale"] == {"value": 1.0, "std": 0.0}
    assert all(len(m["transfer_points"]) >= 2 for m in rec["models"][1:])
    assert read_observations(str(f)).observations().photo_order() == ("1", "2", "3", "4", "5", "6")


def test_cli_stops_with_exit_1_and_reports_the_part_before(tmp_path, capsys):
    obs, _ = simulate_strip(5, seed=1)
    f = _write(tmp_path / "obs.csv", obs, sigma=False)
    code, out, err = run(["strip", str(f), "--photos", "1,2,3,5", "--format", "json"], capsys)
    assert code == 1 and "the strip stopped: model 3-5" in err
    rec = json.loads(out)
    assert rec["status"] == "partial" and len(rec["models"]) == 2


def test_observation_reader_errors(tmp_path):
    from roorient.errors import InputError

    f = tmp_path / "o.csv"
    f.write_text("photo,point,x,y\n1,A,1,2\n1,A,3,4\n")
    with pytest.raises(InputError) as exc:
        read_observations(str(f)).observations()
    # the one reader of long-form observations (roorient.io.observations), its wording
    assert str(exc.value).startswith(f"{f}:3: point 'A' appears twice in photo '1' "
                                     "(lines 2 and 3)")
    f.write_text("photo,point,x\n1,A,1\n")
    with pytest.raises(InputError, match="header has no column 'y'"):
        read_observations(str(f))


def test_pair_of_uses_only_common_points():
    obs, _ = simulate_strip(3, seed=1)
    p = pair_of(obs, "1", "3", FOCAL)
    on1 = {q for ph, q in zip(obs.photos, obs.points) if ph == "1"}
    on3 = {q for ph, q in zip(obs.photos, obs.points) if ph == "3"}
    assert set(p.points) == on1 & on3 and isinstance(p, ImagePair)


def test_strip_takes_focal_and_bx_flags_over_the_file(capsys):
    """--focal and --bx (declared once, shared with orient) override '# focal:'/'# bx:'."""
    import json

    from conftest import SAMPLES, run

    f = str(SAMPLES / "strips" / "strip6.csv")
    code, out, _ = run(["strip", f, "--format", "json"], capsys)
    assert code == 0
    plain = json.loads(out)
    code, out, _ = run(["strip", f, "--bx", "2.5", "--format", "json"], capsys)
    assert code == 0
    scaled = json.loads(out)
    x1 = [p["X"] for p in plain["photos"]][1]
    x2 = [p["X"] for p in scaled["photos"]][1]
    assert x2 == pytest.approx(2.5) and x1 != pytest.approx(2.5)
    code, _, err = run(["strip", f, "--focal", "-1"], capsys)
    assert code == 2 and "--focal" in err and err.count("\n") == 1


def test_strip_from_raw_scans_equals_the_strip_of_refined_coordinates(tmp_path, capsys):
    """strip --camera --marks runs the raw chain (interior orientation, refinement) and
    orients the same strip as `refine` followed by a strip of its refined coordinates."""
    import csv
    import io
    import json

    from conftest import SAMPLES, run

    raw = SAMPLES / "raw"
    chain = ["--camera", str(raw / "camera.yaml"), "--marks", str(raw / "marks.csv")]
    code, out, _ = run(["refine", str(raw / "obs.csv"), *chain, "--format", "csv"], capsys)
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    refined = tmp_path / "refined.csv"
    refined.write_text("photo,point,x,y\n" + "".join(
        f"{r['photo']},{r['point']},{r['x']},{r['y']}\n" for r in rows))
    code, out, _ = run(["strip", str(raw / "obs.csv"), *chain, "--format", "json"], capsys)
    assert code == 0
    direct = json.loads(out)
    code, out, _ = run(["strip", str(refined), "--focal", "152.1", "--format", "json"],
                       capsys)
    assert code == 0
    two_step = json.loads(out)
    for a, b in zip(direct["photos"], two_step["photos"]):
        for k in ("X", "Y", "Z", "omega", "phi", "kappa"):
            assert a[k] == pytest.approx(b[k], rel=1e-9, abs=1e-12)
    code, _, err = run(["strip", str(raw / "obs.csv"), "--marks", str(raw / "marks.csv")],
                       capsys)
    assert code == 2 and "--marks needs --camera" in err


def test_too_little_control_still_writes_the_strip(tmp_path, capsys):
    """Two control points (6 coordinates) cannot orient the strip: one line naming the
    control file, exit 1, and the strip record is still written (without 'absolute'),
    as a failed model leaves the part before it: to s.json.partial (docs/output.md)."""
    from conftest import SAMPLES, run

    lines = (SAMPLES / "strips" / "strip6-control.csv").read_text().splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.startswith("point"))
    control = tmp_path / "two.csv"
    control.write_text("\n".join(lines[head:head + 3]) + "\n")
    out = tmp_path / "s.json"
    code, _, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--control",
                        str(control), "--format", "json", "-o", str(out)], capsys)
    assert code == 1 and err.count("\n") == 2 and str(control) in err
    assert "expected at least 7" in err and not out.exists()
    rec = json.loads((tmp_path / "s.json.partial").read_text())
    assert len(rec["photos"]) == 6 and "absolute" not in rec


def test_a_pair_s_verdict_is_said_when_it_is_not_accepted(capsys):
    """Without --snoop a blunder flows into the chain: each pair whose verdict is not
    'accepted' says so on stderr (the clean sample stays silent)."""
    from conftest import SAMPLES, run

    code, _, err = run(["strip", str(SAMPLES / "strips" / "strip6-blunder.csv"), "--sigma0",
                        "1", "--format", "json"], capsys)
    assert code == 0
    said = [ln for ln in err.splitlines() if "blunder suspected at P008" in ln]
    assert [ln.split(":")[2].strip() for ln in said] == ["model 2-3", "model 3-4"]
    code, _, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--sigma0", "1",
                        "--format", "json"], capsys)
    assert code == 0 and "warning" not in err
