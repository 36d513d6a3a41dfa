"""M5 (issue 21): a run in which a photo, model or point failed exits 1 even when its
stdout closes early (``| head -1``); only a run with nothing failed before the pipe closed
exits 0.  The reader here takes one line and closes the pipe while roorient still has
far more than a pipe's buffer to write, so the closed pipe is met every time."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import SAMPLES


def _head_1(args: list[str]) -> tuple[int, str, str]:
    """Run roorient, read one line of its stdout, close the pipe; (exit code, line, stderr)."""
    proc = subprocess.Popen([sys.executable, "-m", "roorient", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    line = proc.stdout.readline().decode()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    return proc.wait(timeout=300), line, err


def _marks(tmp_path, bad: bool):
    """Photo L (first) with a NaN mark when ``bad``, then 200 sound copies of photo R
    (about 900 kB of JSON lines)."""
    rows = (SAMPLES / "raw" / "marks.csv").read_text().splitlines()
    left = [r for r in rows if r.startswith("L,")]
    right = [r for r in rows if r.startswith("R,")]
    if bad:
        left[0] = "L,1,nan,5479.25"
    out = [rows[0], *left]
    for k in range(200):
        out += [r.replace("R,", f"R{k},", 1) for r in right]
    f = tmp_path / ("m_nan.csv" if bad else "m.csv")
    f.write_text("\n".join(out) + "\n")
    return f


@pytest.mark.parametrize("bad", [True, False])
def test_interior_exits_1_when_a_photo_failed_before_the_pipe_closed(tmp_path, bad):
    marks = _marks(tmp_path, bad)
    code, line, err = _head_1(["interior", str(marks), "--camera",
                               str(SAMPLES / "raw" / "camera.yaml"), "--format", "jsonl"])
    assert line.startswith("{")
    if bad:
        assert "photo 'L'" in err and code == 1, err
    else:
        assert code == 0, err
    assert "Traceback" not in err


def test_adjust_exits_1_when_a_model_failed_before_the_pipe_closed(tmp_path):
    text = (SAMPLES / "strip.csv").read_text().splitlines()
    head = [ln for ln in text if ln.startswith("#") or ln.startswith("model")]
    rows = [ln for ln in text if ln and not ln.startswith(("#", "model"))]
    body = [rows[0].replace("0.000000", "x", 1)]  # M01 fails: a bad number
    for k in range(150):
        body += [r.replace("M0", f"K{k:03d}M0", 1) for r in rows[1:]]
    f = tmp_path / "many.csv"
    f.write_text("\n".join(head + body) + "\n")
    code, _, err = _head_1(["adjust", str(f), "--format", "jsonl"])
    assert "model 'M01' failed" in err and code == 1, err
    f.write_text("\n".join(head + body[1:]) + "\n")  # nothing fails: a closed pipe is exit 0
    code, _, err = _head_1(["adjust", str(f), "--format", "jsonl"])
    assert code == 0, err
