"""design --block and simulate --block (issue 26): the prediction is the bundle's own
and true (Monte Carlo through the library), behaves as the theory says, and the CLI
writes what it documents."""

from __future__ import annotations

import csv
import json

import jsonschema
import numpy as np
import pytest

from roorient.cli.design_block import record_schema
from roorient.design.block import BlockPlan, monte_carlo, predict, sweep, widest

ISU = 0.05  # one image-scale unit of the default plan: 10000 * 5 um, m


@pytest.fixture
def run(capsys):  # noqa: ANN001, ANN201
    from conftest import run as run_cli

    return lambda *args: run_cli(list(args), capsys)


@pytest.mark.parametrize("plan", [
    BlockPlan(4, 10, control="perimeter:4"),
    BlockPlan(4, 10, control="perimeter:6,height-chains:3", relief=40.0),
    BlockPlan(4, 10, control="corners", sigma_centres=0.1),
], ids=["perimeter4", "height-chains", "gnss"])
def test_prediction_is_true_monte_carlo(plan: BlockPlan) -> None:
    """30 runs of simulate | bundle: spread / predicted within 3 MC standard errors of 1
    (benchmarks/design_block_montecarlo.py runs 100, docs/design.md quotes them)."""
    ratio, se = monte_carlo(plan, 30, seed0=100)
    assert np.all(np.abs(ratio - 1.0) < 3 * se + 0.02), (ratio, se)
    assert np.all(se < 0.1)  # the test can fail: a 20 % wrong std would show


def test_same_block_design_and_simulate(tmp_path, run) -> None:  # noqa: ANN001
    code, out, err = run("design", "--block", "3x6", "--format", "json")
    assert code == 0, err
    rec = json.loads(out)
    jsonschema.validate(rec, record_schema())
    code, _, err = run("simulate", "--block", "3x6", "--out-dir", str(tmp_path), "--seed", "4")
    assert code == 0, err
    with open(tmp_path / "truth-points.csv") as f:
        truth = {r["point"]: r for r in csv.DictReader(f)}
    with open(tmp_path / "truth-photos.csv") as f:
        photos = [r["photo"] for r in csv.DictReader(f)]
    assert [p["photo"] for p in rec["photos"]] == photos
    assert {p["point"] for p in rec["points"]} == set(truth)
    for p in rec["points"]:
        assert float(truth[p["point"]]["X"]) == pytest.approx(p["X"], abs=1e-5)
        assert float(truth[p["point"]]["Y"]) == pytest.approx(p["Y"], abs=1e-5)
    with open(tmp_path / "control.csv") as f:
        ctrl = list(csv.DictReader(f))
    assert {r["point"] for r in ctrl} == {p["point"] for p in rec["points"]
                                          if p["role"] != "tie"}
    # the files feed roorient bundle (the truth as approximations)
    code, out, err = run("bundle", str(tmp_path / "observations.csv"), "--control",
                         str(tmp_path / "control.csv"), "--approx",
                         str(tmp_path / "truth-photos.csv"), "--format", "json")
    assert code == 0, err
    bun = json.loads(out)
    assert len(bun["points"]) == len(rec["points"])
    st = bun["statistics"]
    assert st["m0"] == pytest.approx(1.0, abs=4 / np.sqrt(2 * st["dof"]))  # the sigma column
    # and without --approx: the strips share one row of points (no pair across them), so
    # the automatic approximations place each strip by its own control; same solution
    code, out, err = run("bundle", str(tmp_path / "observations.csv"), "--control",
                         str(tmp_path / "control.csv"), "--format", "json")
    assert code == 0, err
    auto = json.loads(out)
    assert auto["approximations"]["source"] == "automatic"
    assert len(auto["approximations"]["tree"]) < len(photos) - 1  # groups, not one tree
    for p, q in zip(auto["points"], bun["points"]):
        assert p["point"] == q["point"]
        for a in "XYZ":
            assert p[a] == pytest.approx(q[a], abs=1e-6)


def test_gnss_centres_file(tmp_path, run) -> None:  # noqa: ANN001
    code, _, err = run("simulate", "--block", "2x5", "--sigma-centres", "0.05", "--out-dir",
                       str(tmp_path))
    assert code == 0, err
    with open(tmp_path / "centres.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 10 and rows[0]["sx"] == "0.05"


def _interior_xy(p) -> float:  # noqa: ANN001
    xyz, b, a = p.sol.xyz, p.sim.base, p.sim.gap
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    m = ((xyz[:, 0] > lo[0] + 2 * b) & (xyz[:, 0] < hi[0] - 2 * b)
         & (xyz[:, 1] > lo[1] + a) & (xyz[:, 1] < hi[1] - a))
    return float(np.sqrt(np.mean(p.point_std[m, :2] ** 2)))


def test_planimetry_inside_dense_perimeter_does_not_depend_on_size() -> None:
    """docs/design.md: 0.79 and 0.84 image-scale units for 4 x 10 and 8 x 20."""
    small = _interior_xy(predict(BlockPlan(4, 10, control="perimeter:2")))
    large = _interior_xy(predict(BlockPlan(8, 20, control="perimeter:2")))
    assert 0.7 * ISU < small < 1.0 * ISU
    assert large / small == pytest.approx(1.0, abs=0.1)


def test_heights_degrade_with_spacing_and_are_recovered() -> None:
    plan = BlockPlan(4, 10)
    rows = sweep(plan, [2, 4, 6, 8])
    rms_z = [float(np.sqrt(np.mean(r.prediction.point_std[:, 2] ** 2))) for r in rows]
    assert all(b > a for a, b in zip(rms_z, rms_z[1:])), rms_z
    assert rms_z[-1] > 1.5 * rms_z[0]
    gnss = predict(BlockPlan(4, 10, control="perimeter:8", sigma_centres=0.1))
    assert np.sqrt(np.mean(gnss.point_std[:, 2] ** 2)) < rms_z[0]
    # corners only: the strips, hinged at their one row of side-overlap points over flat
    # terrain, are not held; two cross strips hold them
    corners = predict(BlockPlan(4, 10, control="corners"))
    crossed = predict(BlockPlan(4, 10, control="corners", cross_strips=True))
    assert corners.point_std[:, 2].max() > 1e3 * ISU
    assert crossed.point_std[:, 2].max() < 20 * ISU
    max_z = [float(r.prediction.point_std[:, 2].max()) for r in rows]
    assert widest(rows, (max_z[1] + max_z[2]) / 2, None).spacing == 4
    assert widest(rows, 0.01, None) is None


def test_sweep_cli_and_target(run) -> None:  # noqa: ANN001
    code, out, err = run("design", "--block", "3x8", "--sweep", "perimeter:2,4,8",
                         "--target-z", "1", "--format", "json")
    assert code == 0, err
    rec = json.loads(out)
    jsonschema.validate(rec, record_schema())
    assert [r["spacing"] for r in rec["sweep"]] == [2, 4, 8]
    assert rec["target"]["spacing"] == 8
    code, out, err = run("design", "--block", "3x8", "--sweep", "perimeter:2,4",
                         "--target-z", "0.001", "--format", "json")
    assert code == 1 and json.loads(out)["target"]["spacing"] is None


def test_control_patterns_and_file(tmp_path, run) -> None:  # noqa: ANN001
    p = BlockPlan(4, 10, control="perimeter:4,height-chains:3").simulate()
    roles = dict(zip(p.control.points, p.control.roles))
    assert "vertical" in roles.values() and roles["P01001"] == "control"
    f = tmp_path / "ctrl.csv"
    f.write_text("point,X,Y,Z,sx,sy,sz,role\nP01001,0,0,0,0.02,0.02,0.02,control\n"
                 "P01010,0,0,0,0.02,0.02,0.02,control\nP05001,0,0,0,0.02,0.02,0.02,control\n"
                 "P05010,0,0,0,0.02,0.02,0.02,control\nP03005,0,0,0,0.005,0.005,0.005,vertical\n")
    code, out, err = run("design", "--block", "2x10", "--control", str(f), "--format", "json")
    assert code == 0, err
    rec = json.loads(out)
    pts = {q["point"]: q for q in rec["points"]}
    assert pts["P03005"]["role"] == "vertical" and pts["P01001"]["sX"] < 0.02
    assert pts["P03005"]["sZ"] <= 0.005 * (1 + 1e-9) < pts["P03005"]["sX"]


@pytest.mark.parametrize("args", [
    ("--block", "0x4"), ("--block", "3x8", "--sweep", "corners:2"),
    ("--block", "3x8", "--control", "ring:3"), ("--block", "3x8", "--photo-scale", "5000",
                                                 "--height", "800"),
    ("--block", "3x8", "--target-z", "1"), ("--sweep", "perimeter:2"),
    ("--block", "3x5", "--overlap", "0.5"), ("--block", "3x5", "--sidelap", "0.05"),
])
def test_bad_options_exit_2(args: tuple[str, ...], run) -> None:  # noqa: ANN001
    code, _, err = run("design", *args)
    assert code == 2, err
    assert "Traceback" not in err


def test_plot_of_a_design_block_record(tmp_path, run) -> None:  # noqa: ANN001
    pytest.importorskip("matplotlib")
    from roorient.plot.block_map import block_figure

    code, out, err = run("design", "--block", "3x6", "--control",
                         "perimeter:2,height-chains:2", "--format", "json")
    assert code == 0, err
    rec = json.loads(out)
    fig = block_figure(rec)
    drawn = {a.get_gid(): a for ax in fig.axes for a in (*ax.collections, *ax.lines,
                                                          *ax.texts)}
    pts = [p for p in rec["points"] if p["role"] == "tie"]
    sz = drawn["block:points:sZ"]
    assert np.allclose(sz.get_offsets(), [[p["X"], p["Y"]] for p in pts])
    assert np.allclose(sz.get_array(), [p["sZ"] * 100 for p in pts])  # cm
    sxy = drawn["block:points:sXY"].get_array()
    assert np.allclose(sxy, [np.hypot(p["sX"], p["sY"]) / np.sqrt(2) * 100 for p in pts])
    assert len(drawn["block:photos"].get_xdata()) == len(rec["photos"])
    n_full = sum(p["role"] == "control" for p in rec["points"])
    assert len(drawn["block:control"].get_xdata()) == n_full
    assert len(drawn["block:height"].get_xdata()) == sum(p["role"] == "vertical"
                                                         for p in rec["points"])
    worst = max(pts, key=lambda p: p["sZ"])
    assert drawn["block:worst:sZ"].get_text().startswith(worst["point"] + ":")
    src = tmp_path / "rec.json"
    src.write_text(out)
    code, _, err = run("plot", str(src), "-o", str(tmp_path / "map.svg"))
    assert code == 0, err
    svg = (tmp_path / "map.svg").read_text()
    for gid in ("block:points:sZ", "block:points:sXY", "block:photos", "block:control"):
        assert f'id="{gid}' in svg


def test_a_block_that_is_not_held_exits_1(run) -> None:  # noqa: ANN001
    code, out, err = run("design", "--block", "4x10", "--control", "corners", "--format",
                         "json")
    assert code == 1 and "not held" in err
    rec = json.loads(out)
    assert rec["summary"]["held"] is False
    code, out, err = run("design", "--block", "2x4", "--control", "none", "--format", "json")
    assert code == 1 and "not held" in err  # free, flat: the two strips hinged (Q < 0)
    code, out, _ = run("design", "--block", "4x10", "--control", "corners", "--cross-strips",
                       "--format", "json")
    assert code == 0 and json.loads(out)["summary"]["held"] is True


def test_the_table_fits_80_columns(run) -> None:  # noqa: ANN001
    code, out, err = run("design", "--block", "10x12", "--control",
                         "perimeter:4,height-chains:4", "--sigma-centres", "0.1",
                         "--cross-strips", "--format", "table")
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) > 10 and max(len(x) for x in lines) <= 80
    assert "GNSS centres (sigma 0.1 m), 2 cross strips" in " ".join(out.split())


def test_simulate_into_an_unwritable_folder_is_one_line(tmp_path, run) -> None:  # noqa: ANN001
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = run("simulate", "--block", "2x4", "--out-dir", str(blocker / "sub"))
    assert code == 2 and "cannot write the block's files" in err and "internal" not in err


def test_extreme_names_the_first_of_values_equal_but_for_rounding():
    from roorient.design.block_reliability import extreme

    # the later value is larger only in its last bits: a processor-dependent argmax
    assert extreme(np.array([1.0, 3.0, 3.0 * (1 + 1e-13), 2.0])) == 1
    assert extreme(np.array([1.0, 3.0, 3.0 * (1 + 1e-6), 2.0])) == 2
    assert extreme(np.array([0.5, 1e-17, 0.0, 0.2]), largest=False, atol=1e-12) == 1
    assert extreme(np.array([1.0, np.inf, 2.0, np.inf])) == 1


def test_a_strip_its_control_cannot_place_is_named_in_one_line(tmp_path, run) -> None:  # noqa: ANN001
    # corners only: the middle strip shares one row of points with each neighbour and
    # sees no control, so the automatic approximations cannot place it
    code, _, err = run("simulate", "--block", "3x6", "--control", "corners", "--out-dir",
                       str(tmp_path), "--seed", "2")
    assert code == 0, err
    code, out, err = run("bundle", str(tmp_path / "observations.csv"), "--control",
                         str(tmp_path / "control.csv"), "--format", "json")
    assert code == 1 and out == "" and "Traceback" not in err
    lines = [x for x in err.splitlines() if x.startswith("roorient: error:")]
    assert len(lines) == 1, err
    assert "no approximations for photo(s) 203, 202, 204, 201, 205, 206" in lines[0]
    assert "give --approx" in lines[0]


def test_exit_1_leaves_o_unchanged(tmp_path, run) -> None:  # noqa: ANN001
    # docs/output.md's one rule: a block not held writes nothing; a sweep whose target
    # no spacing meets goes whole to FILE.partial
    out = tmp_path / "k.json"
    out.write_text("OLD", encoding="utf-8")
    code, _, err = run("design", "--block", "4x10", "--control", "corners", "-o", str(out))
    assert code == 1 and "left unchanged" in err
    assert out.read_text(encoding="utf-8") == "OLD"
    assert not (tmp_path / "k.json.partial").exists()
    code, _, err = run("design", "--block", "3x6", "--sweep", "perimeter:2,4", "--target-z",
                       "0.01", "--format", "json", "-o", str(out))
    assert code == 1 and "k.json.partial" in err
    assert out.read_text(encoding="utf-8") == "OLD"
    doc = json.loads((tmp_path / "k.json.partial").read_text(encoding="utf-8"))
    assert doc["target"]["spacing"] is None and len(doc["sweep"]) == 2
