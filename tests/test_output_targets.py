"""Issue 16 (output safety): what ``-o`` does to each kind of target, for every command.

Every node a test writes to is private, made in ``tmp_path`` (FIFOs, symlinks and, as
root, character devices 1:3 and 1:7: a private /dev/null and /dev/full).  No test points
the writer at a real system path.  ``os.stat`` before and after proves that a node was
not replaced.
"""

from __future__ import annotations

import errno
import os
import stat
import sys
import threading
from pathlib import Path

import pytest
from conftest import SAMPLES, run, write_csv

import roorient.cli.writer as writer

ROOT = os.geteuid() == 0 if hasattr(os, "geteuid") else False

#: name -> (arguments before -o, extension of the target).  One per writer of roorient.
COMMANDS = {
    "adjust": (["adjust", str(SAMPLES / "gruber6.csv"), "--format", "jsonl"], ".jsonl"),
    "adjust-summary": (["adjust", str(SAMPLES / "strip.csv"), "--summary", "--format", "json"],
                       ".json"),
    "orient": (["orient", str(SAMPLES / "orient_pair.csv"), "--format", "json"], ".json"),
    "design": (["design", "--layout", "20", "--format", "json"], ".json"),
    "design-sweep": (["design", "--sweep", "--format", "json"], ".json"),
    "simulate": (["simulate", "--seed", "5", "--layout", "12"], ".csv"),
    "plot": (["plot", str(SAMPLES / "model20.csv")], ".png"),
}


def reference(name: str, tmp_path: Path, capsys) -> bytes:
    """What the command writes to a new regular file."""
    args, ext = COMMANDS[name]
    ref = tmp_path / f"reference{ext}"
    code, _, err = run([*args, "-o", str(ref)], capsys)
    assert code == 0, err
    data = ref.read_bytes()
    ref.unlink()
    assert data
    return data


def leftovers(*folders: Path) -> list[str]:
    return sorted(p.name for f in folders for p in f.iterdir() if p.name.endswith(".tmp"))


class FifoReader:
    """A thread that reads a FIFO to its end (the writer blocks until it opens)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.data: bytes | None = None
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self) -> None:
        with open(self.path, "rb") as fh:
            self.data = fh.read()

    def result(self) -> bytes | None:
        self.thread.join(10)
        if self.thread.is_alive():  # the writer never opened it: let the reader go
            fd = os.open(self.path, os.O_WRONLY | os.O_NONBLOCK)
            os.close(fd)
            self.thread.join(10)
        return self.data


def device(tmp_path: Path, name: str, minor: int) -> Path:
    """A private character device 1:minor (3 null, 7 full); skips unless it can be used."""
    if not ROOT:
        pytest.skip("making a private device node (mknod) needs root")
    path = tmp_path / name
    os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    try:
        os.close(os.open(path, os.O_WRONLY))
    except PermissionError:
        pytest.skip("the temporary folder is on a file system mounted nodev")
    return path


# --------------------------------------------------------------- symlinks


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_writing_through_a_symlink_updates_its_target_and_the_link_stays(name, tmp_path,
                                                                         capsys):
    expected = reference(name, tmp_path, capsys)
    ext = COMMANDS[name][1]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    target = elsewhere / f"target{ext}"
    target.write_bytes(b"old")
    os.chmod(target, 0o640)
    link = tmp_path / f"link{ext}"
    link.symlink_to(os.path.join("elsewhere", target.name))  # relative, as ln -s makes it
    code, out, err = run([*COMMANDS[name][0], "-o", str(link)], capsys)
    assert code == 0 and out == "", err
    assert stat.S_ISLNK(os.lstat(link).st_mode)
    assert os.readlink(link) == os.path.join("elsewhere", target.name)
    assert target.read_bytes() == expected
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640  # the target keeps its permissions
    assert leftovers(tmp_path, elsewhere) == []


def test_a_dangling_link_is_created_at_its_target(tmp_path, capsys):
    (tmp_path / "sub").mkdir()
    link = tmp_path / "out.jsonl"
    link.symlink_to("sub/new.jsonl")
    code, _, err = run([*COMMANDS["adjust"][0], "-o", str(link)], capsys)
    assert code == 0, err
    assert link.is_symlink() and (tmp_path / "sub" / "new.jsonl").is_file()
    assert b'"status":"ok"' in (tmp_path / "sub" / "new.jsonl").read_bytes()
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(os.stat(link).st_mode) == 0o666 & ~umask
    link2 = tmp_path / "nowhere.jsonl"
    link2.symlink_to("missing/new.jsonl")
    code, _, err = run([*COMMANDS["adjust"][0], "-o", str(link2)], capsys)
    assert code == 2 and err.count("\n") == 1 and "does not exist" in err
    assert link2.is_symlink() and not (tmp_path / "missing").exists()


def test_a_symlink_loop_is_one_line(tmp_path, capsys):
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    a.symlink_to(b.name)
    b.symlink_to(a.name)
    code, out, err = run([*COMMANDS["adjust"][0], "-o", str(a)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "a.jsonl" in err
    assert a.is_symlink() and b.is_symlink() and leftovers(tmp_path) == []


def test_a_regular_target_keeps_its_permissions_and_owner(tmp_path, capsys):
    target = tmp_path / "out.jsonl"
    target.write_text("old\n")
    os.chmod(target, 0o604)
    if ROOT:
        os.chown(target, 4321, 4321)
    code, _, _ = run([*COMMANDS["adjust"][0], "-o", str(target)], capsys)
    st = os.stat(target)
    assert code == 0 and stat.S_IMODE(st.st_mode) == 0o604
    if ROOT:
        assert (st.st_uid, st.st_gid) == (4321, 4321)


# ------------------------------------------------------------ FIFOs, devices


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_fifo_receives_the_whole_output_and_stays_a_fifo(name, tmp_path, capsys):
    expected = reference(name, tmp_path, capsys)
    fifo = tmp_path / f"fifo{COMMANDS[name][1]}"
    os.mkfifo(fifo)
    before = os.stat(fifo)
    reader = FifoReader(fifo)
    code, out, err = run([*COMMANDS[name][0], "-o", str(fifo)], capsys)
    assert reader.result() == expected
    assert code == 0 and out == "", err
    after = os.lstat(fifo)
    assert stat.S_ISFIFO(after.st_mode) and after.st_ino == before.st_ino
    assert leftovers(tmp_path) == []


def test_a_failed_run_streams_into_a_fifo_as_into_stdout(tmp_path, capsys):
    """Nothing can be kept on a stream target: it gets what stdout would get."""
    from test_orient_cli import write_pair

    pair = write_pair(tmp_path / "pair.csv", n=4)
    code, stdout, _ = run(["orient", str(pair), "--format", "json"], capsys)
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    reader = FifoReader(fifo)
    code2, out, err = run(["orient", str(pair), "--format", "json", "-o", str(fifo)], capsys)
    assert code == code2 == 1 and out == ""
    assert reader.result() == stdout.encode() and b'"status":"failed"' in stdout.encode()
    assert "left unchanged" not in err


def test_a_unix_socket_receives_the_whole_output_and_stays_a_socket(tmp_path, capsys):
    import socket

    expected = reference("adjust", tmp_path, capsys)
    path = tmp_path / "s.sock"
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))
    server.listen(1)
    before = os.stat(path)
    got: list[bytes] = []

    def serve() -> None:
        conn, _ = server.accept()
        with conn:
            while block := conn.recv(65536):
                got.append(block)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    try:
        code, out, err = run([*COMMANDS["adjust"][0], "-o", str(path)], capsys)
        t.join(10)
    finally:
        server.close()
    assert code == 0 and out == "" and err == ""
    assert b"".join(got) == expected
    after = os.lstat(path)
    assert stat.S_ISSOCK(after.st_mode) and after.st_ino == before.st_ino


def test_json_into_a_fifo_stays_valid_when_a_later_input_is_unreadable(tmp_path, capsys):
    import json

    bad = write_csv(tmp_path / "abc.csv", "a,b,c\n1,2,3\n")
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    reader = FifoReader(fifo)
    code, _, err = run(["adjust", str(SAMPLES / "strip.csv"), str(bad), "--format", "json",
                        "--no-residuals", "-o", str(fifo)], capsys)
    data = reader.result()
    assert code == 2 and "abc.csv:1" in err and data is not None
    doc = json.loads(data)  # the models before the unreadable file, as a complete document
    assert [m["model"] for m in doc["models"]] == ["M01", "M02", "M03", "M04", "M05"]


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_null_device_is_written_and_stays_the_same_device(name, tmp_path, capsys):
    null = device(tmp_path, f"null{COMMANDS[name][1]}", 3)
    before = os.stat(null)
    code, out, err = run([*COMMANDS[name][0], "-o", str(null)], capsys)
    assert code == 0 and out == "" and err == ""
    after = os.lstat(null)
    assert stat.S_ISCHR(after.st_mode)
    assert (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_full_device_is_exit_2_with_one_line_and_stays_the_same_device(name, tmp_path,
                                                                        capsys):
    full = device(tmp_path, f"full{COMMANDS[name][1]}", 7)
    before = os.stat(full)
    code, out, err = run([*COMMANDS[name][0], "-o", str(full)], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and str(full) in err and "No space left on device" in err
    assert "internal error" not in err
    after = os.lstat(full)
    assert stat.S_ISCHR(after.st_mode)
    assert (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)
    assert leftovers(tmp_path) == []


def test_a_fifo_whose_reader_goes_away_is_exit_2_naming_it(tmp_path, capsys):
    fifo = tmp_path / "fifo.jsonl"
    os.mkfifo(fifo)

    def read_a_little() -> None:
        with open(fifo, "rb") as fh:
            fh.read(10)

    # more records than a pipe's buffer (64 KiB) holds, so that some write comes after the
    # reader has gone, whatever the timing
    strip = tmp_path / "strip.csv"
    assert run(["simulate", "--models", "40", "--seed", "3", "-o", str(strip)], capsys)[0] == 0
    t = threading.Thread(target=read_a_little, daemon=True)
    t.start()
    code, out, err = run(["adjust", str(strip), "-o", str(fifo)], capsys)
    t.join(10)
    assert code == 2 and out == "" and err.count("\n") == 1 and str(fifo) in err
    assert "Broken pipe" in err and stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_our_own_descriptor_is_a_stream_not_replaced(tmp_path, capsys):
    """/proc/self/fd/N (what /dev/stdout is): appended to, through its descriptor."""
    if not os.path.isdir("/proc/self/fd"):
        pytest.skip("no /proc")
    expected = reference("adjust", tmp_path, capsys)
    sink = tmp_path / "sink.jsonl"
    sink.write_bytes(b"first\n")
    before = os.stat(sink)
    fd = os.open(sink, os.O_WRONLY | os.O_APPEND)
    try:
        link = tmp_path / "stdout-like"
        link.symlink_to(f"/proc/self/fd/{fd}")
        for target in (f"/proc/self/fd/{fd}", str(link)):
            code, _, err = run([*COMMANDS["adjust"][0], "-o", target], capsys)
            assert code == 0, err
    finally:
        os.close(fd)
    assert sink.read_bytes() == b"first\n" + expected + expected
    assert os.stat(sink).st_ino == before.st_ino and link.is_symlink()
    assert leftovers(tmp_path) == []


# ------------------------------------------------------- -o onto an input


def _same_as_input_cases(tmp_path: Path) -> list[tuple[list[str], Path]]:
    from test_orient_cli import write_pair

    data = tmp_path / "data"
    data.mkdir()
    src = data / "s.csv"
    src.write_bytes((SAMPLES / "gruber6.csv").read_bytes())
    hard = tmp_path / "hard.csv"
    os.link(src, hard)
    soft = tmp_path / "soft.jsonl"
    soft.symlink_to(src)
    manifest = tmp_path / "m.yaml"
    manifest.write_text(f"models:\n  - file: {src}\n")
    layout = write_csv(tmp_path / "layout.csv", "# base: 90\npoint,x,y,z\n"
                       + "".join(f"{i},{x},{y},152\n" for i, (x, y) in
                                 enumerate([(0, 0), (90, 0), (0, 80), (90, 80), (0, -80),
                                            (90, -80)])))
    pair = write_pair(tmp_path / "pair.csv")
    picture = tmp_path / "m.png"  # plot -o wants .png or .svg: an input named so
    picture.write_bytes(src.read_bytes())
    picture_link = tmp_path / "link.png"
    picture_link.symlink_to(picture)
    record = tmp_path / "r.jsonl"
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("angle_unit: mgon\n")
    return [
        (["adjust", str(src)], src),
        (["adjust", str(src)], hard),  # a hard link to the input
        (["adjust", str(src)], soft),  # a symlink to the input
        (["adjust", str(tmp_path / "d*" / "*.csv")], hard),  # a glob that expands to it
        (["adjust", str(data)], soft),  # a folder that holds it
        (["adjust", str(manifest)], hard),  # a manifest that lists it
        (["adjust", str(manifest)], manifest),  # the manifest itself
        (["adjust", str(src), "--config", str(cfg)], cfg),  # the config file
        (["orient", str(pair)], pair),
        (["design", str(layout)], layout),
        (["simulate", str(layout)], layout),
        (["plot", str(picture)], picture),
        (["plot", str(picture)], picture_link),
        (["plot", str(record), "--coords", str(picture)], picture),
    ]


def test_an_output_that_is_an_input_is_exit_2_and_the_input_is_untouched(tmp_path, capsys):
    cases = _same_as_input_cases(tmp_path)
    for args, target in cases:
        files = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
        code, out, err = run([*args, "-o", str(target)], capsys)
        assert code == 2, (args, target, err)
        assert out == "" and err.count("\n") == 1 and "is one of the inputs" in err, err
        assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == files
        assert leftovers(tmp_path, tmp_path / "data") == []


def test_per_model_pictures_never_replace_an_input(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    src = tmp_path / "s.png"  # an input that is named like the picture of its model
    src.write_bytes(b"# base: 90\n# height: 152\n" + (SAMPLES / "gruber6.csv").read_bytes())
    before = src.read_bytes()
    code, _, err = run(["plot", str(src), "--model", "s", "--per-model", str(tmp_path)], capsys)
    assert code == 2 and "is one of the inputs" in err and err.count("\n") == 1
    assert src.read_bytes() == before


def test_the_output_is_refused_before_anything_is_read(tmp_path, capsys, monkeypatch):
    # a broken manifest: read first, it would be a YAML error, not a usage error
    manifest = tmp_path / "m.yaml"
    manifest.write_text("models: [unclosed\n")
    code, _, err = run(["adjust", str(manifest), "-o", str(manifest)], capsys)
    assert code == 2 and "is one of the inputs" in err
    assert manifest.read_text() == "models: [unclosed\n"

    def never(*a, **k):
        pytest.fail("an input was read before -o was checked")

    import roorient.cli.inputs
    import roorient.io.images
    import roorient.io.layout

    monkeypatch.setattr(roorient.io.images, "read_image_pair", never)
    monkeypatch.setattr(roorient.io.layout, "read_layout", never)
    monkeypatch.setattr(roorient.cli.inputs, "items", never)
    f = tmp_path / "in.csv"
    f.write_text("point,x,y,z\n")
    for args in (["orient", str(f)], ["design", str(f)], ["simulate", str(f)],
                 ["adjust", str(f)]):
        code, _, err = run([*args, "-o", str(f)], capsys)
        assert code == 2 and "is one of the inputs" in err, (args, err)


def test_stdin_redirected_from_the_output(tmp_path, capsys, monkeypatch):
    src = tmp_path / "s.csv"
    src.write_bytes((SAMPLES / "gruber6.csv").read_bytes())
    with open(src, encoding="utf-8") as fh:
        monkeypatch.setattr(sys, "stdin", fh)
        code, _, err = run(["adjust", "-", "-o", str(src)], capsys)
    assert code == 2 and "is one of the inputs (stdin reads it)" in err
    assert src.read_bytes() == (SAMPLES / "gruber6.csv").read_bytes()


def test_a_directory_and_per_model_onto_a_file_stay_clear_errors(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    code, _, err = run([*COMMANDS["adjust"][0], "-o", str(tmp_path)], capsys)
    assert code == 2 and err.count("\n") == 1 and "directory" in err
    folder_link = tmp_path / "dir.jsonl"
    folder_link.symlink_to(tmp_path)
    code, _, err = run([*COMMANDS["adjust"][0], "-o", str(folder_link)], capsys)
    assert code == 2 and err.count("\n") == 1 and "directory" in err
    f = tmp_path / "file"
    f.write_text("x")
    code, _, err = run(["plot", str(SAMPLES / "strip.csv"), "--per-model", str(f)], capsys)
    assert code == 2 and err.count("\n") == 1 and f.read_text() == "x"
    with pytest.raises(writer.WriteError, match="is a directory"):
        with writer.Output(tmp_path):
            pass


# ------------------------------------------------- disk full, failed replace


class _Failing:
    """A stream over a real descriptor whose write (or close) fails with ENOSPC."""

    def __init__(self, raw, at: str) -> None:
        self.raw = raw
        self.at = at

    def write(self, data):
        if self.at == "write":
            raise OSError(errno.ENOSPC, "No space left on device")
        return len(data)  # buffered: the error comes when it is flushed

    def flush(self):
        if self.at == "close":
            raise OSError(errno.ENOSPC, "No space left on device")

    def close(self):
        self.raw.close()
        if self.at == "close":
            raise OSError(errno.ENOSPC, "No space left on device")

    def __getattr__(self, name):
        return getattr(self.raw, name)


@pytest.mark.parametrize("at", ["write", "close"])
@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_full_disk_keeps_the_old_target_and_leaves_no_temporary(name, at, tmp_path, capsys,
                                                                  monkeypatch):
    real = writer.fdopen
    monkeypatch.setattr(writer, "fdopen", lambda fd, binary: _Failing(real(fd, binary), at))
    target = tmp_path / f"out{COMMANDS[name][1]}"
    target.write_bytes(b"precious\n")
    code, out, err = run([*COMMANDS[name][0], "-o", str(target)], capsys)
    assert code == 2 and out == "", err
    assert err.count("\n") == 1 and "No space left on device" in err and str(target) in err
    assert "internal error" not in err and "left as it was" in err
    assert target.read_bytes() == b"precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_when_the_final_replace_fails_the_target_is_written_in_place(tmp_path, capsys,
                                                                    monkeypatch):
    """A bind-mounted single file (docker -v ./out.json:/out.json): rename gives EBUSY."""
    expected = reference("adjust", tmp_path, capsys)
    target = tmp_path / "out.jsonl"
    target.write_bytes(b"x" * (len(expected) + 1000))  # longer: the rest must go
    os.chmod(target, 0o640)
    before = os.stat(target)

    def busy(src, dst):
        raise OSError(errno.EBUSY, "Device or resource busy")

    monkeypatch.setattr(os, "replace", busy)
    code, _, err = run([*COMMANDS["adjust"][0], "-o", str(target)], capsys)
    assert code == 0 and err == ""
    assert target.read_bytes() == expected
    after = os.stat(target)
    assert after.st_ino == before.st_ino and stat.S_IMODE(after.st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_when_the_target_can_be_neither_replaced_nor_written_one_line(tmp_path, capsys,
                                                                     monkeypatch):
    """chattr +i: rename and open both fail with EPERM."""
    target = tmp_path / "out.jsonl"
    target.write_bytes(b"precious\n")
    real_open = os.open

    def immutable_replace(src, dst):
        raise OSError(errno.EPERM, "Operation not permitted")

    def immutable_open(path, flags, *a, **k):
        if os.fspath(path) == target_name:
            raise OSError(errno.EPERM, "Operation not permitted")
        return real_open(path, flags, *a, **k)

    target_name = os.path.realpath(target)

    monkeypatch.setattr(os, "replace", immutable_replace)
    monkeypatch.setattr(os, "open", immutable_open)
    code, out, err = run([*COMMANDS["adjust"][0], "-o", str(target)], capsys)
    monkeypatch.undo()
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "Operation not permitted" in err and str(target) in err and "internal" not in err
    assert target.read_bytes() == b"precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_stdout_on_a_full_device_is_exit_2(tmp_path):
    import subprocess

    full = device(tmp_path, "full", 7)
    with open(full, "w") as fh:
        r = subprocess.run([sys.executable, "-m", "roorient", "adjust",
                            str(SAMPLES / "strip.csv")], stdout=fh, stderr=subprocess.PIPE,
                           text=True, check=False)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "stdout: cannot write: No space left on device" in r.stderr


# ------------------------------------------------ the failure rule (F2)


def _failing_runs(tmp_path: Path) -> dict[str, list[str]]:
    from test_corpus import CORPUS
    from test_orient_cli import write_pair

    line = write_csv(tmp_path / "line.csv", "# base: 90\npoint,x,y,z\n"
                     + "".join(f"{i},{10 * i},0,152\n" for i in range(6)))
    bad_plot = write_csv(tmp_path / "bad.csv", "# base: 90\n# height: 152\npoint,x,y,py\n"
                         "1,0,0,x\n")
    return {
        "adjust": ["adjust", str(CORPUS / "too_few_points.csv")],
        "adjust-summary": ["adjust", str(CORPUS / "too_few_points.csv"), "--summary"],
        "orient": ["orient", str(write_pair(tmp_path / "pair.csv", n=4))],
        "design": ["design", str(line), "--format", "json"],
        "plot": ["plot", str(bad_plot)],
    }


@pytest.mark.parametrize("name", ["adjust", "adjust-summary", "orient", "design", "plot"])
def test_nothing_succeeded_keeps_the_old_target_and_says_so(name, tmp_path, capsys):
    args = _failing_runs(tmp_path)[name]
    ext = ".png" if name == "plot" else ".json"
    target = tmp_path / f"out{ext}"
    target.write_bytes(b"precious\n")
    code, out, err = run([*args, "-o", str(target)], capsys)
    assert code == 1 and out == ""
    assert target.read_bytes() == b"precious\n"
    assert "left unchanged" in err or name == "plot"
    new = tmp_path / f"new{ext}"
    code, _, err = run([*args, "-o", str(new)], capsys)
    assert code == 1 and not new.exists()
    assert "not written" in err or name == "plot"
    assert leftovers(tmp_path) == []


def test_orient_replaces_the_target_when_the_pair_is_oriented(tmp_path, capsys):
    target = tmp_path / "out.json"
    target.write_text("old\n")
    code, _, _ = run([*COMMANDS["orient"][0], "-o", str(target)], capsys)
    assert code == 0 and b'"status":"ok"' in target.read_bytes()


# --------------------------------------------------------- signals (F7)


@pytest.mark.parametrize("signame, code", [("SIGTERM", 143), ("SIGHUP", 129)])
def test_sigterm_and_sighup_remove_the_temporary_and_keep_the_target(signame, code, tmp_path,
                                                                     capsys, monkeypatch):
    import signal

    import roorient.adjustment.stream

    sig = getattr(signal, signame)
    real = roorient.adjustment.stream.adjust_chunks

    def killed(*a, **k):
        it = real(*a, **k)
        yield next(it)
        os.kill(os.getpid(), sig)
        yield from it

    monkeypatch.setattr(roorient.adjustment.stream, "adjust_chunks", killed)
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    before = signal.getsignal(sig)
    rc, _, err = run(["adjust", str(SAMPLES / "strip.csv"), str(SAMPLES / "gruber6.csv"),
                      "-o", str(target)], capsys)
    assert rc == code and err == f"roorient: error: terminated by {signame}\n"
    assert target.read_text() == "precious\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.jsonl"]
    assert signal.getsignal(sig) == before  # the handler is only ours while we run


def test_an_ignored_sighup_stays_ignored(tmp_path, capsys, monkeypatch):
    """nohup: SIGHUP is ignored before roorient starts, and stays so."""
    import signal

    import roorient.adjustment.stream

    real = roorient.adjustment.stream.adjust_chunks

    def hung_up(*a, **k):
        it = real(*a, **k)
        yield next(it)
        os.kill(os.getpid(), signal.SIGHUP)
        yield from it

    monkeypatch.setattr(roorient.adjustment.stream, "adjust_chunks", hung_up)
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        target = tmp_path / "out.jsonl"
        rc, _, err = run(["adjust", str(SAMPLES / "strip.csv"), str(SAMPLES / "gruber6.csv"),
                          "-o", str(target)], capsys)
    finally:
        signal.signal(signal.SIGHUP, old)
    assert rc == 0 and err == "" and len(target.read_text().splitlines()) == 6


def test_sigterm_in_a_real_run(tmp_path):
    """A subprocess killed while writing: exit 143, one line, the target kept, no temporary."""
    import signal
    import subprocess
    import time

    from roorient.cli.main import main

    strip = tmp_path / "strip.csv"
    with pytest.raises(SystemExit):
        main(["simulate", "--models", "8000", "--seed", "3", "-o", str(strip)])
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    proc = subprocess.Popen([sys.executable, "-m", "roorient", "adjust", str(strip), "-o",
                             str(target)], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not leftovers(tmp_path) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.01)
    if proc.poll() is not None:
        pytest.skip("the run ended before it could be terminated")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143 and err == "roorient: error: terminated by SIGTERM\n"
    assert target.read_text() == "precious\n" and leftovers(tmp_path) == []


# ---------------------------------------- closed standard streams, | head (F12, F13)


def _shell(command: str) -> tuple[int, str]:
    import shlex
    import subprocess

    py = shlex.quote(sys.executable)
    r = subprocess.run(["bash", "-c", command.replace("ROORIENT", f"{py} -m roorient")],
                       capture_output=True, text=True, check=False)
    return r.returncode, r.stderr


def test_closed_standard_streams_are_never_exit_70(tmp_path):
    src = SAMPLES / "gruber6.csv"
    out = tmp_path / "out.jsonl"
    code, err = _shell(f"ROORIENT adjust {src} -o {out} >&-")
    assert code == 0 and err == "" and b'"status":"ok"' in out.read_bytes()
    code, err = _shell(f"ROORIENT adjust {src} -o {out} 2>&-")
    assert code == 0
    code, err = _shell(f"set -o pipefail; ROORIENT adjust {src} 2>&- | wc -l")
    assert code == 0
    code, err = _shell(f"ROORIENT adjust {src} -o {out} <&-")
    assert code == 0
    code, err = _shell(f"ROORIENT adjust {src} >&-")
    assert code == 2 and err == "roorient: error: stdout is closed; expected -o FILE, or an " \
                                "open stdout\n"
    code, err = _shell("ROORIENT adjust - <&-")
    assert code == 2 and err.count("\n") == 1 and "<stdin>" in err
    code, err = _shell(f"ROORIENT adjust {src} >&- 2>&-")
    assert code == 2


def test_a_closed_pipe_is_exit_0_not_1(tmp_path):
    from roorient.cli.main import main

    strip = tmp_path / "strip.csv"
    with pytest.raises(SystemExit):
        main(["simulate", "--models", "300", "--seed", "3", "-o", str(strip)])
    for fmt in ("jsonl", "json", "csv", "table"):
        code, err = _shell(f"set -o pipefail; ROORIENT adjust {strip} --format {fmt} "
                           "| head -1 > /dev/null")
        assert code == 0 and err == "", (fmt, err)


def test_a_closed_pipe_met_by_click_echo_is_exit_0(tmp_path, capsys, monkeypatch):
    """plot --per-model lists the pictures with click.echo; click makes EPIPE exit 1."""
    pytest.importorskip("matplotlib")
    import click

    real = click.echo

    def closed(message=None, *a, err=False, **k):
        if err:
            return real(message, *a, err=err, **k)
        raise OSError(errno.EPIPE, "Broken pipe")

    monkeypatch.setattr(sys, "stdout", sys.stdout)  # click replaces it: restored afterwards
    monkeypatch.setattr(click, "echo", closed)
    code, _, err = run(["plot", str(SAMPLES / "gruber6.csv"), "--per-model",
                        str(tmp_path / "pics")], capsys)
    assert code == 0 and err == ""
    assert [p.name for p in (tmp_path / "pics").iterdir()] == ["gruber6.png"]


# ------------------------------------------------------ the writer as an API


def test_output_api_discard_keep_and_atomic(tmp_path, capsys):
    import click

    from roorient.cli.output import Output  # where the other commands import it from

    target = tmp_path / "out.txt"
    target.write_text("old\n")
    ctx = Output(target)
    with ctx as out:
        out.write("new\n")
        assert ctx.atomic
        ctx.discard = True
    assert target.read_text() == "old\n" and leftovers(tmp_path) == []
    assert capsys.readouterr().err == (f"roorient: error: nothing succeeded; {target} left "
                                       "unchanged\n")
    ctx = Output(tmp_path / "new.bin", binary=True)
    with ctx as out:
        out.write(b"\x00\x01")
        ctx.keep("the pair was not oriented")
    assert not (tmp_path / "new.bin").exists()
    assert "the pair was not oriented; " in capsys.readouterr().err
    with Output(target, binary=True) as out:
        out.write(b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    with Output(None) as out:
        out.write("to stdout\n")
    assert capsys.readouterr().out == "to stdout\n"
    with pytest.raises(click.UsageError, match="is one of the inputs"):
        Output(target, inputs=[str(target)])
    with pytest.raises(KeyError):
        with Output(target) as out:
            out.write("half")
            raise KeyError("a bug in the middle")
    assert target.read_bytes() == b"\x00\x01" and leftovers(tmp_path) == []
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    reader = FifoReader(fifo)
    ctx = Output(fifo)
    with ctx as out:
        out.write("streamed\n")
        assert not ctx.atomic
        ctx.discard = True  # nothing can be kept on a stream: it has been written
    assert reader.result() == b"streamed\n" and capsys.readouterr().err == ""
