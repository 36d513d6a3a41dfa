"""Repeated readings (issue 12 item 7): the same point id at the same x, y, z is another
observation of that point; at other coordinates it is an error naming both lines."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import TRUTH, parse_jsonl, run

from roorient.io import fast as fastcsv
from roorient.io import parallax as rio
from roorient.io.careful import read_careful
from roorient.io.table import stream_lines
from roorient.model import base_centre, predicted_parallax

#: nine points of a 3 x 3 grid (b = 90, k = 80), flat terrain at z = 150
X9 = np.repeat([0.0, 45.0, 90.0], 3)
Y9 = np.tile([0.0, 80.0, -80.0], 3)
Z = 150.0


def _py(x, y, noise):
    return predicted_parallax(TRUTH, x, y, np.full(x.size, Z), base_centre(90.0)) + noise


def nine_with_repeat(first=0.003, second=-0.002):
    """Point 3 (0, -80) read twice: 10 rows; the two readings carry different noise."""
    rng = np.random.default_rng(12)
    noise = rng.normal(0, 0.002, 9)
    py = _py(X9, Y9, noise)
    rows = [(str(i + 1), X9[i], Y9[i], py[i]) for i in range(9)]
    base3 = py[2] - noise[2]
    rows[2] = ("3", X9[2], Y9[2], base3 + first)
    rows.insert(7, ("3", X9[2], Y9[2], base3 + second))  # the second reading, later on
    return rows


def csv_text(rows, header="# base: 90\n# height: 150\n# unit: mm\npoint,x,y,py\n"):
    return header + "".join(f"{p},{x:g},{y:g},{float(py)!r}\n" for p, x, y, py in rows)


def test_nine_points_one_read_twice_adjusts_with_n_10(tmp_path, capsys):
    rows = nine_with_repeat()
    path = tmp_path / "nine.csv"
    path.write_text(csv_text(rows))
    code, out, err = run(["adjust", str(path), "--format", "json"], capsys)
    assert code == 0, err
    (rec,) = json.loads(out)["models"]
    assert rec["status"] == "ok" and rec["n"] == 10 and rec["redundancy"] == 5
    res = rec["residuals"]
    assert [r["point"] for r in res] == [p for p, *_ in rows]
    # only the readings of point 3 carry a number, in file order
    assert [(r["point"], r.get("reading")) for r in res if "reading" in r] == [("3", 1),
                                                                             ("3", 2)]
    assert sum("reading" in r for r in res) == 2
    # two readings at one place = one observation of their mean with weight 2
    # (normal equations), an independent check of the elements
    mean = {}
    for p, x, y, py in rows:
        mean.setdefault((p, x, y), []).append(py)
    text = "# base: 90\n# height: 150\n# unit: mm\npoint,x,y,py,weight\n" + "".join(
        f"{p},{x:g},{y:g},{float(np.mean(v))!r},{len(v)}\n" for (p, x, y), v in mean.items())
    ref_path = tmp_path / "mean.csv"
    ref_path.write_text(text)
    code, out, _ = run(["adjust", str(ref_path), "--format", "json"], capsys)
    (ref,) = json.loads(out)["models"]
    assert ref["n"] == 9
    for name, el in rec["base_elements"].items():
        assert el["value"] == pytest.approx(ref["base_elements"][name]["value"], abs=1e-12)
    # the two readings' residuals differ by the difference of the readings
    v = [r["v"] for r in res if r["point"] == "3"]
    assert v[0] - v[1] == pytest.approx(-(0.003 - -0.002), abs=1e-12)


def test_repeated_reading_in_the_table(tmp_path, capsys):
    path = tmp_path / "nine.csv"
    path.write_text(csv_text(nine_with_repeat()))
    code, out, err = run(["adjust", str(path), "--format", "table"], capsys)
    assert code == 0 and err == ""
    assert "N = 10" in out
    cells = [line.split("│")[0].strip() for line in out.splitlines() if "│" in line]
    assert cells.count("3 #1") == 1 and cells.count("3 #2") == 1
    assert "1" in cells and "1 #1" not in cells


def test_blunder_on_a_reading_is_named_with_its_number(tmp_path, capsys):
    rows = nine_with_repeat(first=0.0, second=0.040)  # a 40 µm blunder on reading 2
    path = tmp_path / "nine.csv"
    path.write_text(csv_text(rows))
    code, out, _ = run(["adjust", str(path), "--sigma0", "0.002", "--format", "json"], capsys)
    (rec,) = json.loads(out)["models"]
    assert rec["verdict"]["status"] == "blunder_suspected"
    assert rec["verdict"]["point"] == "3" and "at 3 #2," in rec["verdict"]["text"]


def test_different_coordinates_name_both_lines(tmp_path, capsys):
    rows = nine_with_repeat()
    rows[7] = ("3", rows[7][1] + 1.0, rows[7][2], rows[7][3])  # x moved by 1 mm
    path = tmp_path / "bad.csv"
    path.write_text(csv_text(rows))
    code, out, err = run(["adjust", str(path), "--format", "json"], capsys)
    # a bad model fails only its model (exit 1; a strip goes on with the others)
    assert code == 1 and "Traceback" not in err
    (rec,) = json.loads(out)["models"]
    assert rec["status"] == "failed" and rec["line"] == 12
    assert rec["error"].startswith(f"{path}:12: point '3' appears twice in model 'bad' with "
                                   "different coordinates (line 7: x, y = 0.0, -80.0; "
                                   "line 12: 1.0, -80.0); expected the same x, y for a "
                                   "repeated reading")
    assert len(err.strip().splitlines()) == 1


def test_layout_reading_twice_and_different_coordinates(tmp_path, capsys):
    text = "# base: 90\n# unit: mm\npoint,x,y,z\n" + "".join(
        f"{i + 1},{x:g},{y:g},150\n" for i, (x, y) in enumerate(zip(X9, Y9)))
    good = tmp_path / "lay.csv"
    good.write_text(text + "3,0,-80,150\n")
    code, out, err = run(["design", str(good), "--format", "json"], capsys)
    assert code == 0, err
    rec = json.loads(out)
    assert rec["n"] == 10
    bad = tmp_path / "bad.csv"
    bad.write_text(text + "3,0,-81,150\n")
    code, out, err = run(["design", str(bad), "--format", "json"], capsys)
    assert code == 2 and out == ""
    assert err.startswith(f"roorient: error: {bad}:13: point '3' appears twice with different "
                          "coordinates (line 6: x, y, z = 0.0, -80.0, 150.0; line 13: 0.0, "
                          "-81.0, 150.0)")
    assert len(err.strip().splitlines()) == 1


def test_image_pair_ids_stay_unique(tmp_path, capsys):
    # image coordinates are the observations themselves: a repeated id is refused
    path = tmp_path / "pair.csv"
    path.write_text("# focal: 152\npoint,x1,y1,x2,y2\n1,0,0,-90,0\n2,90,0,0,0\n"
                    "3,0,80,-90,80\n4,90,80,0,80\n5,0,-80,-90,-80\n1,0,0,-90,0\n")
    code, out, err = run(["orient", str(path), "--bx", "90", "--format", "json"], capsys)
    assert code == 1 and "appears twice" in err and "expected unique point ids" in err


def strip_with_repeat(n_models=12):
    """A strip of nine-point models; model M05 reads point 3 twice."""
    rng = np.random.default_rng(4)
    out = ["# base: 90", "# height: 150", "# unit: mm", "model,point,x,y,py"]
    for k in range(n_models):
        py = _py(X9, Y9, rng.normal(0, 0.002, 9))
        rows = [f"M{k:02d},{i + 1},{X9[i]:g},{Y9[i]:g},{py[i]:.5f}" for i in range(9)]
        if k == 5:
            rows.insert(6, f"M05,3,{X9[2]:g},{Y9[2]:g},{py[2] + 0.004:.5f}")
        out += rows
    return "\n".join(out) + "\n"


def test_repeat_in_a_strip_same_record_as_alone(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(fastcsv, "FIRST_BYTES", 256)
    monkeypatch.setattr(fastcsv, "CHUNK_BYTES", 700)
    text = strip_with_repeat()
    path = tmp_path / "s.csv"
    path.write_text(text)
    kinds = {type(i).__name__ for i in rio.read_models(path, blocks=True)}
    assert "ParsedBlock" in kinds  # the other chunks took the fast path
    fast = list(rio.read_models(path))
    with open(path, "rb") as fh:
        ref = list(read_careful(stream_lines(fh), str(path), []))
    assert [(m.name, m.points, m.lines, m.error) for m in fast] == [
        (m.name, m.points, m.lines, m.error) for m in ref]
    for m, n in zip(fast, ref):
        np.testing.assert_array_equal(m.py, n.py)
    code, out, _ = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert code == 0
    in_strip = [line for line in out.splitlines() if '"model":"M05"' in line]
    assert len(in_strip) == 1 and json.loads(in_strip[0])["n"] == 10
    lines = text.splitlines()
    alone = lines[:4] + [ln for ln in lines[4:] if ln.startswith("M05,")]
    path.write_text("\n".join(alone) + "\n")  # the same path: the same "source"
    code, out, _ = run(["adjust", str(path), "--format", "jsonl"], capsys)
    assert code == 0
    assert parse_jsonl(out) == [json.loads(in_strip[0])]
    assert out.strip() == in_strip[0]  # byte-identical


def test_snooping_a_reading_names_its_line(tmp_path, capsys):
    rows = nine_with_repeat(first=0.0, second=0.040)  # the blunder on reading 2 (line 12)
    path = tmp_path / "nine.csv"
    path.write_text(csv_text(rows))
    code, out, _ = run(["adjust", str(path), "--sigma0", "0.002", "--snoop", "--format",
                        "json"], capsys)
    (rec,) = json.loads(out)["models"]
    assert [(s["point"], s["line"]) for s in rec["snooping"]] == [("3", 12)]
    assert rec["n"] == 9 and [r.get("reading") for r in rec["residuals"]] == [None] * 9
    code, out, _ = run(["adjust", str(path), "--sigma0", "0.002", "--snoop", "--format",
                        "table"], capsys)
    assert "N = 9 (3 (line 12) removed by snooping)" in out
