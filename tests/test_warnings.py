"""Issue 12 item 6: the mistakes that passed silently give one warning line on stderr
and in the record's ``warnings``; the samples stay silent."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

SAMPLES_ARGS = [["samples/model20.csv"], ["samples/gruber6.csv"], ["samples/blunder20.csv"],
                ["samples/strip.csv"], ["samples/model20.csv", "--sigma0", "1"],
                ["samples/blunder20.csv", "--sigma0", "1", "--snoop"]]


def micrometre_parallaxes(tmp_path):
    """model20 with p_y written in µm while x, y, z stay in mm (a unit mix-up)."""
    out = []
    for line in open("samples/model20.csv", encoding="utf-8").read().splitlines():
        if line.startswith("P"):
            f = line.split(",")
            f[4] = repr(float(f[4]) * 1000.0)
            f[5] = repr(float(f[5]) * 1000.0)
            line = ",".join(f)
        out.append(line)
    path = tmp_path / "um.csv"
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path


def test_unit_mix_up_warns(tmp_path, capsys):
    path = micrometre_parallaxes(tmp_path)
    code, out, err = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert code == 0
    rec = json.loads(out)
    hits = [w for w in rec["warnings"] if "linear range of eq. (1)" in w]
    assert len(hits) == 1 and "same unit" in hits[0]
    lines = [line for line in err.splitlines() if "linear range" in line]
    assert len(lines) == 1 and lines[0].startswith("roorient: warning: model 'um':")
    code, out, _ = run(["adjust", str(path), "--format", "table"], capsys)
    assert "linear range of eq. (1)" in out


def test_sigma0_with_a_sigma_column_warns(capsys):
    code, out, err = run(["adjust", "samples/model20.csv", "--sigma0", "0.003", "--format",
                          "jsonl"], capsys)
    rec = json.loads(out)
    assert rec["global_test"]["passed"] is False
    hits = [w for w in rec["warnings"] if "sigma0 should be about 1" in w]
    assert len(hits) == 1 and "m0/sigma0 = 385" in hits[0]
    assert sum("sigma0 should be about 1" in line for line in err.splitlines()) == 1


@pytest.mark.parametrize("args", SAMPLES_ARGS, ids=[" ".join(a) for a in SAMPLES_ARGS])
def test_samples_stay_silent(args, capsys):
    code, out, err = run(["adjust", *args, "--format", "jsonl"], capsys)
    assert code == 0
    assert "warning" not in err
    for line in out.splitlines():
        rec = json.loads(line)
        assert not [w for w in rec["warnings"] if "linear range" in w or "sigma0 should" in w]


# --- settings given but not used, and the config file read (issue 12 item 6) ---------------

HEIGHT_NOTE = "a height of 150 was given but is not used: the model has a z column"


@pytest.fixture
def no_config(tmp_path, monkeypatch):
    """A working directory without roorient.yaml, no user config, no ROORIENT_*."""
    import os

    for key in list(os.environ):
        if key.startswith("ROORIENT_"):
            monkeypatch.delenv(key)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    return work


def sample(name):
    from conftest import SAMPLES

    return str(SAMPLES / name)


def test_height_on_a_file_with_z_warns(no_config, monkeypatch, capsys):
    code, out, err = run(["adjust", sample("model20.csv"), "--height", "150", "--format",
                          "jsonl"], capsys)
    assert code == 0
    assert [w for w in json.loads(out)["warnings"] if HEIGHT_NOTE in w]
    lines = [x for x in err.splitlines() if HEIGHT_NOTE in x]
    assert lines == [f"roorient: warning: model 'model20': {HEIGHT_NOTE} (a height is only "
                     "for a file without z)"]
    # the same from the environment, in every model of a strip (fast reader)
    monkeypatch.setenv("ROORIENT_HEIGHT", "150")
    code, out, err = run(["adjust", sample("strip.csv"), "--format", "jsonl"], capsys)
    recs = [json.loads(x) for x in out.splitlines()]
    assert len(recs) == 5 and all(any(HEIGHT_NOTE in w for w in r["warnings"]) for r in recs)
    assert sum(HEIGHT_NOTE in x for x in err.splitlines()) == 5
    assert "from the environment: ROORIENT_HEIGHT = 150.0" in err


def test_height_metadata_on_a_file_with_z_warns(no_config, capsys):
    text = open(sample("model20.csv"), encoding="utf-8").read()
    f = no_config / "m.csv"
    f.write_text("# height: 150\n" + text, encoding="utf-8")
    code, out, err = run(["adjust", str(f), "--format", "jsonl"], capsys)
    assert code == 0 and any(HEIGHT_NOTE in w for w in json.loads(out)["warnings"])
    code, out, err = run(["adjust", str(f), "--format", "table"], capsys)
    assert HEIGHT_NOTE in " ".join(out.split())
    # a layout for design: the same on stderr
    code, out, err = run(["design", str(f), "--height", "150", "--format", "json"], capsys)
    assert code == 0 and "a height of 150 was given but is not used: the layout has a z" in err


def test_height_without_z_is_used_silently(no_config, capsys):
    text = open(sample("gruber6.csv"), encoding="utf-8").read()
    f = no_config / "g6.csv"
    f.write_text(text.replace("# height: 152.0\n", ""), encoding="utf-8")
    assert "height" not in f.read_text()
    code, out, err = run(["adjust", str(f), "--height", "150", "--format", "jsonl"], capsys)
    assert code == 0 and "warning" not in err and json.loads(out)["warnings"] == []


def test_the_config_file_read_is_named(no_config, capsys):
    (no_config / "roorient.yaml").write_text("sigma0: 0.003\nbase: 92\n")
    code, out, err = run(["adjust", sample("gruber6.csv"), "--format", "jsonl"], capsys)
    path = str(no_config / "roorient.yaml")
    note = f"config file {path} read: sigma0 = 0.003, base = 92.0"
    assert f"roorient: warning: {note}\n" in err
    rec = json.loads(out)
    assert rec["warnings"][0] == note and rec["base"] == 92.0
    # a flag that overrides a key says so; a key the command has no use for is named
    code, out, err = run(["adjust", sample("gruber6.csv"), "--sigma0", "1", "--format",
                          "jsonl"], capsys)
    assert f"{path} read: base = 92.0 (overridden: sigma0 by --sigma0)" in err
    code, out, err = run(["orient", sample("orient_pair.csv"), "--format", "json"], capsys)
    assert f"{path} read: sigma0 = 0.003 (not used by orient: base)" in err
    assert json.loads(out)["warnings"][0].startswith(f"config file {path} read")
    code, out, err = run(["adjust", sample("gruber6.csv"), "--format", "table"], capsys)
    assert f"config file {path} read" in " ".join(out.split())


def test_orient_with_sigma0_from_a_config_tests_and_warns(no_config, capsys):
    """A sigma0 of mm meant for adjust, read by orient on a pair with a sigma column: the
    std shrink about 325x; orient runs the global test, which fails, and warns."""
    code, ref, _ = run(["orient", sample("orient_pair.csv"), "--format", "json"], capsys)
    (no_config / "roorient.yaml").write_text("sigma0: 0.003\n")
    code, out, err = run(["orient", sample("orient_pair.csv"), "--format", "json"], capsys)
    rec, base = json.loads(out), json.loads(ref)
    assert rec["sigma0"] == {"value": 0.003, "source": "a priori"}
    ratio = base["elements"]["by"]["std"] / rec["elements"]["by"]["std"]
    assert 300 < ratio < 350  # m0 / sigma0 = 0.977 / 0.003
    gt = rec["adjustment"]["global_test"]
    assert gt["passed"] is False and 300 < gt["m0_ratio"] < 350
    hits = [w for w in rec["warnings"] if "sigma0 should be about 1" in w]
    assert len(hits) == 1 and "m0/sigma0 = 326" in hits[0]
    assert sum("sigma0 should be about 1" in x for x in err.splitlines()) == 1
    code, out, _ = run(["orient", sample("orient_pair.csv"), "--format", "table"], capsys)
    flat = " ".join(out.split())
    assert "global test FAILED" in flat and "sigma0 should be about 1" in flat


ORIENT_SAMPLES = ["orient_pair.csv", "orient_pair_calgary.csv"]


@pytest.mark.parametrize("name", ORIENT_SAMPLES)
def test_orient_samples_stay_silent(no_config, name, capsys):
    code, out, err = run(["orient", sample(name), "--format", "json"], capsys)
    assert code == 0 and "warning" not in err and json.loads(out)["warnings"] == []


def test_adjust_samples_without_config_have_no_warnings(no_config, capsys):
    for name in ("model20.csv", "gruber6.csv", "blunder20.csv", "strip.csv"):
        code, out, err = run(["adjust", sample(name), "--format", "jsonl"], capsys)
        assert code == 0 and "warning" not in err
        assert all(json.loads(x)["warnings"] == [] for x in out.splitlines())


# --- orient: image coordinates not reduced to the principal point ------------------------

PP = "do not look reduced to the principal point"


def _pair_file(path, shift):
    """samples/orient_pair.csv with ``shift`` (dx1, dy1, dx2, dy2) added."""
    rows = []
    for line in open(sample("orient_pair.csv"), encoding="utf-8").read().splitlines():
        if line.startswith("P"):
            f = line.split(",")
            for k, d in enumerate(shift, start=1):
                f[k] = f"{float(f[k]) + d:.4f}"
            line = ",".join(f)
        rows.append(line)
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


@pytest.mark.parametrize("shift", [(115, 0, 0, 0), (115, 0, 115, 0), (0, 115, 0, 115),
                                   (115, 115, 115, 115), (0, 0, -115, 0)],
                         ids=["left x", "both x", "both y", "comparator", "right x"])
def test_orient_coordinates_off_the_principal_point_warn(no_config, shift, capsys):
    """The issue's case: coordinates +115 mm off still converge; the warning names it.
    (The left photo alone +115 mm in x passed silently under the former rule.)"""
    f = _pair_file(no_config / "off.csv", shift)
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    rec = json.loads(out)
    assert [w for w in rec["warnings"] if PP in w]
    assert sum(PP in line for line in err.splitlines()) == 1
    code, out, _ = run(["orient", str(f), "--format", "table"], capsys)
    assert PP in " ".join(out.split())


def test_reduced_pairs_do_not_warn():
    """Random reduced pairs (12 to 30 points over the overlap, relief, rotations up to
    3 degrees) and the von Gruber six, jittered by up to 15 mm, never warn."""
    from _orient_data import BX, FOCAL, images, totals

    from roorient.io.images import ImagePair
    from roorient.relative.degenerate import image_warnings
    from roorient.relative.iterate import project_pair
    from roorient.relative.rays import check_pair

    rng = np.random.default_rng(12)
    cases = []
    for seed in range(300):
        truth = totals(*rng.uniform(-3, 3, 2), *rng.uniform(-3, 3, 3))
        cases.append(images(truth, seed=seed, n=int(rng.integers(12, 31))))
    for _ in range(300):
        gx = np.array([0.0, BX, 0.0, BX, 0.0, BX]) + rng.uniform(-15, 15, 6)
        gy = np.array([0.0, 0.0, 80.0, 80.0, -80.0, -80.0]) + rng.uniform(-15, 15, 6)
        gz = -FOCAL * (1 + rng.uniform(-0.1, 0.1, 6))
        cases.append(project_pair(gx, gy, gz, focal=FOCAL, bx=BX,
                                  totals=totals(*rng.uniform(-3, 3, 5))))
    for x1, y1, x2, y2 in cases:
        pair = ImagePair(name="p", source=None, points=tuple(str(i) for i in range(len(x1))),
                         x1=x1, y1=y1, x2=x2, y2=y2)
        assert image_warnings(check_pair(pair, FOCAL, BX)) == ()


def test_metadata_overridden_by_another_value_warns(no_config, monkeypatch, capsys):
    code, out, err = run(["adjust", sample("gruber6.csv"), "--base", "92", "--format",
                          "jsonl"], capsys)
    note = "the file's '# base: 90' is not used: base 92 came from --base"
    assert note in json.loads(out)["warnings"]
    assert f"roorient: warning: model 'gruber6': {note}\n" in err
    monkeypatch.setenv("ROORIENT_HEIGHT", "150")
    code, out, err = run(["adjust", sample("gruber6.csv"), "--format", "jsonl"], capsys)
    assert any(w.startswith("the file's '# height: 152' is not used: height 150 came from")
               for w in json.loads(out)["warnings"])
    # a base column and '# base:' (the fast reader's path): the column wins, and says so
    lines = open(sample("strip.csv"), encoding="utf-8").read().splitlines()
    f = no_config / "strip.csv"
    f.write_text("\n".join(["# base: 90", *lines]) + "\n", encoding="utf-8")
    monkeypatch.delenv("ROORIENT_HEIGHT")
    code, out, err = run(["adjust", str(f), "--format", "jsonl"], capsys)
    recs = [json.loads(x) for x in out.splitlines()]
    hits = [r["model"] for r in recs if any("'# base: 90' is not used" in w
                                             for w in r["warnings"])]
    assert hits == [r["model"] for r in recs if r["base"] != 90.0] and len(hits) >= 3
    # the same value from two places is no warning
    code, out, err = run(["adjust", sample("gruber6.csv"), "--base", "90", "--format",
                          "jsonl"], capsys)
    assert "warning" not in err and json.loads(out)["warnings"] == []
    # design: a layout file's metadata
    code, out, err = run(["design", sample("gruber6.csv"), "--base", "92", "--format",
                          "json"], capsys)
    assert "the file's '# base: 90' is not used: base 92 was given" in err


def test_sigma0_of_one_with_a_sigma_column_is_not_a_mix_up(capsys):
    """With sigma0 = 1 (what a sigma column implies) a large m0/sigma0 comes from the data
    (here two gross mismatches): the global test reports it, the unit warning does not."""
    code, out, err = run(["orient", "samples/orient_pair_mismatch.csv", "--bx", "92",
                          "--sigma0", "1", "--format", "json"], capsys)
    assert code == 0 and "sigma0 should be about 1" not in err + out
    code, out, err = run(["adjust", "samples/blunder20.csv", "--sigma0", "1", "--format",
                          "json"], capsys)
    assert code == 0 and "sigma0 should be about 1" not in err + out
    assert json.loads(out)["models"][0]["global_test"]["passed"] is False


def test_a_sigma_column_ten_times_off_warns_without_sigma0(tmp_path, capsys):
    """model20's sigmas divided by 10 (another unit than p_y): m0 = 11.5 times the sigmas,
    with no a priori sigma0, so no global test; the record and stderr say so.  The sample
    itself (m0 = 1.15) and blunder20 (a blunder, m0 = 3.39) stay silent (tests above)."""
    lines = open("samples/model20.csv", encoding="utf-8").read().splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.startswith("point"))
    k = lines[head].split(",").index("sigma")
    rows = []
    for ln in lines[head + 1:]:
        cells = ln.split(",")
        cells[k] = repr(float(cells[k]) / 10)
        rows.append(",".join(cells))
    path = tmp_path / "m20s.csv"
    path.write_text("\n".join(lines[:head + 1] + rows) + "\n", encoding="utf-8")
    code, out, err = run(["adjust", str(path), "--format", "jsonl"], capsys)
    rec = json.loads(out)
    assert code == 0 and rec["m0"] == pytest.approx(11.5459, rel=1e-4)
    hits = [w for w in rec["warnings"] if "times the sigmas" in w]
    assert len(hits) == 1 and "m0 = 11.5" in hits[0] and "--sigma0 1" in hits[0]
    assert sum("times the sigmas" in line for line in err.splitlines()) == 1
