"""``roorient plot`` of orient, interior, absolute and bundle records (issue 24): what each
picture draws (points, vectors, labels), checked against the inputs and the records; the
data side (roorient.plot.records) without matplotlib, the pictures when it is installed."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from conftest import SAMPLES, run

from roorient.errors import InputError
from roorient.plot.records import absolute_view, bundle_view, interior_views, orient_view

PAIR = str(SAMPLES / "orient_pair.csv")
RAW = ["--camera", str(SAMPLES / "raw" / "camera.yaml")]


def _json(capsys, args):
    code, out, err = run([*args, "--format", "json"], capsys)
    assert code == 0, err
    return json.loads(out)


def _pair_rows():
    with open(PAIR, encoding="utf-8") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    return {r["point"]: {k: float(v) for k, v in r.items() if k != "point"} for r in rows}


@pytest.mark.parametrize("criterion", ["parallax", "collinearity"])
def test_orient_view_puts_the_points_where_they_were_measured(capsys, criterion):
    rec = _json(capsys, ["orient", PAIR, "--criterion", criterion])
    view = orient_view(rec)
    left, right = view.panels
    meas = _pair_rows()
    ids = left.points[0].ids
    assert len(ids) == 15 and ids == right.points[0].ids
    for name, panel, (kx, ky) in (("left", left, ("x1", "y1")), ("right", right, ("x2", "y2"))):
        ps = panel.points[0]
        x = np.array([meas[i][kx] for i in ids])
        y = np.array([meas[i][ky] for i in ids])
        # the adjusted image points: the measured ones within a few image sigmas (5 µm)
        assert np.max(np.hypot(ps.x - x, ps.y - y)) < 0.03, name
    pts = {p["point"]: p for p in rec["points"]}
    (vr,) = right.vectors
    assert vr.unit == "µm" and vr.plot_unit == "mm"
    if criterion == "collinearity":
        (vl,) = left.vectors
        assert np.allclose(vl.u, [pts[i]["vx1"] * 1e3 for i in ids], rtol=1e-12)
        assert np.allclose(vr.v, [pts[i]["vy2"] * 1e3 for i in ids], rtol=1e-12)
    else:
        assert left.vectors == ()
        assert np.all(vr.u == 0)
        want = [pts[i]["py"] * rec["focal"] / -pts[i]["Z"] * 1e3 for i in ids]
        assert np.allclose(vr.v, want, rtol=1e-12)
    assert np.allclose(left.points[0].values, [pts[i]["sZ"] for i in ids])
    assert "criterion" in view.subtitle and "orient_pair" in view.title


def test_interior_views_one_per_photo_on_the_fiducials(capsys):
    rec = _json(capsys, ["interior", str(SAMPLES / "raw" / "marks.csv"), *RAW])
    views = interior_views(rec)
    assert [v.name for v in views] == ["L", "R"]
    panel = views[0].panels[0]
    fid = panel.points[0]
    assert fid.ids == tuple(str(k) for k in range(1, 9))
    # the calibrated fiducials of samples/raw/camera.yaml
    assert (fid.x[0], fid.y[0]) == (-110.0, 0.0) and (fid.x[5], fid.y[5]) == (106.0, 106.0)
    assert panel.frame == (-110.0, 110.0, -110.0, 110.0)
    res = rec["photos"][0]["residuals"]
    assert np.allclose(panel.vectors[0].u, [r["vx"] * 1e3 for r in res], rtol=1e-12)
    assert np.allclose(panel.vectors[0].v, [r["vy"] * 1e3 for r in res], rtol=1e-12)


def _absolute(capsys, tmp_path):
    model = tmp_path / "m.json"
    code, _, err = run(["orient", PAIR, "--format", "json", "-o", str(model)], capsys)
    assert code == 0, err
    return _json(capsys, ["absolute", str(model), "--control",
                          str(SAMPLES / "strips" / "orient_pair-control.csv")])


def test_absolute_view_draws_control_and_check_residuals(capsys, tmp_path):
    rec = _absolute(capsys, tmp_path)
    view = absolute_view(rec)
    plan, height = view.panels
    sets = {s.gid: s for s in plan.points}
    ctl = [c for c in rec["control"]]
    assert sets["points:control"].ids == tuple(c["point"] for c in ctl)
    assert sets["points:check"].ids == ("P06",)
    assert sets["outliers"].ids == ("P03",)  # the 10 m height blunder of the sample
    vec = {v.gid: v for v in plan.vectors}
    assert np.allclose(vec["vectors:control"].u, [c["vx"] for c in ctl])
    assert np.allclose(vec["vectors:check"].v, [rec["check"][0]["ey"]])
    bars = {b.gid: b for b in height.bars}
    assert np.allclose(bars["bars:control"].values, [c["vz"] for c in ctl])
    where = {p["point"]: p for p in rec["points"]}
    assert np.allclose(sets["points:control"].x, [where[c["point"]]["X"] for c in ctl])


def test_bundle_view_draws_centres_control_and_check(capsys):
    rec = _json(capsys, ["bundle", str(SAMPLES / "bundle" / "obs.csv"), "--control",
                         str(SAMPLES / "bundle" / "control.csv"), "--sigma-image", "0.005",
                         "--sigma0", "1"])
    view = bundle_view(rec)
    (panel,) = view.panels
    sets = {s.gid: s for s in panel.points}
    assert sets["centres"].ids == tuple(p["photo"] for p in rec["photos"])
    with open(SAMPLES / "bundle" / "control.csv", encoding="utf-8") as fh:
        roles = {r["point"]: r["role"] for r in csv.DictReader(fh)}
    assert set(sets["points:control"].ids) == {p for p, r in roles.items() if r == "control"}
    assert set(sets["points:check"].ids) == {p for p, r in roles.items() if r == "check"}
    vec = {v.gid: v for v in panel.vectors}
    v_x = {c["point"]: c["v"] for c in rec["control"] if c["coordinate"] == "X"}
    ids = vec["vectors:control"].ids
    assert np.allclose(vec["vectors:control"].u, [v_x[i] for i in ids])
    d = {c["point"]: c for c in rec["check"]["points"]}
    assert np.allclose(vec["vectors:check"].v, [d[i]["dY"] for i in vec["vectors:check"].ids])
    tie = sets["points:tie"]
    assert len(tie.ids) + len(roles) == len(rec["points"])
    m0 = float(view.subtitle.split("m0 = ")[1].split(";")[0])
    assert m0 == pytest.approx(rec["statistics"]["m0"], rel=1e-3)  # printed to 4 digits
    no_m0 = bundle_view({**rec, "statistics": {**rec["statistics"], "m0": None}})
    assert "m0 = —;" in no_m0.subtitle


def test_a_failed_record_is_one_line():
    with pytest.raises(InputError) as exc:
        orient_view({"schema": "roorient/orient/1", "status": "failed", "error": "x"},
                    source="o.json")
    assert "nothing to draw" in str(exc.value) and "o.json" in str(exc.value)


# ---------------------------------------------------------------- the pictures


def _svg(capsys, tmp_path, rec, *extra):
    src = tmp_path / "rec.json"
    src.write_text(json.dumps(rec))
    out = tmp_path / "pic.svg"
    code, _, err = run(["plot", str(src), *extra, "-o", str(out)], capsys)
    assert code == 0, err
    return out.read_text()


def test_cli_draws_an_orient_record(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    svg = _svg(capsys, tmp_path, _json(capsys, ["orient", PAIR, "--criterion",
                                                "collinearity"]))
    for gid in ("points:left", "points:right", "vectors:left", "vectors:right",
                "key:vectors:right", "principal-point", "label:P01", "label:P15"):
        assert f'id="{gid}' in svg, gid


def test_cli_draws_interior_absolute_and_bundle_records(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    rec = _json(capsys, ["interior", str(SAMPLES / "raw" / "marks.csv"), *RAW])
    svg = _svg(capsys, tmp_path, rec, "--model", "R")
    for gid in ("fiducials", "vectors", "format", "label:8"):
        assert f'id="{gid}' in svg, gid
    svg = _svg(capsys, tmp_path, _absolute(capsys, tmp_path))
    for gid in ("points:control", "points:check", "vectors:control", "vectors:check",
                "bars:control", "bars:check", "outliers", "label:P03"):
        assert f'id="{gid}' in svg, gid
    svg = _svg(capsys, tmp_path, _json(capsys, [
        "bundle", str(SAMPLES / "bundle" / "obs.csv"), "--control",
        str(SAMPLES / "bundle" / "control.csv"), "--sigma-image", "0.005"]))
    for gid in ("centres", "points:tie", "points:control", "vectors:check", "label:P0137"):
        assert f'id="{gid}' in svg, gid


def test_labels_do_not_overlap(capsys):
    pytest.importorskip("matplotlib")
    from roorient.plot.vectors import record_figure

    rec = _json(capsys, ["bundle", str(SAMPLES / "bundle" / "obs.csv"), "--control",
                         str(SAMPLES / "bundle" / "control.csv"), "--sigma-image", "0.005"])
    fig = record_figure(bundle_view(rec))
    renderer = fig.canvas.get_renderer()
    fig.draw_without_rendering()
    boxes = [t.get_window_extent(renderer) for ax in fig.axes for t in ax.texts
             if str(t.get_gid()).startswith("label:")]
    assert len(boxes) > 20  # the photos, control and check points are labelled
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)
    titles = [ax.get_title() for ax in fig.axes]
    assert "plan of the block" in titles
    ax = fig.axes[0]
    assert "[m]" in ax.get_xlabel() and "[m]" in ax.get_ylabel()
    assert ax.get_legend() is not None


def test_orient_view_does_not_depend_on_the_angle_unit(capsys):
    rad = orient_view(_json(capsys, ["orient", PAIR]))
    deg = orient_view(_json(capsys, ["orient", PAIR, "--angle-unit", "gon"]))
    for a, b in zip(rad.panels, deg.panels):
        assert np.allclose(a.points[0].x, b.points[0].x, rtol=1e-9)
        assert np.allclose(a.points[0].y, b.points[0].y, rtol=1e-9)


def test_a_failed_photo_of_an_interior_record_is_skipped_with_exit_1(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    rec = _json(capsys, ["interior", str(SAMPLES / "raw" / "marks.csv"), *RAW])
    rec["photos"][1] = {"schema": "roorient/interior/1", "photo": "R", "status": "failed",
                        "error": "too few marks"}
    src = tmp_path / "i.json"
    src.write_text(json.dumps(rec))
    code, out, err = run(["plot", str(src), "--per-model", str(tmp_path / "pics")], capsys)
    assert code == 1 and "photo 'R' failed in interior: too few marks" in err
    assert out.split() == [str(tmp_path / "pics" / "L.png")]
