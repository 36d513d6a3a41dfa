"""Issue 24: a hidden set of unit slips gets a warning for each, on every command where the
slip can occur (orient, strip and bundle read the same long-form observations), and the
samples stay silent.  One implementation: roorient/plausible.py."""

from __future__ import annotations

import pytest
from conftest import SAMPLES, run
from test_plausible import PHRASES

from roorient import plausible

#: every phrase a unit-slip warning can carry
ALL = (*PHRASES, "pixel or comparator coordinates")
PAIR = SAMPLES / "orient_pair.csv"
STRIP = SAMPLES / "strips" / "strip6.csv"
BLOCK = SAMPLES / "bundle" / "obs.csv"


def _edit(src, dst, old, new):
    text = src.read_text()
    assert old in text
    dst.write_text(text.replace(old, new))
    return str(dst)


def _scaled(src, dst, factor, first_coordinate=2):
    """Every image coordinate times ``factor`` (pixels, or 1e11, where mm are expected)."""
    out = []
    for line in src.read_text().splitlines():
        if line[:1].isalnum() and not line.startswith(("point", "photo")):
            f = line.split(",")
            for i in range(first_coordinate, first_coordinate + (4 if src == PAIR else 2)):
                f[i] = repr(float(f[i]) * factor)
            line = ",".join(f)
        out.append(line)
    dst.write_text("\n".join(out) + "\n")
    return str(dst)


def _warned(args, capsys, phrase):
    code, _, err = run([*args, "--format", "json"], capsys)
    assert "Traceback" not in err and code in (0, 1), err
    hits = [line for line in err.splitlines() if phrase in line]
    assert hits, err
    return hits[0]


@pytest.mark.parametrize("command, src, head, extra", [
    ("orient", PAIR, "# focal: 152.0", []),
    ("strip", STRIP, "# focal: 152.0", []),
    ("bundle", BLOCK, "# focal: 152", ["--sigma-image", "0.005"]),
    ("bundle", BLOCK, "# focal: 152", ["--sigma-image", "0.005", "--control",
                                       str(SAMPLES / "bundle" / "control.csv")]),
], ids=["orient", "strip", "bundle", "bundle control"])
def test_a_focal_length_in_metres_in_the_observation_file(command, src, head, extra,
                                                           tmp_path, capsys):
    path = _edit(src, tmp_path / "obs.csv", head, "# focal: 0.152")
    line = _warned([command, path, *extra], capsys, "a focal length in metres?")
    assert "c = 0.152" in line and "e.g. 152" in line and "obs.csv" in line


@pytest.mark.parametrize("factor", [1 / 0.0098, 1e9], ids=["pixels", "coordinates near 1e11"])
@pytest.mark.parametrize("command, src, first, extra", [
    ("orient", PAIR, 1, []),
    ("strip", STRIP, 2, []),
    ("bundle", BLOCK, 2, ["--sigma-image", "0.005"]),
], ids=["orient", "strip", "bundle"])
def test_coordinates_far_outside_any_format(command, src, first, extra, factor, tmp_path,
                                            capsys):
    path = _scaled(src, tmp_path / "px.csv", factor, first)
    line = _warned([command, path, *extra], capsys, "pixel or comparator coordinates")
    assert "c = 152" in line and "px.csv" in line


def test_x_and_y_swapped_in_a_strip(tmp_path, capsys):
    path = _edit(STRIP, tmp_path / "sw.csv", "photo,point,x,y,sigma", "photo,point,y,x,sigma")
    line = _warned(["strip", path], capsys, "x and y swapped?")
    assert "sw.csv" in line and "with x and y exchanged" in line


def test_a_flying_height_in_km_on_the_strip_and_bundle_chain(tmp_path, capsys):
    """The camera file's flying height is read by every command of the raw chain."""
    raw = SAMPLES / "raw"
    cam = _edit(raw / "camera.yaml", tmp_path / "camera.yaml",
                "flying_height: 3000, terrain_height: 400",
                "flying_height: 1.77, terrain_height: 0.4")
    args = [str(raw / "obs.csv"), "--camera", cam, "--marks", str(raw / "marks.csv")]
    for command in ("orient", "strip", "refine"):
        line = _warned([command, *args], capsys, "kilometres taken for metres?")
        assert "1.77" in line and "e.g. 1770" in line


def test_the_ratio_rule_names_each_slip():
    assert "metres" in plausible.focal_ratio_warning(0.152, [[100.0]], "f", "mm")
    assert "pixel" in plausible.focal_ratio_warning(152.0, [[1e4]], "f", "mm")
    assert "same unit" in plausible.focal_ratio_warning(1e5, [[100.0]], "f", "mm")
    assert plausible.focal_ratio_warning(152.0, [[115.0]], "f", "mm") is None
    assert plausible.focal_ratio_warning(88.0, [[115.0]], "f", "mm") is None  # super-wide
    assert plausible.focal_ratio_warning(None, [[1e9]], "f") is None


SILENT = [
    ["orient", str(PAIR)],
    ["orient", str(PAIR), "--criterion", "collinearity"],
    ["strip", str(STRIP)],
    ["strip", str(SAMPLES / "strips" / "strip6-blunder.csv")],
    ["strip", str(STRIP), "--control", str(SAMPLES / "strips" / "strip6-control.csv")],
    ["bundle", str(BLOCK), "--sigma-image", "0.005"],
    ["bundle", str(BLOCK), "--sigma-image", "0.005", "--control",
     str(SAMPLES / "bundle" / "control.csv")],
    ["bundle", str(SAMPLES / "bundle" / "blunder.csv"), "--sigma-image", "0.005"],
    ["strip", str(SAMPLES / "raw" / "obs.csv"), "--camera", str(SAMPLES / "raw" / "camera.yaml"),
     "--marks", str(SAMPLES / "raw" / "marks.csv")],
]


@pytest.mark.parametrize("args", SILENT, ids=lambda a: " ".join(a[:2]).replace(str(SAMPLES), ""))
def test_the_samples_stay_silent(args, capsys):
    code, _, err = run([*args, "--format", "json"], capsys)
    assert code == 0, err
    for phrase in ALL:
        assert phrase not in err, err
