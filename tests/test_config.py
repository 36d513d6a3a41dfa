"""Configuration precedence: flags > environment > config file > defaults."""

from __future__ import annotations

import pytest
from conftest import SAMPLES, parse_jsonl, run

from roorient.cli.config import load_config
from roorient.errors import ConfigError


def test_yaml_numbers_are_coerced(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "none"))
    cfg_file = tmp_path / "c.yaml"
    cfg_file.write_text("sigma0: 1e-3\nbase: '90'\n")
    cfg = load_config(str(cfg_file))
    assert cfg.get("sigma0") == 0.001 and cfg.get("base") == 90.0


def test_wrong_type_names_file_and_line(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "none"))
    cfg_file = tmp_path / "c.yaml"
    cfg_file.write_text("base: 90\nsigma0: [1, 2]\n")
    with pytest.raises(ConfigError) as exc:
        load_config(str(cfg_file))
    assert str(exc.value).startswith(f"{cfg_file}:2:") and "sigma0" in str(exc.value)


def test_precedence(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "none"))
    monkeypatch.chdir(tmp_path)
    (tmp_path / "roorient.yaml").write_text("base: 91\nangle_unit: mgon\nfoo: 1\n")
    sample = str(SAMPLES / "gruber6.csv")
    _, out, err = run(["adjust", sample], capsys)
    rec = parse_jsonl(out)[0]
    assert rec["base"] == 91.0 and rec["units"]["angle"] == "mgon"
    assert "unknown config key 'foo'" in err
    monkeypatch.setenv("ROORIENT_BASE", "92")
    _, out, _ = run(["adjust", sample], capsys)
    assert parse_jsonl(out)[0]["base"] == 92.0
    _, out, _ = run(["adjust", sample, "--base", "93"], capsys)
    assert parse_jsonl(out)[0]["base"] == 93.0


def test_broken_yaml_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "none"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: [90\n")
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--config", str(bad)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and str(bad) in err


@pytest.mark.parametrize("text,key", [
    ("method: foo\n", "method"), ("format: yaml\n", "format"), ("centre: middle\n", "centre"),
    ("angle_unit: furlong\n", "angle_unit"), ("robust: tukey\n", "robust"),
])
def test_bad_choice_in_config_names_file_and_line(tmp_path, monkeypatch, capsys, text, key):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "none"))
    cfg = tmp_path / "c.yaml"
    cfg.write_text("base: 90\n" + text)
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), "--config", str(cfg)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{cfg}:2: '{key}'" in err and "expected" in err


def test_bad_choice_in_environment(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "none"))
    monkeypatch.setenv("ROORIENT_FORMAT", "foo")
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv")], capsys)
    assert code == 2 and out == "" and "ROORIENT_FORMAT" in err


@pytest.mark.parametrize("flag", ["--height", "--base", "--sigma0"])
def test_non_positive_lengths_are_usage_errors(capsys, flag):
    code, out, err = run(["adjust", str(SAMPLES / "gruber6.csv"), flag, "-5"], capsys)
    assert code == 2 and out == "" and flag in err
