"""The one reader of the long form (photo, point, x, y[, sigma]; roorient.io.observations):
orient, strip and refine read its sigma column and its '# focal:', '# bx:', '# unit:' lines
alike (issue 21, H1), the rows may come in any order, and orient takes a pair out of a
strip file on the points the two photos share (issue 22, item 4)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import SAMPLES, run

from roorient.errors import InputError
from roorient.io.observations import read_observations

ELEMENTS = ("by", "bz", "omega", "phi", "kappa")


def _pair_rows():
    """The rows of samples/orient_pair.csv: point, x1, y1, x2, y2, sigma."""
    lines = (SAMPLES / "orient_pair.csv").read_text().splitlines()
    return [ln.split(",") for ln in lines if ln and not ln.startswith(("#", "point"))]


def _long_form(path, by_point=True, bx="92"):
    """orient_pair.csv in long form, with its sigma, focal, unit and a '# bx:' line; rows
    by point (L,P01  R,P01  L,P02 ...) or by photo."""
    rows = _pair_rows()
    left = [f"L,{p},{x1},{y1},{s}" for p, x1, y1, _, _, s in rows]
    right = [f"R,{p},{x2},{y2},{s}" for p, _, _, x2, y2, s in rows]
    body = [r for pair in zip(left, right) for r in pair] if by_point else left + right
    head = ["# focal: 152.0", "# unit: mm"] + ([f"# bx: {bx}"] if bx else [])
    path.write_text("\n".join(head + ["photo,point,x,y,sigma"] + body) + "\n")
    return path


def _values(rec):
    return np.array([rec["elements"][k]["value"] for k in ELEMENTS])


def test_orient_on_the_long_form_uses_its_sigma_bx_unit_and_focal(tmp_path, capsys):
    """H1: the long form said bx 92, sigma 0.005, focal 152, unit mm; orient used to take
    the mean x-parallax and unit weights, and ask for --focal."""
    f = _long_form(tmp_path / "long.csv")
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["bx"] == 92.0 and rec["focal"] == 152.0
    assert rec["weighting"] == "sigma" and rec["units"]["image"] == "mm"
    code, out, err = run(["orient", str(SAMPLES / "orient_pair.csv"), "--bx", "92",
                          "--format", "json"], capsys)
    assert code == 0, err
    ref = json.loads(out)
    np.testing.assert_allclose(_values(rec), _values(ref), rtol=1e-9, atol=0)
    std = np.array([rec["elements"][k]["std"] for k in ELEMENTS])
    ref_std = np.array([ref["elements"][k]["std"] for k in ELEMENTS])
    np.testing.assert_allclose(std, ref_std, rtol=1e-9, atol=0)


def test_row_order_is_no_information(tmp_path, capsys):
    """Rows by point (L,G00 R,G00 L,G01 ...) used to fail with "pair 'L-R' has 1 point"."""
    recs = []
    for by_point in (True, False):
        f = _long_form(tmp_path / f"o{by_point}.csv", by_point=by_point)
        code, out, err = run(["orient", str(f), "--format", "json"], capsys)
        assert code == 0, err
        recs.append(json.loads(out))
    assert recs[0]["n"] == recs[1]["n"] == len(_pair_rows())
    np.testing.assert_allclose(_values(recs[0]), _values(recs[1]), rtol=1e-12, atol=0)


def _shuffled_strip(tmp_path):
    lines = (SAMPLES / "strips" / "strip6.csv").read_text().splitlines()
    head = [ln for ln in lines if ln.startswith("#")] + ["photo,point,x,y,sigma"]
    rows = [ln for ln in lines if ln and not ln.startswith(("#", "photo"))]
    order = np.random.default_rng(7).permutation(len(rows))
    first = {}  # keep the photos' order of first rows (the strip's order)
    for ln in rows:
        first.setdefault(ln.split(",")[0], ln)
    rest = [rows[i] for i in order if rows[i] not in first.values()]
    f = tmp_path / "shuffled.csv"
    f.write_text("\n".join(head + list(first.values()) + rest) + "\n")
    return f


def test_strip_reads_rows_in_any_order(tmp_path, capsys):
    code, out, err = run(["strip", str(SAMPLES / "strips" / "strip6.csv"), "--format", "json"],
                         capsys)
    assert code == 0, err
    ref = json.loads(out)
    code, out, err = run(["strip", str(_shuffled_strip(tmp_path)), "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    for a, b in zip(rec["photos"], ref["photos"]):
        assert a["photo"] == b["photo"]
        for k in ("X", "Y", "Z", "omega", "phi", "kappa"):
            assert a[k] == pytest.approx(b[k], rel=1e-9, abs=1e-12)


def test_orient_takes_a_pair_out_of_a_strip_file(capsys):
    """Issue 22 item 4: orient strip6.csv --left 2 --right 3 is the strip's second model."""
    f = str(SAMPLES / "strips" / "strip6.csv")
    code, out, err = run(["strip", f, "--format", "json"], capsys)
    assert code == 0, err
    model = json.loads(out)["models"][1]
    assert (model["left"], model["right"]) == ("2", "3")
    code, out, err = run(["orient", f, "--left", "2", "--right", "3", "--format", "json"],
                         capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["n"] == model["n"] == 14
    assert rec["bx"] == pytest.approx(model["bx"], rel=1e-12)
    got = _values(rec)
    want = np.array([model["elements"][k]["value"] for k in ELEMENTS])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-15)
    # the points left out are counted, on stderr and in the record
    obs = read_observations(f)
    n2, n3 = (len(obs.photo(p).points) - 14 for p in ("2", "3"))
    note = (f"pair 2-3: 14 points measured in both photos; left out {n2} points of photo '2' "
            f"and {n3} points of photo '3' not measured in the other")
    assert note in err and note in rec["warnings"]


def test_the_default_pair_is_the_first_two_photos_that_share_five_points(tmp_path, capsys):
    f = tmp_path / "block.csv"
    rows = ["# focal: 152", "photo,point,x,y,sigma"]
    for ph in ("A", "B", "C"):  # A, B and C share 3 points
        rows += [f"{ph},Q{i},{i},{i},0.005" for i in range(3)]
    text = (SAMPLES / "strips" / "strip6.csv").read_text().splitlines()
    rows += [ln for ln in text if ln.startswith(("3,", "4,"))]
    f.write_text("\n".join(rows) + "\n")
    obs = read_observations(f)
    assert obs.pick_pair() == ("3", "4")
    strip = read_observations(SAMPLES / "strips" / "strip6.csv")
    assert strip.pick_pair(left="3") == ("3", "4") and strip.pick_pair(right="3") == ("2", "3")
    assert obs.pick_pair(left="4") == ("4", "3") and obs.pick_pair(right="3") == ("4", "3")
    with pytest.raises(InputError, match="photos 'A' and 'B' share 3 points; expected at "
                                         "least 5 points measured in both"):
        obs.pick_pair("A", "B")
    with pytest.raises(InputError, match="no photo shares 5 points with photo 'A'"):
        obs.pick_pair(left="A")
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    assert code == 0, err
    assert json.loads(out)["model"] == "3-4"
    code, _, err = run(["orient", str(f), "--left", "A", "--right", "C"], capsys)
    assert code == 2 and f"{f}: photos 'A' and 'C' share 3 points" in err


def test_a_files_bx_is_the_base_of_its_first_pair_only(tmp_path, capsys):
    lines = (SAMPLES / "strips" / "strip6.csv").read_text().splitlines()
    f = tmp_path / "bx.csv"
    f.write_text("\n".join(["# bx: 90"] + lines) + "\n")
    code, out, err = run(["orient", str(f), "--format", "json"], capsys)
    assert code == 0, err
    assert json.loads(out)["bx"] == 90.0
    code, out, err = run(["orient", str(f), "--left", "2", "--right", "3", "--format", "json"],
                         capsys)
    assert code == 0, err
    assert json.loads(out)["bx"] != 90.0
    assert "the file's '# bx: 90' is the base of its first pair 1-2" in err


def test_a_metadata_focal_that_is_no_positive_number_names_its_line(tmp_path):
    f = tmp_path / "o.csv"
    f.write_text("# unit: mm\n# focal: -152\nphoto,point,x,y\nL,1,0,0\n")
    with pytest.raises(InputError) as exc:
        read_observations(f)
    assert str(exc.value) == f"{f}:2: metadata 'focal' is '-152'; expected a positive number"


def _cli(*args, stdin=None):
    return subprocess.run([sys.executable, "-m", "roorient", *args], input=stdin,
                          capture_output=True, text=True, timeout=120)


def test_strip_and_refine_and_marks_read_stdin(tmp_path):
    """'-' works for strip, and for --marks, as it does for adjust."""
    strip6 = (SAMPLES / "strips" / "strip6.csv").read_text()
    a = _cli("strip", str(SAMPLES / "strips" / "strip6.csv"), "--format", "json")
    b = _cli("strip", "-", "--format", "json", stdin=strip6)
    assert a.returncode == b.returncode == 0, b.stderr
    ra, rb = json.loads(a.stdout), json.loads(b.stdout)
    assert rb["source"] == "<stdin>"
    assert [p["X"] for p in ra["photos"]] == pytest.approx([p["X"] for p in rb["photos"]],
                                                           rel=1e-12)
    raw = SAMPLES / "raw"
    a = _cli("refine", str(raw / "obs.csv"), "--camera", str(raw / "camera.yaml"), "--marks",
             str(raw / "marks.csv"), "--format", "csv")
    b = _cli("refine", str(raw / "obs.csv"), "--camera", str(raw / "camera.yaml"), "--marks",
             "-", "--format", "csv", stdin=(raw / "marks.csv").read_text())
    assert a.returncode == b.returncode == 0, b.stderr
    assert a.stdout == b.stdout  # two runs on one machine
    c = _cli("refine", "-", "--camera", str(raw / "camera.yaml"), "--marks", "-",
             stdin=(raw / "marks.csv").read_text())
    assert c.returncode == 2
    assert "FILE and --marks are all '-'; stdin can feed one input only" in c.stderr


def test_orient_reads_the_long_form_from_stdin_by_its_header():
    """'-' is read like a file: its header (a photo column) picks the long-form reader."""
    f = SAMPLES / "strips" / "strip6.csv"
    a = _cli("orient", str(f), "--format", "json")
    b = _cli("orient", "-", "--format", "json", stdin=f.read_text())
    assert a.returncode == b.returncode == 0, b.stderr
    ra, rb = json.loads(a.stdout), json.loads(b.stdout)
    assert rb["model"] == ra["model"] == "1-2" and rb["source"] == "<stdin>"
    np.testing.assert_allclose(_values(rb), _values(ra), rtol=1e-12, atol=0)
    c = _cli("orient", "-", "--format", "json", stdin=(SAMPLES / "orient_pair.csv").read_text())
    assert c.returncode == 0 and json.loads(c.stdout)["n"] == 15
