"""Hypothesis fuzzing: random bytes and mutated valid files never raise anything but
roorient's own errors, and the CLI always answers with 0, 1 or 2 and one-line errors."""

from __future__ import annotations

import io
import json

import pytest
from conftest import SAMPLES
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from roorient.adjustment.stream import adjust_many
from roorient.cli.config import Config, load_file
from roorient.cli.main import main
from roorient.errors import ConfigError, RoorientError
from roorient.io.parallax import read_models

VALID = [(SAMPLES / n).read_bytes() for n in ("gruber6.csv", "model20.csv", "strip.csv")]
FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@st.composite
def mutated(draw):
    data = bytearray(draw(st.sampled_from(VALID)))
    for _ in range(draw(st.integers(1, 8))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "dup_line", "cut"]))
        pos = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "flip" and data:
            data[pos] = draw(st.integers(0, 255))
        elif op == "insert":
            data[pos:pos] = draw(st.sampled_from(
                [b",", b";", b"\t", b"\n", b"nan", b"-", b"1e308", b'"', b"#", b"\r\n", b"\xff",
                 b"\x00", b"\xef\xbb\xbf", b"0", b",,", b"model"]))
        elif op == "delete" and data:
            del data[pos:pos + draw(st.integers(1, 20))]
        elif op == "dup_line":
            lines = bytes(data).split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
            data = bytearray(b"\n".join(lines))
        elif op == "cut":
            del data[pos:]
    return bytes(data)


def exercise(data: bytes) -> None:
    try:
        for res in adjust_many(read_models(io.BytesIO(data), name="fuzz.csv")):
            json.dumps(res.to_dict(), allow_nan=False)
    except RoorientError as exc:
        assert str(exc) and "\n" not in str(exc)


@FUZZ
@given(st.binary(max_size=2000))
@example(b'\x01\r"')  # once made the csv module raise inside the reader
@example(b'x,y,py\n\x01\r"')
def test_random_bytes(data):
    exercise(data)


@FUZZ
@given(mutated())
def test_mutated_valid_files(data):
    exercise(data)


@FUZZ
@given(st.text(max_size=300))
def test_config_loader(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("cfg") / "c.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        load_file(path, Config())
    except ConfigError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)


@FUZZ
@given(st.dictionaries(st.sampled_from(["base", "height", "sigma0", "alpha", "centre", "chunk",
                                        "angle_unit", "residuals"]),
                       st.one_of(st.none(), st.booleans(), st.integers(), st.floats(),
                                 st.text(max_size=10), st.lists(st.integers(), max_size=2))))
def test_config_values_of_any_type(tmp_path_factory, values):
    import yaml

    path = tmp_path_factory.mktemp("cfg") / "c.yaml"
    path.write_text(yaml.safe_dump(values), encoding="utf-8")
    try:
        load_file(path, Config())
    except ConfigError as exc:
        assert "expected" in str(exc)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.one_of(mutated(), st.binary(max_size=500)))
def test_cli_on_hostile_files(tmp_path_factory, capsys, data):
    folder = tmp_path_factory.mktemp("cli")
    path = folder / "in.csv"
    path.write_bytes(data)
    target = folder / "out.jsonl"
    target.write_text("precious\n")
    with pytest.raises(SystemExit) as exc:
        main(["adjust", str(path), "--base", "90", "--height", "150", "-o", str(target)])
    err = capsys.readouterr().err
    assert exc.value.code in (0, 1, 2), err
    assert "Traceback" not in err and "internal error" not in err
    if exc.value.code == 2:
        assert target.read_text() == "precious\n"
    else:
        text = target.read_text()
        if text != "precious\n":  # replaced only by complete, valid records
            for line in text.splitlines():
                json.loads(line)
