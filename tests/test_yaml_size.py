"""M4 (issue 21): a YAML file (camera file, config, strip manifest) over 4 MiB is refused
before it is parsed, in one line with exit code 2 (a 100 MB camera file used to take
about 100 s and 500 MB before its error)."""

from __future__ import annotations

import pytest
from conftest import SAMPLES, run

from roorient.io.yaml_guard import MAX_BYTES


def _sparse(path, head: bytes, size: int):
    """A file of ``size`` bytes that starts with ``head`` (the rest NUL, written sparsely)."""
    with open(path, "wb") as fh:
        fh.write(head)
        fh.truncate(size)
    return path


@pytest.mark.parametrize("size", [MAX_BYTES + 1, 100 << 20])
def test_a_camera_file_over_the_limit_is_refused_unparsed(tmp_path, capsys, size):
    cam = _sparse(tmp_path / "camera.yaml", b"focal: 152.1\n", size)
    code, out, err = run(["refine", str(SAMPLES / "raw" / "obs.csv"), "--camera", str(cam)],
                         capsys)
    assert code == 2 and out == ""
    assert err == (f"roorient: error: {cam}: the file is {size} bytes; expected a YAML file of "
                   f"at most {MAX_BYTES} bytes (4 MiB)\n")


def test_a_config_and_a_manifest_over_the_limit_are_refused(tmp_path, capsys):
    cfg = _sparse(tmp_path / "cfg.yaml", b"alpha: 0.001\n", MAX_BYTES + 1)
    code, _, err = run(["adjust", str(SAMPLES / "strip.csv"), "--config", str(cfg)], capsys)
    assert code == 2 and f"{cfg}: the file is {MAX_BYTES + 1} bytes" in err
    assert len(err.strip().splitlines()) == 1
    man = _sparse(tmp_path / "m.yaml", b"models: []\n", MAX_BYTES + 1)
    code, _, err = run(["adjust", str(man)], capsys)
    assert code == 2 and f"{man}: the file is {MAX_BYTES + 1} bytes" in err


def test_a_yaml_file_at_the_limit_is_read(tmp_path, capsys, monkeypatch):
    """The limit refuses only what is over it: a camera file padded with a comment to
    exactly the limit still reads, one byte more does not (a limit of 64 kB here: PyYAML
    would take seconds over a 4 MiB comment)."""
    import roorient.io.yaml_guard as guard

    limit = 64 << 10
    monkeypatch.setattr(guard, "MAX_BYTES", limit)
    text = (SAMPLES / "raw" / "camera.yaml").read_bytes()
    cam = tmp_path / "camera.yaml"
    args = ["refine", str(SAMPLES / "raw" / "obs.csv"), "--camera", str(cam), "--format", "csv"]
    for size, want in ((limit, 0), (limit + 1, 2)):
        cam.write_bytes(text + b"#" + b"x" * (size - len(text) - 2) + b"\n")
        assert cam.stat().st_size == size
        code, _, err = run(args, capsys)
        assert code == want, err
    assert f"at most {limit} bytes (0.0625 MiB)" in err
