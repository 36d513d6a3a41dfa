"""Control that does not match or does not fit is said aloud (issue 22, item 5), and
hostile input to `absolute` ends in one line naming its file (issue 21: M1, M2, M3 and
the lower items)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run
from test_absolute import TRUE, model_points

from roorient.absolute.similarity import solve_similarity, transform

FOOT = 0.3048


def _write(tmp_path, m, o, roles=None, sig=0.02, header="point,X,Y,Z,sx,sy,sz,role",
           preamble="# unit: m\n", extra=()):
    pts = [f"C{i}" for i in range(len(m))]
    roles = roles or ["control"] * len(m)
    model = tmp_path / "model.csv"
    model.write_text("point,X,Y,Z\n" + "".join(f"{p},{a!r},{b!r},{c!r}\n"
                                               for p, (a, b, c) in zip(pts, m.tolist())))
    ctl = tmp_path / "control.csv"
    rows = [f"{p},{a!r},{b!r},{c!r},{sig},{sig},{sig},{r}"
            for p, (a, b, c), r in zip(pts, o.tolist(), roles)]
    ctl.write_text(preamble + header + "\n" + "\n".join([*rows, *extra]) + "\n")
    return model, ctl


def _data(n=9, noise=0.02, seed=11):
    pts, m = model_points(n, seed=5)
    rng = np.random.default_rng(seed)
    return m, transform(TRUE, m) + rng.normal(0, noise, m.shape)


def test_unmatched_control_is_named_in_one_warning_and_the_record(tmp_path, capsys):
    m, o = _data()
    extra = ("X1,1,2,3,0.02,0.02,0.02,control", "X2,4,5,6,0.02,0.02,0.02,check",
             "X3,7,8,9,0.02,0.02,0.02,control")
    model, ctl = _write(tmp_path, m, o, extra=extra)
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--format", "json"],
                         capsys)
    assert code == 0, err
    lines = [x for x in err.splitlines() if "not points of the model" in x]
    assert len(lines) == 1 and all(p in lines[0] for p in ("'X1'", "'X2'", "'X3'"))
    assert "3 of 12 control points" in lines[0] and str(ctl) in lines[0]
    rec = json.loads(out)
    assert rec["unmatched"] == ["X1", "X2", "X3"] and rec["warnings"] == [lines[0].split(
        "warning: ", 1)[1]]


def test_swapped_control_is_named_and_neu_reads_it(tmp_path, capsys):
    """X and Y swapped (a survey system, X north): m0 is far above what the sigmas
    allow, and the warning says that the swap fits; --control-axes NEU (or a
    '# axes: NEU' line) reads it, and the record names the axes."""
    m, o = _data()
    model, ctl = _write(tmp_path, m, o[:, [1, 0, 2]])
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--format", "json"],
                         capsys)
    assert code == 0
    rec = json.loads(out)
    assert rec["m0"] > 100 and "X and Y swapped" in err and "--control-axes NEU" in err
    assert any("X and Y swapped" in w for w in rec["warnings"])
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--control-axes",
                          "NEU", "--format", "json"], capsys)
    rec = json.loads(out)
    assert code == 0 and rec["m0"] < 2 and rec["control_axes"] == "NEU"
    assert rec["warnings"] == [] and "warning" not in err
    assert np.isclose(rec["scale"]["value"], TRUE[0], rtol=1e-3)
    model, ctl = _write(tmp_path, m, o[:, [1, 0, 2]], preamble="# unit: m\n# axes: NEU\n")
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--format", "json"],
                         capsys)
    rec = json.loads(out)
    assert rec["m0"] < 2 and rec["control_axes"] == "NEU"
    ok = json.loads(run(["absolute", str(model), "--control", str(ctl), "--control-axes",
                         "ENU", "--format", "json"], capsys)[1])
    assert ok["control_axes"] == "ENU" and ok["m0"] > 100  # the flag overrides the line


def test_heights_in_feet_are_named(tmp_path, capsys):
    m, o = _data()
    model, ctl = _write(tmp_path, m, o * np.array([1, 1, 1 / FOOT]))
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--format", "json"],
                         capsys)
    assert code == 0 and "heights in feet with X, Y in metres" in err
    model, ctl = _write(tmp_path, m, o * np.array([1, 1, -1]))
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 0 and "Z pointing down" in err and "swapped" not in err


def test_a_good_fit_has_no_slip_warning(tmp_path, capsys):
    m, o = _data()
    model, ctl = _write(tmp_path, m, o)
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--format", "json"],
                         capsys)
    assert code == 0 and err == "" and json.loads(out)["warnings"] == []


def test_bad_axes_line_is_refused(tmp_path, capsys):
    m, o = _data()
    model, ctl = _write(tmp_path, m, o, preamble="# axes: NED\n")
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 2 and str(ctl) in err and "'# axes:' line is 'NED'" in err


# ---------------------------------------------------------------- issue 21: hostile input

def test_tiny_sx_is_one_line_naming_the_files(tmp_path, capsys):
    m, o = _data()
    model, ctl = _write(tmp_path, m, o)
    text = ctl.read_text().replace(",0.02,0.02,0.02,control", ",1e-300,0.02,0.02,control", 1)
    ctl.write_text(text)
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1
    assert str(ctl) in err and "Traceback" not in err and "std of the control" in err


@pytest.mark.parametrize("case", ["offset", "precise", "blunder"])
def test_sound_geometry_is_not_called_near_singular(case):
    """A model 1e4 off its origin, one coordinate with sx = 1e-9, one blunder of 1e12:
    the geometry is sound; the first two give today's solution, the blunder is found."""
    pts, m = model_points(9, seed=5)
    rng = np.random.default_rng(11)
    o = transform(TRUE, m) + rng.normal(0, 0.02, m.shape)
    sig = np.full(m.shape, 0.02)
    used = np.ones_like(m, bool)
    ref = solve_similarity(pts, m, o, used, sig, sigma0=1.0)
    if case == "offset":
        m2 = m + np.array([1e4, 1e4, 0.0])
        sim = solve_similarity(pts, m2, o, used, sig, sigma0=1.0)
        assert np.allclose(sim.apply(m2), ref.apply(m), rtol=0, atol=1e-6)
        assert np.isclose(sim.m0, ref.m0, rtol=1e-6)
    elif case == "precise":
        sig[0, 0] = 1e-9
        sim = solve_similarity(pts, m, o, used, sig, sigma0=1.0)
        assert abs(sim.v[0, 0]) < 1e-8 and sim.m0 < 3
    else:
        o[3, 1] += 1e12
        sim = solve_similarity(pts, m, o, used, sig, sigma0=1.0)
        obs = sim.obs_stats
        assert obs.largest == 3 * 3 + 1 and obs.outlier[obs.largest]
        assert np.isclose(obs.blunder[obs.largest], 1e12, rtol=1e-3)


def test_a_blunder_of_1e12_gets_the_blunder_message(tmp_path, capsys):
    m, o = _data()
    o[3, 1] += 1e12
    model, ctl = _write(tmp_path, m, o)
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--sigma0", "1",
                          "--format", "json"], capsys)
    assert code == 0 and "near-singular" not in err and "does not determine" not in err
    assert "'C3' Y" in err and "a blunder?" in err
    st = json.loads(out)["statistics"]
    assert (st["largest"]["point"], st["largest"]["coordinate"]) == ("C3", "Y")


def test_all_check_control_says_so(tmp_path, capsys):
    m, o = _data()
    model, ctl = _write(tmp_path, m, o, roles=["check"] * len(m))
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 1 and "has the role 'check'" in err and "is a point of the model" not in err


def _orient_record(tmp_path):
    code = None
    rec_path = tmp_path / "pair.json"
    from roorient.relative.iterate import orient, project_pair

    rng = np.random.default_rng(3)
    n = 10
    X, Y = rng.uniform(0, 90, n), rng.uniform(-80, 80, n)
    Z = -152 + rng.uniform(-15, 15, n)
    u = project_pair(X, Y, Z, focal=152.0, bx=90.0,
                     totals=np.array([2.0, -1.5, *np.radians([2.0, -1.0, 3.0])]))
    rec = orient(*u, focal=152.0, bx=90.0, points=[f"C{i}" for i in range(n)]).to_dict()
    rec_path.write_text(json.dumps(rec))
    o = transform(TRUE, np.column_stack([X, Y, Z]))
    ctl = tmp_path / "c.csv"
    ctl.write_text("point,X,Y,Z\n" + "".join(f"C{i},{a!r},{b!r},{c!r}\n"
                                             for i, (a, b, c) in enumerate(o.tolist())))
    del code
    return rec, ctl


@pytest.mark.parametrize("change,words", [
    (lambda r: r["points"][0].update(X=float("nan")), "X of point 'C0' is nan"),
    (lambda r: r["points"][0].update(Z=float("inf")), "Z of point 'C0' is inf"),
    (lambda r: r.update(points={p["point"]: p for p in r["points"]}),
     "'points' is a dict"),
    (lambda r: r.update(bx=0), "bx is 0.0; expected a positive base"),
    (lambda r: r["elements"]["omega"].update(value=1e308), "omega is 1e+308 rad"),
    (lambda r: r["points"][1].update(point="C0"), "point 'C0' is in the record twice"),
])
def test_hostile_orient_records_are_one_line(tmp_path, capsys, change, words):
    rec, ctl = _orient_record(tmp_path)
    change(rec)
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(rec).replace("Infinity", "1e999"))
    code, out, err = run(["absolute", str(f), "--control", str(ctl)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith(f"roorient: error: {f}: ") and words in err, err


def test_every_error_names_its_file(tmp_path, capsys):
    m, o = _data()
    model, ctl = _write(tmp_path, m[:2], o[:2])  # 6 coordinates
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 1 and "expected at least 7" in err and str(ctl) in err
    assert str(model) in err


def test_a_horizontal_point_needs_no_z(tmp_path, capsys):
    m, o = _data()
    roles = ["control"] * 6 + ["horizontal", "vertical", "check"]
    model, ctl = _write(tmp_path, m, o, roles=roles)
    lines = ctl.read_text().splitlines()
    f = lines[2 + 6].split(",")
    f[3] = ""  # C6 horizontal: no Z
    lines[2 + 6] = ",".join(f)
    g = lines[2 + 7].split(",")
    g[1] = g[2] = ""  # C7 vertical: no X, Y
    lines[2 + 7] = ",".join(g)
    ctl.write_text("\n".join(lines) + "\n")
    code, out, err = run(["absolute", str(model), "--control", str(ctl), "--format", "json"],
                         capsys)
    assert code == 0, err
    rec = json.loads(out)
    row = {r["point"]: r for r in rec["control"]}
    assert row["C6"]["vz"] is None and row["C6"]["vx"] is not None
    f[3] = ""
    lines[2 + 1] = ",".join([*lines[2 + 1].split(",")[:3], "", *lines[2 + 1].split(",")[4:]])
    ctl.write_text("\n".join(lines) + "\n")  # C1 (control) without Z: refused
    code, out, err = run(["absolute", str(model), "--control", str(ctl)], capsys)
    assert code == 2 and f"{ctl}:4: Z of point 'C1' (control) is empty" in err


def test_stdin_for_the_model_or_the_control(tmp_path, capsys, monkeypatch):
    import io
    import sys

    m, o = _data()
    model, ctl = _write(tmp_path, m, o)
    want = json.loads(run(["absolute", str(model), "--control", str(ctl), "--format",
                           "json"], capsys)[1])
    for args, data in ((["-", "--control", str(ctl)], model),
                       ([str(model), "--control", "-"], ctl)):
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data.read_bytes())))
        code, out, err = run(["absolute", *args, "--format", "json"], capsys)
        assert code == 0, err
        got = json.loads(out)
        assert np.isclose(got["scale"]["value"], want["scale"]["value"], rtol=1e-12)
        assert "<stdin>" in (got["source"], got["control_source"])
    code, out, err = run(["absolute", "-", "--control", "-"], capsys)
    assert code == 2 and "both '-'" in err


def test_strip_control_names_its_unmatched_points(tmp_path, capsys):
    """strip --control used the points it found and listed the others only in JSON."""
    ctl = tmp_path / "c.csv"
    ctl.write_text(open("samples/strips/strip6-control.csv", encoding="utf-8").read()
                   + "Q901,1,2,3,0.02,0.02,0.02,control\nQ902,4,5,6,0.02,0.02,0.02,check\n")
    code, out, err = run(["strip", "samples/strips/strip6.csv", "--control", str(ctl),
                          "--sigma0", "1", "--format", "json"], capsys)
    assert code == 0, err
    lines = [x for x in err.splitlines() if "not points of the model" in x]
    assert len(lines) == 1 and "'Q901', 'Q902'" in lines[0]
    assert json.loads(out)["absolute"]["warnings"] == [lines[0].split("warning: ", 1)[1]]
