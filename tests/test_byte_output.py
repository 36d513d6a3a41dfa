"""Issue 15: JSON Lines records go to the bytes under the text file (no text-layer
detour); a write error there is still one line naming the target, and the old file is
kept."""

from __future__ import annotations

import errno
import io

from conftest import SAMPLES, run

from roorient.cli import writer


class _FullDisk(io.RawIOBase):
    def writable(self):
        return True

    def write(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")


def test_byte_path_write_error_keeps_the_old_target(tmp_path, capsys, monkeypatch):
    def fdopen(fd, binary):
        import os
        os.close(fd)
        raw = io.BufferedWriter(_FullDisk(), buffer_size=16)
        return raw if binary else io.TextIOWrapper(raw, encoding="utf-8", newline="\n")

    monkeypatch.setattr(writer, "fdopen", fdopen)
    target = tmp_path / "out.jsonl"
    target.write_bytes(b"precious\n")
    code, out, err = run(["adjust", str(SAMPLES / "strip.csv"), "--format", "jsonl", "-o",
                          str(target)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert "No space left on device" in err and str(target) in err
    assert target.read_bytes() == b"precious\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.jsonl"]


def test_byte_path_writes_what_the_text_path_wrote(tmp_path, capsys):
    """-o FILE (bytes under the text file) and stdout (captured text) hold the same text."""
    target = tmp_path / "out.jsonl"
    code, _, err = run(["adjust", str(SAMPLES / "strip.csv"), "--format", "jsonl", "-o",
                        str(target)], capsys)
    assert code == 0, err
    code, out, _ = run(["adjust", str(SAMPLES / "strip.csv"), "--format", "jsonl"], capsys)
    assert code == 0 and target.read_text(encoding="utf-8") == out and out.count("\n") == 5
