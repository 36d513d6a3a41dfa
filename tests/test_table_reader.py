"""The one table reader: blank rows mean the same on every path (issue 17, F1), the fast
and the careful path agree on corrupted files (a differential fuzzer), every file kind
reads its columns through the same specs (issue 11, item 3)."""

from __future__ import annotations

import io
import json
import os

import numpy as np
import pytest
from conftest import run
from hypothesis import given, settings
from hypothesis import strategies as st

from roorient.errors import InputError
from roorient.io import fast, table
from roorient.io.blocks import ChunkEnd, ParsedBlock
from roorient.io.careful import read_careful
from roorient.io.kinds import IMAGE_PAIR, LAYOUT, PARALLAX
from roorient.io.layout import read_layout
from roorient.io.parallax import read_models

HEADER = "model,point,x,y,z,py"


def strip_rows(n_models: int, points: int, seed: int = 1, blank_after: int | None = None,
               blank: str = ",,,,,") -> list[str]:
    """Rows of a strip with known elements; ``blank`` after point ``blank_after``."""
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n_models):
        x = rng.uniform(-5, 95, points)
        y = rng.uniform(-85, 85, points)
        z = 150 + rng.normal(0, 5, points)
        el = rng.normal(0, [0.05, 0.05, 1e-3, 1e-3, 1e-3])
        xd, zd = x.mean(), (z + y * y / z).mean()
        a = np.column_stack([np.ones(points), -y / z, x - xd, y * (x - xd) / z,
                             (z - zd) + y * y / z])
        py = a @ el + rng.normal(0, 0.003, points)
        for j in range(points):
            rows.append(f"M{k:04d},P{j + 1:02d},{x[j]:.4f},{y[j]:.4f},{z[j]:.4f},{py[j]:.5f}")
            if blank_after is not None and j + 1 == blank_after:
                rows.append(blank)
    return rows


def text_of(rows: list[str], preamble: tuple[str, ...] = ("# base: 90.0", "# unit: mm")) -> bytes:
    return ("\n".join([*preamble, HEADER, *rows]) + "\n").encode("utf-8")


def fast_models(data: bytes, chunk: int, first: int) -> tuple[list, list[str], set[str]]:
    """The models through the fast chunked path, its warnings and the kinds it yielded."""
    sink: list[str] = []
    out, kinds = [], set()
    for item in fast.read_blocks(io.BytesIO(data), "s.csv", sink, chunk_bytes=chunk,
                                 first_bytes=first):
        kinds.add(type(item).__name__)
        if isinstance(item, ParsedBlock):
            out.extend(item.models())
        elif not isinstance(item, ChunkEnd):
            out.append(item)
    return out, sink, kinds


def careful_models(data: bytes) -> tuple[list, list[str]]:
    """The models through the careful row-by-row path alone, and its warnings."""
    sink: list[str] = []
    models = list(read_careful(table.stream_lines(io.BytesIO(data)), "s.csv", sink))
    return models, sink


def outcome(read):
    """What a reader gives: its models and warnings, or the whole-file error."""
    try:
        return read()
    except InputError as exc:
        return ("InputError", str(exc))


def assert_same_models(a, b):
    assert len(a) == len(b), ([m.name for m in a], [m.name for m in b])
    for m, n in zip(a, b):
        for f in ("name", "source", "points", "lines", "error", "error_line", "base", "height",
                  "unit", "meta"):
            assert getattr(m, f) == getattr(n, f), (f, m.name, getattr(m, f), getattr(n, f))
        for f in ("x", "y", "z", "py", "sigma", "weight"):
            u, v = getattr(m, f), getattr(n, f)
            assert (u is None) == (v is None), (f, m.name)
            if u is not None:
                np.testing.assert_array_equal(u, v)


# -- F1: a row of bare delimiters is blank on every path ------------------------------

@pytest.mark.parametrize("blank", [",,,,,", ",,,", " , ,", '"",""'])
@pytest.mark.parametrize("chunk", [300, 1000, 4000])
def test_bare_delimiter_row_inside_a_model_is_no_model_boundary(blank, chunk):
    data = text_of(strip_rows(60, 20, blank_after=10, blank=blank))
    models, warnings, kinds = fast_models(data, chunk, 256)
    assert [m.n for m in models] == [20] * 60
    assert [m.name for m in models] == [f"M{k:04d}" for k in range(60)]
    assert all(m.error is None for m in models)
    ref, ref_warnings = careful_models(data)
    assert_same_models(models, ref)
    assert warnings == ref_warnings


def test_bare_delimiter_rows_in_a_strip_adjust_as_each_model_alone(tmp_path, capsys,
                                                                  monkeypatch):
    """The reproduction of F1 at a small scale: a ',,,,,' row after the 10th point of
    every model, chunks far smaller than a model run; every record is 'ok' with n = 20
    and equal to the record of the same model adjusted alone."""
    monkeypatch.setattr(fast, "FIRST_BYTES", 512)
    monkeypatch.setattr(fast, "CHUNK_BYTES", 1500)  # a model is about 1 KB
    rows = strip_rows(40, 20, seed=4, blank_after=10)
    path = tmp_path / "strip.csv"
    path.write_bytes(text_of(rows))
    code, out, err = run(["adjust", str(path), "--format", "jsonl", "--no-residuals"], capsys)
    assert code == 0, err
    recs = [json.loads(ln) for ln in out.splitlines()]
    assert len(recs) == 40 and all(r["status"] == "ok" and r["n"] == 20 for r in recs)
    for k in (0, 17, 39):  # each alone, in a file of its own
        alone = tmp_path / f"M{k:04d}.csv"
        alone.write_bytes(text_of(rows[21 * k:21 * (k + 1)], ("# base: 90.0", "# unit: mm",
                                                              f"# model: M{k:04d}")))
        code, out1, err = run(["adjust", str(alone), "--format", "jsonl", "--no-residuals"],
                              capsys)
        assert code == 0, err
        one = json.loads(out1)
        got = dict(recs[k])
        for r in (one, got):
            r.pop("source")
        assert got == one


def test_header_bare_delimiter_row_then_one_model_over_the_first_chunk():
    """F1's variant: this valid file was refused with 'header but no data rows'."""
    rows = [",,,,,", *strip_rows(1, 400, seed=5)]
    data = text_of(rows)
    assert len(data) > 4 * 256
    models, _, _ = fast_models(data, 2000, 256)
    assert len(models) == 1 and models[0].error is None and models[0].n == 400
    assert models[0].lines[0] == 5  # two metadata lines, the header, the blank row
    assert_same_models(models, careful_models(data)[0])


def test_only_bare_delimiter_rows_is_a_file_without_data(tmp_path, capsys):
    path = tmp_path / "s.csv"
    path.write_bytes(text_of([",,,,,"] * 3))
    code, out, err = run(["adjust", str(path)], capsys)
    assert code == 2 and out == "" and f"{path}:3: the file has a header but no data" in err


# -- the differential fuzzer: the fast and the careful path agree -----------------------

BAD_CELLS = ["abc", "nan", "inf", "-inf", "1e13", "-1e13", "", "1_0", "0x10", "1d5", "+.5",
             "5.", "1e", " 7", "\t7", '"7"', "7,5", "1e-400", "٣"]


def _mutate(rows: list[str], draw) -> list[str]:
    rows = list(rows)
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(rows) - 1))
        what = draw(st.integers(0, 18))
        row = rows[i]
        cells = row.split(",")
        if what == 0:
            rows.insert(i, draw(st.sampled_from(["", ",,,,,", ",,,", " ", ",,,,,,", "\t"])))
        elif what == 1:
            rows.insert(i, draw(st.sampled_from(["# a comment", "#", "# base: 7"])))
        elif what == 2:
            rows.insert(i, row)  # a point twice in its model
        elif what == 3 and len(cells) == 6:
            cells[draw(st.integers(2, 5))] = draw(st.sampled_from(BAD_CELLS))
            rows[i] = ",".join(cells)
        elif what == 4:
            rows.append(row)  # the model appears again at the end
        elif what == 5:
            j = draw(st.integers(0, len(rows) - 1))
            rows.insert(j, rows.pop(i))  # a row moves elsewhere
        elif what == 6 and len(cells) == 6:
            k = draw(st.integers(0, 5))
            cells[k] = f'"{cells[k]}"'
            rows[i] = ",".join(cells)
        elif what == 7:
            rows[i] = row + "\r"
        elif what == 8:
            rows[i] = row + draw(st.sampled_from([",", ",,", ",x"]))
        elif what == 9 and len(cells) == 6:
            cells[draw(st.integers(0, 1))] = ""  # no model id / no point id
            rows[i] = ",".join(cells)
        elif what == 10 and len(cells) == 6:
            cells[0] = draw(st.sampled_from(["Mé", "M 1", "M\x0b1", "x" * 60, cells[1]]))
            rows[i] = ",".join(cells)
        elif what == 11:
            rows[i] = ",".join(cells[:-1])  # a field short
        elif what == 12 and len(cells) == 6:
            cells[1] = cells[1] + "é"
            rows[i] = ",".join(cells)
        elif what == 13:
            rows[i] = row + "\xff"  # not UTF-8 when the file is encoded as Latin-1
        elif what == 14 and len(cells) == 6:
            cells[draw(st.integers(2, 5))] = "0"
            rows[i] = ",".join(cells)
        elif what == 15:
            rows[i] = row.replace(",", ";", 1)
        elif what == 16 and len(cells) == 6:
            cells[0] = "M0000"  # the first model's id again, inside another model
            rows[i] = ",".join(cells)
        elif what == 17:
            del rows[i]
        elif what == 18:
            k = draw(st.integers(0, len(row)))
            rows[i] = row[:k] + "\x00" + row[k:]  # a NUL byte: the model fails
    return rows


def _encode(rows: list[str], latin1: bool) -> bytes:
    text = "\n".join(["# base: 90.0", HEADER, *rows]) + "\n"
    return text.encode("latin-1", errors="replace") if latin1 else text.encode("utf-8")


@settings(max_examples=int(os.environ.get("ROORIENT_FUZZ_EXAMPLES", "150")), deadline=None)
@given(st.data())
def test_fast_and_careful_paths_give_the_same_models(data):
    """A small budget in CI; ROORIENT_FUZZ_EXAMPLES=5000 for a longer search."""
    sizes = data.draw(st.sampled_from([(5,), (6, 8), (5, 12, 7)]))
    rows = []
    for k, n in enumerate([sizes[i % len(sizes)] for i in range(14)]):
        rows += [r.replace("M0000", f"M{k:04d}", 1) for r in strip_rows(1, n, seed=k)]
    rows = _mutate(rows, data.draw)
    raw = _encode(rows, data.draw(st.booleans()))
    ref = outcome(lambda: careful_models(raw))
    for chunk, first in ((64, 64), (150, 128), (400, 256), (1500, 256)):
        got = outcome(lambda c=chunk, f=first: fast_models(raw, c, f)[:2])
        if isinstance(ref[0], str):
            assert got == ref
            continue
        assert not isinstance(got[0], str), got
        assert_same_models(got[0], ref[0])
        assert got[1] == ref[1]  # the warnings


def test_the_fuzzer_reaches_the_fast_path():
    """The differential test is worth something only if the fast path parses chunks."""
    rows = []
    for k in range(14):
        rows += [r.replace("M0000", f"M{k:04d}", 1) for r in strip_rows(1, 6, seed=k)]
    for chunk, first in ((64, 64), (150, 128), (400, 256), (1500, 256)):
        assert "ParsedBlock" in fast_models(_encode(rows, False), chunk, first)[2]


# -- the same columns and checks for every kind --------------------------------------

def test_every_kind_declares_its_columns_as_data():
    assert PARALLAX.canonical("PT") == "point" and LAYOUT.canonical("pt") == "point"
    assert IMAGE_PAIR.canonical("pt") == "point"
    assert PARALLAX.canonical("Y Parallax") == "py" and LAYOUT.canonical("py") == "py"
    assert IMAGE_PAIR.canonical("x''") == "x2" and PARALLAX.canonical("x''") is None
    assert [c.name for c in PARALLAX.columns if c.required] == ["x", "y", "py"]
    assert {c.name for c in LAYOUT.columns if not c.read} == {"py", "sigma", "weight",
                                                              "model", "base"}


def test_design_reads_a_pt_column_as_the_point_ids(tmp_path, capsys):
    p = tmp_path / "lay.csv"
    p.write_text("# base: 90\npt,x,y,z\nA,0,0,152\nB,90,0,152\nC,0,80,152\nD,90,80,152\n"
                 "E,0,-80,152\nF,90,-80,150\n")
    lay = read_layout(p)
    assert lay.points == ("A", "B", "C", "D", "E", "F")
    code, out, err = run(["design", str(p), "--format", "json"], capsys)
    assert code == 0 and err == ""
    # the same file as adjust reads it: the same point ids
    q = tmp_path / "par.csv"
    q.write_text(p.read_text().replace("pt,x,y,z", "pt,x,y,z,py").replace("152\n", "152,0\n")
                 .replace("150\n", "150,0\n"))
    assert next(read_models(q)).points == lay.points


@pytest.mark.parametrize("value", ["1e13", "-1e13", "inf", "nan"])
def test_design_refuses_a_magnitude_that_adjust_refuses(tmp_path, capsys, value):
    points = [(0, 0, 152), (90, 0, 152), (0, 80, 152), (90, 80, value), (0, -80, 152),
              (90, -80, 150)]
    p = tmp_path / "lay.csv"
    p.write_text("# base: 90\npoint,x,y,z\n" + "".join(
        f"{i},{x},{y},{z}\n" for i, (x, y, z) in enumerate(points)))
    code, out, err = run(["design", str(p), "--format", "json"], capsys)
    assert code == 2 and out == "" and "Traceback" not in err
    assert (f"{p}:6:4: column 4 ('z'): found '{value}'; expected a finite number of "
            "magnitude below 1e+12") in err
    q = tmp_path / "par.csv"  # the same rows with parallaxes: adjust refuses the same row
    q.write_text("# base: 90\npoint,x,y,z,py\n" + "".join(
        f"{i},{x},{y},{z},0\n" for i, (x, y, z) in enumerate(points)))
    m = next(read_models(q))
    assert m.error_line == 6
    assert m.error == (f"column 4 ('z'): found '{value}'; expected a finite number of "
                       "magnitude below 1e+12")


def test_a_layout_with_unknown_columns_warns_as_adjust_does(tmp_path, capsys):
    p = tmp_path / "lay.csv"
    p.write_text("# base: 90\npoint,x,y,z,colour,py\n" + "".join(
        f"{i},{x},{y},152,red,0\n" for i, (x, y) in
        enumerate([(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -81)])))
    code, _, err = run(["design", str(p), "--format", "json"], capsys)
    assert code == 0 and f"roorient: warning: {p}:2: unknown column 'colour' ignored" in err
    assert "'py'" not in err  # a parallax column is skipped without a word


def test_image_pair_bare_delimiter_row_is_blank_and_blank_point_is_the_row_number(tmp_path):
    from roorient.io.images import read_image_pair

    p = tmp_path / "pair.csv"
    p.write_text("# focal: 150\npoint,x1,y1,x2,y2\na,1,2,3,4\n,,,,\n,5,6,7,8\n")
    pair = read_image_pair(p)
    assert pair.error is None and pair.points == ("a", "2") and pair.lines == (3, 5)


def test_no_line_is_read_whole_beyond_the_limit(tmp_path, capsys):
    """A line of 3 MB without a newline is refused with its length, read in pieces."""
    p = tmp_path / "s.csv"
    p.write_bytes(b"model,point,x,y,z,py\n" + b"7" * (3 << 20))
    code, _, err = run(["adjust", str(p)], capsys)
    assert code == 2 and f"{p}:2: line is {3 << 20} bytes long" in err


# -- F5 and F10: a line that is no text fails its model; no line is read whole ----------

def _strip_with(bad: bytes, delim: str = ",") -> tuple[bytes, int]:
    """30 models of 12 points with ``bad`` in place of the 6th row of model M0017."""
    rows = strip_rows(30, 12, seed=8)
    at = 17 * 12 + 5
    lines = [ln.encode() for ln in ["# base: 90.0", HEADER, *rows]]
    lines[2 + at] = bad
    data = b"\n".join(lines) + b"\n"
    if delim != ",":
        data = data.replace(b",", delim.encode())
    return data, 3 + at


@pytest.mark.parametrize("bad", [b"M0017,P06,1\x002,3,4,5", b"\x00" * 10,
                                 b"M0017,P06," + b"7" * (1 << 20)])
@pytest.mark.parametrize("delim", [",", ";"])  # the fast path and the careful path alone
def test_a_line_that_is_no_text_fails_the_model_that_holds_it(tmp_path, capsys, bad, delim):
    data, line = _strip_with(bad, delim)
    path = tmp_path / "s.csv"
    path.write_bytes(data)
    code, out, err = run(["adjust", str(path), "--format", "jsonl", "--no-residuals"], capsys)
    assert code == 1, err
    recs = [json.loads(ln) for ln in out.splitlines()]
    assert len(recs) == 30
    failed = [r for r in recs if r["status"] != "ok"]
    assert [r["model"] for r in failed] == ["M0017"]
    what = "NUL byte" if b"\x00" in bad else "bytes long; expected a CSV row of at most"
    assert f"{path}:{line}: " in failed[0]["error"] and what in failed[0]["error"]
    assert all(r["n"] == 12 for r in recs if r["status"] == "ok")


def test_a_nul_line_before_any_data_row_is_not_a_text_file(tmp_path, capsys):
    path = tmp_path / "s.csv"
    path.write_bytes(text_of(strip_rows(3, 6)).replace(b"M0000,P01", b"M0000\x00,P01", 1))
    code, out, err = run(["adjust", str(path)], capsys)
    assert code == 2 and out == "" and f"{path}:4: found a NUL byte" in err


def test_an_endless_line_after_the_header_is_refused_without_holding_it(tmp_path, capsys):
    """F10: the line is measured in pieces up to 64 MB, then the file is refused."""
    path = tmp_path / "s.csv"
    with open(path, "wb") as f:
        f.write(b"# base: 90\nmodel,point,x,y,z,py\nM1,P1,1,2,150,0\n")
        f.write(b"7" * (70 << 20))
    code, out, err = run(["adjust", str(path)], capsys)
    assert code == 2 and f"{path}:4: line is over {64 << 20} bytes long" in err


class Endless(io.RawIOBase):
    """A header, one row, then '7' for ever (as `roorient adjust /dev/zero`, but text);
    fails the test instead of running out of memory when read without a limit."""

    def __init__(self) -> None:
        self.head = b"# base: 90\nmodel,point,x,y,z,py\nM1,P1,1,2,150,0\n"
        self.served = 0

    def readable(self) -> bool:
        return True

    def readinto(self, b) -> int:  # type: ignore[override]
        n = len(b)
        self.served += n
        assert self.served < 200 << 20, "read without a limit"
        head, self.head = self.head[:n], self.head[n:]
        b[:n] = head + b"7" * (n - len(head))
        return n


def test_an_endless_stream_is_refused_after_a_bounded_read():
    stream = io.BufferedReader(Endless())
    with pytest.raises(InputError, match=f"<stream>:4: line is over {64 << 20} bytes long"):
        list(read_models(stream, name="<stream>"))


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_dev_zero_is_not_a_text_file(capsys):
    code, out, err = run(["adjust", "/dev/zero"], capsys)
    assert code == 2 and "/dev/zero:1: found a NUL byte" in err
