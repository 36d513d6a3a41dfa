"""H5 (issue 21): a line that is no text (a NUL byte, an over-long line) belongs to the model
named on it; where that id cannot be read, both models beside it fail.  Never is a reading
silently dropped from a model reported ok.  Both paths of the reader (careful, fast) agree."""

from __future__ import annotations

import io
import json

import pytest
from conftest import SAMPLES, run

from roorient.io import fast, table
from roorient.io.blocks import ChunkEnd, ParsedBlock
from roorient.io.careful import read_careful

STRIP = (SAMPLES / "strip.csv").read_bytes()


def _models(data: bytes, path: str) -> list[tuple[str, int, str | None, int | None]]:
    """(name, n, error, error_line) of every model, careful path."""
    out = read_careful(table.stream_lines(io.BytesIO(data)), "s.csv", [])
    return [(m.name, m.n, m.error, m.error_line) for m in out]


def _fast(data: bytes, chunk: int, first: int):
    out = []
    for item in fast.read_blocks(io.BytesIO(data), "s.csv", [], chunk_bytes=chunk,
                                 first_bytes=first):
        if isinstance(item, ParsedBlock):
            out.extend(item.models())
        elif not isinstance(item, ChunkEnd):
            out.append(item)
    return [(m.name, m.n, m.error, m.error_line) for m in out]


def _insert(after: bytes, what: bytes) -> tuple[bytes, int]:
    """samples/strip.csv with ``what`` after the first ``after``, and that line's number."""
    i = STRIP.index(after) + len(after)
    return STRIP[:i] + what + STRIP[i:], STRIP[:i].count(b"\n") + 1


def _check_both_paths(data: bytes):
    ref = _models(data, "s.csv")
    for chunk, first in ((200, 128), (700, 256), (1500, 256)):
        assert _fast(data, chunk, first) == ref, (chunk, first)
    return ref


def test_a_nul_byte_in_the_first_row_of_a_model_fails_that_model(tmp_path, capsys):
    """The reproduction of the issue: used to print 'M01 failed' and 'M02 ok, n = 11'."""
    data, line = _insert(b"\nM02,0", b"\x00")
    models = _check_both_paths(data)
    by = {m[0]: m for m in models}
    assert by["M01"][2] is None and by["M01"][1] == 12
    assert by["M02"][2] is not None and "NUL byte" in by["M02"][2] and by["M02"][3] == line
    assert [m[0] for m in models if m[2] is not None] == ["M02"]
    path = tmp_path / "nul.csv"
    path.write_bytes(data)
    code, out, err = run(["adjust", str(path), "--format", "jsonl", "--no-residuals"], capsys)
    assert code == 1
    recs = {r["model"]: r for r in map(json.loads, out.splitlines())}
    assert recs["M01"]["status"] == "ok" and recs["M02"]["status"] == "failed"
    assert f"model 'M02' failed: {path}:{line}: found a NUL byte" in err


def test_an_over_long_first_row_of_a_model_fails_that_model():
    data, line = _insert(b"\nM03,0301,", b"7" * (table.MAX_LINE + 10))
    models = _models(data, "s.csv")
    failed = [m for m in models if m[2] is not None]
    assert [m[0] for m in failed] == ["M03"] and failed[0][3] == line
    assert "bytes long; expected a CSV row of at most" in failed[0][2]


@pytest.mark.parametrize("bad", [b"M\x0003,0301,1,2,3,4,88\n", b"\x00\x00\x00\n"])
def test_a_bad_line_whose_model_id_cannot_be_read_fails_both_neighbours(bad):
    """The line between M02 and M03 cannot be said to be either's: both fail, and say so."""
    data, line = _insert(b"\nM02,0212,89.000000,-80.000000,147.858258,-0.044700,89.000000\n",
                         bad)
    models = _check_both_paths(data)
    failed = {m[0]: m for m in models if m[2] is not None}
    assert sorted(failed) == ["M02", "M03"]
    assert all(m[3] == line for m in failed.values())
    assert "the model id on this line cannot be read, so the models before and after it " \
           "fail" in failed["M02"][2]
    assert failed["M03"][2].startswith(f"line {line}, before this model's first row: found "
                                       "a NUL byte")
    assert all(m[1] == 12 for m in models)  # no reading dropped from any model
