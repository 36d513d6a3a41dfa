"""Issue 12 item 3: the default tables fit 80 columns and cut no number."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

CASES = [
    ["adjust", "samples/model20.csv", "--format", "table"],
    ["adjust", "samples/gruber6.csv", "samples/blunder20.csv", "--format", "table"],
    ["adjust", "samples/blunder20.csv", "--snoop", "--sigma0", "1", "--format", "table"],
    ["adjust", "samples/strip.csv", "--format", "table", "--angle-unit", "gon"],
]


def run80(args, columns="80", cwd=None):
    env = dict(os.environ, COLUMNS=columns)
    env.pop("ROORIENT_CONFIG", None)
    proc = subprocess.run([sys.executable, "-m", "roorient", *args], capture_output=True,
                          text=True, env=env, cwd=cwd)
    return proc


@pytest.mark.parametrize("args", CASES, ids=[" ".join(a[:2]) for a in CASES])
def test_default_table_fits_80_columns(args):
    proc = run80(args)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines
    for line in lines:
        assert len(line) <= 80, line
        assert "…" not in line, line


def test_default_table_is_compact_and_verbose_adds_the_expert_sections():
    short = run80(CASES[0]).stdout
    assert len(short.splitlines()) < 45
    assert "corrections to set on the right projector" in short
    assert "verdict:" in short and "rms v" in short and "max |v|" in short
    assert "v [µm]" in short and "σ [µm]" in short
    assert "about the centre" not in short and "correlation" not in short
    header = [line for line in short.splitlines() if "┃" in line]
    assert all(" t " not in h.replace("┃", " ") + " " for h in header)
    long = run80([*CASES[0], "-v"]).stdout
    for part in ("about the centre", "correlation", "cofactor Q", "MDB effect",
                 "single tests", "rotation centre"):
        assert part in long
    # exactly one column named t (the externally studentized residual, verbose only)
    names = [c.strip() for h in long.splitlines() if "┃" in h for c in h.split("┃")]
    assert names.count("t") == 1
    assert "e-18" not in long and "e-19" not in long  # noise prints as 0


ORIENT = [["orient", "samples/orient_pair.csv", "--format", "table"],
          ["orient", "samples/orient_pair.csv", "--bx", "92", "--angle-unit", "deg",
           "--format", "table"]]


@pytest.mark.parametrize("args", ORIENT, ids=["orient", "orient deg"])
def test_orient_table_fits_80_columns(args):
    proc = run80(args)
    assert proc.returncode == 0, proc.stderr
    for line in proc.stdout.splitlines():
        assert len(line) <= 80 and "…" not in line, line


def test_orient_table_shows_the_failed_test_and_the_outlier(tmp_path):
    """Issue 12 item 4: what the JSON holds (global test failed, P04 an outlier) the
    table shows too."""
    import json

    lines = []
    for line in open("samples/orient_pair.csv", encoding="utf-8").read().splitlines():
        if line.startswith("P04,"):
            f = line.split(",")
            f[4] = f"{float(f[4]) + 0.05:.4f}"  # 10 sigma on y2 of P04
            line = ",".join(f)
        lines.append(line)
    path = tmp_path / "pair.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    rec = json.loads(run80(["orient", str(path), "--sigma0", "1", "--format", "json"]).stdout)
    adj = rec["adjustment"]
    assert adj["global_test"]["passed"] is False
    outliers = [r["point"] for r in adj["residuals"] if r["outlier"]]
    assert "P04" in outliers and adj["verdict"]["point"] == "P04"
    table = run80(["orient", str(path), "--sigma0", "1", "--format", "table"]).stdout
    head = "\n".join(table.splitlines()[:8])
    assert "global test FAILED" in head
    assert "verdict: blunder suspected at P04" in head and "--snoop" not in head
    assert "outliers: " + ", ".join(outliers[:1]) in head
    for p in outliers:
        assert p in head
    clean = run80(["orient", "samples/orient_pair.csv", "--sigma0", "1", "--format",
                   "table"]).stdout
    assert "global test passed" in clean and "outliers: none" in clean


DESIGN = [["design", "--format", "table"],
          ["design", "--layout", "20", "--case", "M", "--sigma0", "0.003", "--angle-unit",
           "mgon", "--format", "table"],
          ["design", "--optimize", "12", "--sigma0", "0.003", "--format", "table"],
          ["design", "--d", "40", "--e", "30", "--d-prime", "20", "--e-prime", "15", "--b",
           "90", "--k", "80", "--z", "152", "--format", "table"]]


@pytest.mark.parametrize("args", DESIGN, ids=["design", "design M", "optimize", "explicit"])
def test_design_table_fits_80_columns(args):
    proc = run80(args)
    assert proc.returncode == 0, proc.stderr
    for line in proc.stdout.splitlines():
        assert len(line) <= 80 and "…" not in line, line


#: every sample through every table (issue 12: COLUMNS=80 holds on all samples)
ALL_SAMPLES = [
    ["adjust", "samples/gruber6.csv", "--format", "table"],
    ["adjust", "samples/blunder20.csv", "--format", "table", "--angle-unit", "mgon"],
    ["adjust", "samples/strip-manifest.yaml", "--format", "table"],
    ["adjust", "samples/model20.csv", "--sigma0", "1", "--robust", "huber", "--format",
     "table"],
    ["orient", "samples/orient_pair_calgary.csv", "--format", "table"],
    ["orient", "samples/orient_pair_calgary.csv", "--bx", "92", "--criterion", "coplanarity",
     "--angle-unit", "deg", "--format", "table"],
    ["orient", "samples/orient_pair_calgary.csv", "--criterion", "collinearity", "--format",
     "table"],
    ["orient", "samples/orient_pair_mismatch.csv", "--robust", "huber", "--format", "table"],
    # every point an outlier (sigma0 of mm with a sigma column): the list wraps
    ["orient", "samples/orient_pair.csv", "--sigma0", "0.003", "--format", "table"],
    ["design", "samples/model20.csv", "--sigma0", "0.003", "--format", "table"],
    ["adjust", "samples/strip.csv", "--summary", "--format", "table"],
    ["adjust", "samples/strip.csv", "--summary", "--format", "table", "--angle-unit", "cc"],
]


@pytest.mark.parametrize("args", ALL_SAMPLES, ids=[" ".join(a[:2]) + f" {i}"
                                                   for i, a in enumerate(ALL_SAMPLES)])
def test_every_sample_table_fits_80_columns(args):
    proc = run80(args)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip()
    for line in proc.stdout.splitlines():
        assert len(line) <= 80 and "…" not in line, line


def test_units_in_brackets_are_printed(tmp_path):
    """rich took '[mm]' and '[mgon]' for markup and printed nothing: every header and
    label with a unit goes through report_format.show_id."""
    f = tmp_path / "m.csv"
    f.write_text("# base: 0.09\n# unit: m\npoint,x,y,z,py\n[bold]a,0,0,0.15,0.00001\n"
                 "b,0.09,0,0.15,0.00002\nc,0,0.08,0.15,0.00001\nd,0.09,0.08,0.15,0.00003\n"
                 "e,0,-0.08,0.15,0\nf,0.09,-0.08,0.15,0.00001\ng,0.045,0,0.15,0.00002\n")
    out = run80(["adjust", str(f), "--format", "table"]).stdout
    assert "v [mm]" in out and "[bold]a " in out
    out = run80(["adjust", str(f), "--format", "table", "-v", "--angle-unit", "mgon"],
                "200").stdout
    for label in ("v [m]", "blunder [m]", "MDB [m]", "dκ [mgon]"):
        assert label in out, label
    out = run80(["adjust", "samples/strip.csv", "--summary", "--format", "table",
                 "--angle-unit", "mgon"], "200").stdout
    assert "angles in mgon" in out and "dκ" in out
    out = run80(["orient", "samples/orient_pair_calgary.csv", "--criterion", "coplanarity",
                 "--format", "table"]).stdout
    assert "p_y [µm]" in out and "f [mm^3]" in out and "[mm^3 (the coplanarity" in out


def test_readme_shows_the_quick_start_output_as_printed():
    """The README's Quick start command prints exactly the report under 'What it prints':
    the whole of it (no '...'), character for character but the trailing spaces."""
    from pathlib import Path

    from test_docs import blocks

    readme = Path(__file__).resolve().parent.parent / "README.md"
    got = blocks(readme)
    quick = next(b for b in got if b.lang == "sh").body[0]
    shown = next(b for b in got if b.lang == "console")
    command = shown.body[0]
    assert command.startswith("$ roorient ") and quick.endswith(command[2:])
    quoted = shown.body[1:]
    assert "..." not in [q.strip() for q in quoted]
    printed = [p.rstrip() for p in run80(command[len("$ roorient "):].split()).stdout
               .splitlines()]
    while printed and not printed[-1]:  # the blank line that ends a report
        printed.pop()
    assert [q.rstrip() for q in quoted] == printed


#: issue 24: every default table of the newer commands, with -v and with warnings
NEWER = [
    ["adjust", "samples/model20.csv", "-v", "--format", "table"],
    ["adjust", "samples/blunder20.csv", "-v", "--snoop", "--sigma0", "1", "--format", "table"],
    ["adjust", "samples/strip-manifest.yaml", "--summary", "--format", "table"],
    ["orient", "samples/orient_pair_mismatch.csv", "--format", "table"],
    ["orient", "samples/orient_pair_calgary.csv", "--criterion", "collinearity", "--format",
     "table"],
    ["orient", "samples/raw/obs.csv", "--camera", "samples/raw/camera.yaml", "--marks",
     "samples/raw/marks.csv", "--format", "table"],
    ["interior", "samples/raw/marks.csv", "--camera", "samples/raw/camera.yaml", "--format",
     "table"],
    ["refine", "samples/raw/obs.csv", "--camera", "samples/raw/camera.yaml", "--marks",
     "samples/raw/marks.csv", "--format", "table"],
    ["refine", "samples/raw/obs.csv", "--camera", "samples/raw/camera.yaml", "--marks",
     "samples/raw/marks.csv", "-v", "--format", "table"],
    ["strip", "samples/strips/strip6.csv", "--format", "table"],
    ["strip", "samples/strips/strip6-blunder.csv", "--snoop", "--format", "table"],
    ["strip", "samples/strips/strip6.csv", "--control", "samples/strips/strip6-control.csv",
     "--sigma0", "1", "--format", "table"],
    ["design", "--strip", "6", "--layout", "20", "--sigma0", "0.005", "--format", "table"],
    ["design", "--strip", "6", "--format", "table"],
    ["simulate", "--layout", "20", "--seed", "1"],
]


def _natural(args, tmp_path=None):
    """The output at 300 columns (nothing wrapped or squeezed) and at 80."""
    return run80(args, "300"), run80(args, "80")


@pytest.mark.parametrize("args", NEWER, ids=[" ".join(a[:3]) + f" {i}"
                                             for i, a in enumerate(NEWER)])
def test_newer_tables_fit_80_columns_unwrapped(args):
    """No line over 80 columns, no cut number, and the same text at 300 columns as at 80:
    nothing fits only because rich wrapped or squeezed it."""
    wide, narrow = _natural(args)
    assert wide.returncode == 0, wide.stderr
    lines = wide.stdout.splitlines()
    assert lines
    for line in lines:
        assert len(line) <= 80 and "…" not in line, line
    assert narrow.stdout == wide.stdout


def test_absolute_table_fits_80_columns(tmp_path):
    import shutil

    pair = tmp_path / "pair.json"
    assert run80(["orient", "samples/orient_pair.csv", "--bx", "92", "--format", "json", "-o",
                  str(pair)]).returncode == 0
    shutil.copy("samples/strips/orient_pair-control.csv", tmp_path / "control.csv")
    for extra in ([], ["--sigma0", "1"]):
        args = ["absolute", "pair.json", "--control", "control.csv", *extra, "--format", "table"]
        wide, narrow = run80(args, "300", tmp_path), run80(args, "80", tmp_path)
        assert wide.returncode == 0, wide.stderr
        for line in wide.stdout.splitlines():
            assert len(line) <= 80 and "…" not in line, line
        assert narrow.stdout == wide.stdout


def test_strip_photo_table_is_two_blocks_position_then_angles():
    out = run80(["strip", "samples/strips/strip6.csv", "--format", "table"]).stdout
    heads = [[c.strip() for c in ln.split("┃")] for ln in out.splitlines() if "┃" in ln]
    assert ["photo", "X", "Y", "Z", "sX", "sY", "sZ"] in heads
    assert ["photo", "ω", "φ", "κ", "sω", "sφ", "sκ"] in heads


def test_print_table_splits_into_blocks_and_keeps_every_cell():
    """The blocks of a table too wide: the key column repeated, every cell printed whole."""
    import io

    from rich.console import Console

    from roorient.cli.columns import print_table

    buf = io.StringIO()
    con = Console(file=buf, width=80, no_color=True, color_system=None)
    cols = [("id", "left"), *((f"c{i}", "right") for i in range(12))]
    rows = [[f"r{j}", *(f"{(i + 1) * 1.234567e-3 * (j + 1):.6e}" for i in range(12))]
            for j in range(3)]
    print_table(con, cols, rows, groups=[[1, 2, 3], [4, 5, 6], [7, 8, 9], [10, 11, 12]])
    text = buf.getvalue()
    assert all(len(ln) <= 80 for ln in text.splitlines())
    for row in rows:
        for cell in row[1:]:
            assert cell in text
    heads = [[c.strip() for c in ln.split("┃")] for ln in text.splitlines() if "┃" in ln]
    assert len(heads) > 1 and all(h[0] == "id" for h in heads)
    assert heads[0][1:4] == ["c0", "c1", "c2"]  # whole groups, in order


def _through_pty(args, cols=80, rows=50):
    """The output of roorient on a pseudo-terminal of cols x rows (as a user sees it)."""
    import fcntl
    import pty
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES",
                                                            "ROORIENT_CONFIG")}
    env["TERM"] = "dumb"
    proc = subprocess.Popen([sys.executable, "-m", "roorient", *args], stdout=slave,
                            stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, env=env)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    proc.wait()
    os.close(master)
    import re

    text = b"".join(chunks).decode("utf-8", "replace").replace("\r\n", "\n")
    return proc.returncode, re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", text)


@pytest.mark.parametrize("args", [
    ["strip", "samples/strips/strip6.csv"],
    ["design", "--strip", "6", "--layout", "20", "--sigma0", "0.005"],
    ["refine", "samples/raw/obs.csv", "--camera", "samples/raw/camera.yaml", "--marks",
     "samples/raw/marks.csv"],
    ["adjust", "samples/blunder20.csv", "-v"],
], ids=["strip", "design strip", "refine", "adjust -v"])
def test_through_a_pseudo_terminal_of_80_by_50(args):
    code, text = _through_pty(args)
    assert code == 0
    lines = text.splitlines()
    assert len(lines) > 10
    for line in lines:
        assert len(line) <= 80 and "…" not in line, line
