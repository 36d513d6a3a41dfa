"""Issue 17, round two of hostile input: each finding reproduced (F3, F4, F11, F14-F19,
F21, F23-F25).  Every case: one line on stderr, the documented exit code, no traceback."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from conftest import run

CORPUS = Path(__file__).parent / "corpus"
OK = CORPUS / "ok_tab.csv"

BOMB = """a: &a ["x","x","x","x","x","x","x","x","x"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
base: [*h,*h,*h,*h,*h,*h,*h,*h,*h]
"""


def one_error(err: str, rc: int, code: int = 2) -> str:
    assert rc == code, err
    assert "Traceback" not in err and "internal error" not in err
    errors = [ln for ln in err.splitlines() if ln.startswith("roorient: error:")]
    assert len(errors) == 1, err
    assert len(errors[0]) < 300, errors[0]  # never an unbounded value in a message
    return errors[0]


# --- F3 / F16: YAML aliases, huge numbers, deep nesting ---------------------------------

CONFIGS = {
    "bomb": (BOMB, 2, "alias"),
    "huge_int": ("base: " + "9" * 400 + "\n", 1, "expected a positive length"),
    "huge_int_digits": ("base: " + "9" * 5000 + "\n", None, "too many digits"),
    "deep": ("base: " + "[" * 5000 + "]" * 5000 + "\n", 1, "nested more than"),
    "deep_map": ("base: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n", 1, "nested more than"),
}


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_config_yaml_limits(name, tmp_path, capsys):
    text, line, fragment = CONFIGS[name]
    cfg = tmp_path / "c.yaml"
    cfg.write_text(text)
    rc, out, err = run(["adjust", "--config", str(cfg), str(OK)], capsys)
    msg = one_error(err, rc)
    assert fragment in msg and (f"{cfg}:{line}" in msg if line else str(cfg) in msg), msg
    assert out == ""


MANIFESTS = {
    "bomb": ("models:\n  - file: m.csv\n    base: &a [1,1,1,1,1,1,1,1,1]\n"
             "  - file: m.csv\n    base: [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n", 5, "alias"),
    "huge_base": ("models:\n  - file: m.csv\n    base: " + "9" * 400 + "\n", 3,
                  "expected a positive number"),
    "huge_int_digits": ("models:\n  - file: m.csv\n    base: " + "9" * 5000 + "\n", None,
                        "too many digits"),
    "deep": ("models:\n  - file: m.csv\n    base: " + "[" * 5000 + "]" * 5000 + "\n", 3,
             "nested more than"),
    # F17: a model that is a list or null
    "model_list": ("models:\n  - file: m.csv\n    model: [a, b]\n", 3, "'model' is a YAML list"),
    "model_null": ("models:\n  - file: m.csv\n    model:\n", 3, "'model' is empty (null)"),
    "model_map": ("models:\n  - file: m.csv\n    model: {a: 1}\n", 3, "'model' is a YAML map"),
    "strip_list": ("strip: [1, 2]\nmodels:\n  - file: m.csv\n", 1, "'strip' is a YAML list"),
    "base_list": ("models:\n  - file: m.csv\n    base: [1]\n", 3, "'base' is a YAML list"),
}


@pytest.mark.parametrize("name", sorted(MANIFESTS))
def test_manifest_yaml_limits(name, tmp_path, capsys):
    text, line, fragment = MANIFESTS[name]
    (tmp_path / "m.csv").write_text(OK.read_text())
    man = tmp_path / "strip.yaml"
    man.write_text(text)
    target = tmp_path / "out.jsonl"
    target.write_text("precious\n")
    rc, out, err = run(["adjust", str(man), "-o", str(target)], capsys)
    msg = one_error(err, rc)
    assert fragment in msg and (f"{man}:{line}" in msg if line else str(man) in msg), msg
    assert target.read_text() == "precious\n"


def test_yaml_guard_counts_nodes():
    import yaml

    from roorient.io.yaml_guard import MAX_NODES, YamlLimit, check

    def events(text):
        return yaml.parse(text, Loader=yaml.SafeLoader)

    check(events("a: [" + ",".join(["1"] * 1000) + "]\n"))
    with pytest.raises(YamlLimit, match="more than"):
        check(events("a: [" + ",".join(["1"] * (MAX_NODES + 1)) + "]\n"))


# --- F4: ** globs and symlink loops -----------------------------------------------------

def test_glob_symlink_loops_walked_once(tmp_path, capsys):
    tree = tmp_path / "tree"
    (tree / "a" / "b").mkdir(parents=True)
    (tree / "a" / "b" / "x.csv").write_text(OK.read_text())
    (tree / "top.csv").write_text(OK.read_text())
    os.symlink("..", tree / "a" / "b" / "up")  # loop 1
    os.symlink("../..", tree / "a" / "b" / "up2")  # loop 2 (two loops: 2**40 paths before)
    rc, out, err = run(["adjust", f"{tree}/**/*.csv"], capsys)
    assert rc == 0, err
    models = [json.loads(ln)["model"] for ln in out.splitlines()]
    assert sorted(models) == ["top", "x"]
    assert err.count("symbolic link back to") == 2 and "not followed again" in err


def test_glob_without_links_matches_like_glob(tmp_path, capsys, monkeypatch):
    import glob

    from roorient.cli.inputs import _glob

    for rel in ("a.csv", "d/b.csv", "d/e/c.csv", "d/e/f/g.csv", "d/notes.txt", ".hid/h.csv"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("x")
    monkeypatch.chdir(tmp_path)
    for pattern in ("**/*.csv", "d/**/*.csv", "d/**", f"{tmp_path}/**/*.csv", "d*/**/*.csv"):
        warnings: list[str] = []
        expected = sorted(f for f in glob.glob(pattern, recursive=True) if os.path.isfile(f))
        assert _glob(pattern, warnings) == expected, pattern
        assert warnings == []
