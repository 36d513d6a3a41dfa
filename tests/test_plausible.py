"""Plausibility warnings for unit slips (issue 24, roorient/plausible.py): each slip gets
a warning naming it, and the samples get none."""

from __future__ import annotations

import pytest
from conftest import SAMPLES, run

RAW = SAMPLES / "raw"
#: the phrases of the plausibility warnings
PHRASES = ("a focal length in metres?", "kilometres taken for metres?",
           "far outside the camera's format", "x and y swapped?")


def _camera(tmp_path, old: str, new: str):
    text = (RAW / "camera.yaml").read_text()
    assert old in text
    path = tmp_path / "camera.yaml"
    path.write_text(text.replace(old, new))
    return path


def _swap(src, dst):
    out = []
    for line in src.read_text().splitlines():
        if line[:1].isalnum() and not line.startswith("point"):
            f = line.split(",")
            f[1], f[2], f[3], f[4] = f[2], f[1], f[4], f[3]
            line = ",".join(f)
        out.append(line)
    dst.write_text("\n".join(out) + "\n")
    return dst


def test_refine_on_pixels_without_marks_warns(capsys):
    """The issue's case: refine on pixel coordinates without --marks gave dx_radial =
    26 897 mm with exit 0 and no word."""
    code, _, err = run(["refine", str(RAW / "obs.csv"), "--camera", str(RAW / "camera.yaml"),
                        "--format", "json"], capsys)
    assert code == 0
    assert "far outside the camera's format" in err and "give --marks" in err


def test_focal_in_metres_in_a_camera_file_is_refused_with_the_hint(tmp_path, capsys):
    """A camera file's focal of 0.1521 is outside the camera's plausible range (1-2000 mm,
    io/camera.check_ranges): refused, exit 2, with the likely slip named."""
    cam = _camera(tmp_path, "focal: 152.1 ", "focal: 0.1521 ")
    code, _, err = run(["interior", str(RAW / "marks.csv"), "--camera", str(cam), "--format",
                        "json"], capsys)
    assert code == 2 and "in metres? 0.1521 m is 152.1 mm" in err


def test_flying_height_in_km_warns(tmp_path, capsys):
    cam = _camera(tmp_path, "flying_height: 3000, terrain_height: 400",
                  "flying_height: 1.77, terrain_height: 0.4")
    code, _, err = run(["refine", str(RAW / "obs.csv"), "--camera", str(cam), "--marks",
                        str(RAW / "marks.csv"), "--format", "json"], capsys)
    assert code == 0 and "kilometres taken for metres?" in err and "1770" in err


@pytest.mark.parametrize("sample", ["orient_pair.csv", "orient_pair_calgary.csv"])
def test_x_and_y_swapped_warns(sample, tmp_path, capsys):
    f = _swap(SAMPLES / sample, tmp_path / "swapped.csv")
    code, _, err = run(["orient", str(f), "--format", "json"], capsys)
    assert "x and y swapped?" in err and "with x and y exchanged" in err


def test_library_functions_name_the_slip():
    from roorient import plausible
    from roorient.io.camera import read_camera

    cam = read_camera(str(RAW / "camera.yaml"))
    assert plausible.camera_warnings(cam) == []
    assert plausible.format_warning([0.0, 100.0], [0.0, -100.0], cam, "f", "") is None
    assert "far outside" in (plausible.format_warning([5000.0], [12.0], cam, "f", "") or "")


SILENT = [
    ["refine", str(RAW / "obs.csv"), "--camera", str(RAW / "camera.yaml"), "--marks",
     str(RAW / "marks.csv"), "--format", "json"],
    ["interior", str(RAW / "marks.csv"), "--camera", str(RAW / "camera.yaml"), "--format",
     "json"],
    ["orient", str(RAW / "obs.csv"), "--camera", str(RAW / "camera.yaml"), "--marks",
     str(RAW / "marks.csv"), "--format", "json"],
    ["orient", str(SAMPLES / "orient_pair.csv"), "--format", "json"],
    ["orient", str(SAMPLES / "orient_pair_calgary.csv"), "--format", "json"],
    ["orient", str(SAMPLES / "orient_pair_mismatch.csv"), "--format", "json"],
    ["strip", str(SAMPLES / "strips" / "strip6.csv"), "--format", "json"],
]


@pytest.mark.parametrize("args", SILENT, ids=lambda a: " ".join(a[:2]).replace(str(SAMPLES), ""))
def test_the_samples_stay_silent(args, capsys):
    code, _, err = run(args, capsys)
    assert code == 0, err
    for phrase in PHRASES:
        assert phrase not in err
