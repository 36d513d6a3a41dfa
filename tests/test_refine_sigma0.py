"""refine --sigma0 (issue 24): the a priori std of unit weight of the interior orientation
that refine --marks adjusts, as in `roorient interior`; without --marks a usage error."""

from __future__ import annotations

import json

import numpy as np
from conftest import SAMPLES, run

RAW = SAMPLES / "raw"
ARGS = ["refine", str(RAW / "obs.csv"), "--camera", str(RAW / "camera.yaml"), "--marks",
        str(RAW / "marks.csv"), "--mark-sigma", "0.2", "--format", "json"]


def _std(capsys, *extra):
    code, out, err = run([*ARGS, *extra], capsys)
    assert code == 0, err
    return np.array([[p["sx_interior"], p["sy_interior"]] for p in json.loads(out)["points"]])


def test_sigma0_scales_the_interior_std(capsys):
    one, two, s0 = _std(capsys, "--sigma0", "1"), _std(capsys, "--sigma0", "2"), _std(capsys)
    assert np.allclose(two, 2 * one, rtol=1e-9)
    assert not np.allclose(s0, one, rtol=1e-3)  # without it: the s0 of each photo


def test_sigma0_without_marks_is_a_usage_error(capsys):
    code, _, err = run(["refine", str(RAW / "obs.csv"), "--camera", str(RAW / "camera.yaml"),
                        "--sigma0", "1"], capsys)
    assert code == 2 and "--sigma0" in err and "--marks" in err
