"""One way for every command to take its settings (issue 11, item 6).

(a) every shared option has one declaration (name, help, type, default) in
every command; (b) ``ROORIENT_*`` and ``roorient.yaml`` act on every command,
and flags win over both; (c) a flag that the current mode cannot use is a
usage error naming both options; (d) no command imports ``roorient.cli.main``
and no module of ``roorient/cli`` imports another's private names.
"""

from __future__ import annotations

import ast
import json
from pathlib import Path

import click
import pytest
from conftest import ROOT, SAMPLES, parse_jsonl, run, write_csv

from roorient.cli import options
from roorient.cli.config import KEYS
from roorient.cli.main import COMMANDS, cli

CLI = ROOT / "roorient" / "cli"


@pytest.fixture(autouse=True)
def _clean_settings(tmp_path, monkeypatch):
    """No user config, no ROORIENT_* from the environment, no ./roorient.yaml."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    for key in KEYS:
        monkeypatch.delenv(f"ROORIENT_{key.upper()}", raising=False)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    return work


def _commands() -> dict[str, click.Command]:
    with click.Context(cli) as ctx:
        return {name: cli.get_command(ctx, name) for name in sorted(COMMANDS)}  # type: ignore


def _declaration(p: click.Parameter) -> tuple:
    t = p.type
    return (p.name, tuple(p.opts), tuple(p.secondary_opts), getattr(p, "help", None),
            type(t).__name__, getattr(t, "key", None), tuple(getattr(t, "choices", ()) or ()),
            p.default, getattr(p, "show_default", None), getattr(p, "config_key", None))


# ------------------------------------------------------------------ (a)


def test_every_command_takes_its_shared_options_from_options_py():
    seen: dict[str, tuple] = {}
    for cname, cmd in _commands().items():
        for p in cmd.params:
            if isinstance(p, options.SharedOption):
                decl = _declaration(p)
                assert seen.setdefault(p.name, decl) == decl, (cname, p.name)
    # the options several commands share, declared once
    for name in ("base", "height", "centre", "sigma0", "method", "alpha", "alpha0", "beta",
                 "snoop", "robust", "residuals", "angle_unit", "fmt", "output", "config_path",
                 "layout", "case", "b", "k", "z", "grid", "unit"):
        assert name in seen, name


def test_a_flag_in_two_commands_is_one_shared_option():
    by_flag: dict[str, set[tuple]] = {}
    for cmd in _commands().values():
        for p in cmd.params:
            if not isinstance(p, click.Option) or p.name == "help":
                continue
            for flag in (*p.opts, *p.secondary_opts):
                by_flag.setdefault(flag, set()).add(
                    (p.name, isinstance(p, options.SharedOption)))
    shared = {f: kinds for f, kinds in by_flag.items()
              if len({n for n, _ in kinds}) > 1 or any(not s for _, s in kinds)}
    commands = _commands()
    for flag, kinds in by_flag.items():
        users = [c for c, cmd in commands.items()
                 if any(flag in (*p.opts, *p.secondary_opts) for p in cmd.params)]
        if len(users) > 1:
            assert all(s for _, s in kinds), (flag, users)
    # --format is the one flag with two meanings: text formats, and plot's picture format
    two_meanings = {f for f, kinds in shared.items() if len({n for n, _ in kinds}) > 1}
    assert two_meanings == {"--format"}
    assert {n for n, _ in by_flag["--format"]} == {"fmt", "picture_format"}


def test_every_config_key_is_read_by_an_option():
    keys = {p.config_key for cmd in _commands().values() for p in cmd.params
            if getattr(p, "config_key", None)}
    assert keys <= set(KEYS)
    assert set(KEYS) - keys == {"chunk"}  # accepted for old config files; nothing reads it


def test_help_names_the_config_key_once_per_option():
    for cmd in _commands().values():
        for p in cmd.params:
            key = getattr(p, "config_key", None)
            if key:
                assert p.help.count(f"[config: {key}]") == 1


# ------------------------------------------------------------------ (b)

#: every command with angles in its output, and where its output names the unit
ANGLE_COMMANDS = {
    "adjust": (["adjust", str(SAMPLES / "gruber6.csv"), "--format", "jsonl"],
               lambda out: parse_jsonl(out)[0]["units"]["angle"]),
    "design": (["design", "--layout", "6", "--format", "json"],
               lambda out: json.loads(out)["units"]["angle"]),
    "design --optimize": (["design", "--optimize", "6", "--grid", "4,4", "--format", "json"],
                          lambda out: json.loads(out)["design"]["units"]["angle"]),
    "design FILE": (["design", "LAYOUT", "--format", "json"],
                    lambda out: json.loads(out)["units"]["angle"]),
    "orient": (["orient", str(SAMPLES / "orient_pair.csv"), "--format", "json"],
               lambda out: json.loads(out)["units"]["angle"]),
}


def _layout_file(work: Path) -> str:
    rows = "".join(f"{i},{x},{y},152\n" for i, (x, y) in enumerate(
        [(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)], start=1))
    return str(write_csv(work / "layout.csv", "# base: 90\npoint,x,y,z\n" + rows))


@pytest.mark.parametrize("name", sorted(ANGLE_COMMANDS))
def test_angle_unit_from_environment_and_config_for_every_command(
        name, _clean_settings, monkeypatch, capsys):
    work = _clean_settings
    args, unit_of = ANGLE_COMMANDS[name]
    args = [_layout_file(work) if a == "LAYOUT" else a for a in args]
    code, out, _ = run(args, capsys)
    assert code == 0 and unit_of(out) == "rad"
    (work / "roorient.yaml").write_text("angle_unit: gon\n")
    code, out, _ = run(args, capsys)
    assert code == 0 and unit_of(out) == "gon"
    monkeypatch.setenv("ROORIENT_ANGLE_UNIT", "mgon")  # environment over the config file
    code, out, _ = run(args, capsys)
    assert code == 0 and unit_of(out) == "mgon"
    code, out, _ = run([*args, "--angle-unit", "deg"], capsys)  # the flag over both
    assert code == 0 and unit_of(out) == "deg"
    other = work / "other.yaml"  # --config replaces ./roorient.yaml
    other.write_text("angle_unit: cc\n")
    monkeypatch.delenv("ROORIENT_ANGLE_UNIT")
    code, out, _ = run([*args, "--config", str(other)], capsys)
    assert code == 0 and unit_of(out) == "cc"


def test_user_config_is_below_the_project_config(_clean_settings, tmp_path, capsys):
    user = tmp_path / "xdg" / "roorient"
    user.mkdir(parents=True)
    (user / "config.yaml").write_text("angle_unit: mrad\nsigma0: 0.003\n")
    code, out, _ = run(["design", "--layout", "6", "--format", "json"], capsys)
    rec = json.loads(out)
    assert code == 0 and rec["units"]["angle"] == "mrad" and rec["std"] is not None
    (_clean_settings / "roorient.yaml").write_text("angle_unit: urad\n")
    code, out, _ = run(["design", "--layout", "6", "--format", "json"], capsys)
    rec = json.loads(out)
    assert rec["units"]["angle"] == "urad" and rec["std"] is not None  # sigma0 still the user's


def test_config_sigma0_gives_design_its_std(_clean_settings, capsys):
    _, out, _ = run(["design", "--layout", "6", "--format", "json"], capsys)
    assert json.loads(out)["std"] is None
    (_clean_settings / "roorient.yaml").write_text("sigma0: 0.003\n")
    _, with_config, _ = run(["design", "--layout", "6", "--format", "json"], capsys)
    _, with_flag, _ = run(["design", "--layout", "6", "--format", "json", "--sigma0", "0.003"],
                          capsys)
    assert json.loads(with_config)["std"] is not None and with_config == with_flag


def test_config_base_and_height_apply_to_a_layout_file_of_design_and_simulate(
        _clean_settings, capsys):
    work = _clean_settings
    lay = write_csv(work / "flat.csv", "point,x,y\n" + "".join(
        f"{i},{x},{y}\n" for i, (x, y) in enumerate(
            [(0, 0), (90, 0), (0, 80), (90, 80), (0, -80), (90, -80)], start=1)))
    (work / "roorient.yaml").write_text("base: 91\nheight: 150\n")
    code, out, _ = run(["design", str(lay), "--format", "json"], capsys)
    assert code == 0 and json.loads(out)["base"] == 91.0
    code, out, _ = run(["simulate", str(lay), "--seed", "1"], capsys)
    assert code == 0 and "# base: 91\n" in out and ",150.000000," in out
    # a parametric layout does not use them: configs are shared, so this is no error
    code, out, _ = run(["design", "--layout", "6", "--format", "json"], capsys)
    assert code == 0 and json.loads(out)["base"] == 90.0


def test_a_flag_undoes_a_config_value(_clean_settings, capsys):
    (_clean_settings / "roorient.yaml").write_text(
        "residuals: false\nsnoop: true\nrobust: huber\n")
    (_clean_settings / "empty.yaml").write_text("")
    sample = [str(SAMPLES / "blunder20.csv"), "--format", "jsonl", "--sigma0", "0.003"]
    _, out, _ = run(["adjust", *sample], capsys)
    rec = parse_jsonl(out)[0]
    assert "residuals" not in rec and rec["n"] < 20  # lean, and snooped
    _, undone, _ = run(["adjust", *sample, "--residuals", "--no-snoop", "--robust", "none"],
                       capsys)
    _, plain, _ = run(["adjust", *sample, "--config", "empty.yaml"], capsys)
    # the records are the same but for the line naming the config file read (issue 12)
    a, b = parse_jsonl(undone)[0], parse_jsonl(plain)[0]
    note_a, note_b = a["warnings"].pop(0), b["warnings"].pop(0)
    assert note_a.startswith("config file ") and "roorient.yaml read: no setting used " \
        "(overridden: residuals by --residuals, snoop by --no-snoop, robust by --robust)" \
        in note_a
    assert note_b.startswith("config file ") and note_b.endswith("empty.yaml read: no "
                                                                  "setting used")
    assert a == b and "residuals" in b


#: one invocation per command that reads the config
EVERY_COMMAND = {
    "adjust": ["adjust", str(SAMPLES / "gruber6.csv")],
    "design": ["design", "--layout", "6"],
    "simulate": ["simulate", "--seed", "1"],
    "orient": ["orient", str(SAMPLES / "orient_pair.csv")],
    "plot": ["plot", "--layout", "6", "-o", "x.svg"],
}


@pytest.mark.parametrize("name", sorted(EVERY_COMMAND))
def test_a_bad_config_value_is_one_line_naming_file_and_line(name, _clean_settings, capsys):
    cfg = _clean_settings / "roorient.yaml"
    cfg.write_text("# settings\nangle_unit: rad\nalpha: 2\n")
    code, out, err = run(EVERY_COMMAND[name], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{cfg}:3: 'alpha'" in err and "probability" in err


@pytest.mark.parametrize("name", sorted(EVERY_COMMAND))
def test_a_bad_environment_value_names_the_variable(name, monkeypatch, capsys):
    monkeypatch.setenv("ROORIENT_SIGMA0", "-1")
    code, out, err = run(EVERY_COMMAND[name], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and "ROORIENT_SIGMA0" in err


@pytest.mark.parametrize("name", sorted(EVERY_COMMAND))
def test_unknown_config_key_warns_in_every_command(name, _clean_settings, capsys):
    (_clean_settings / "roorient.yaml").write_text("bogus: 1\n")
    code, _, err = run(EVERY_COMMAND[name], capsys)
    assert code == 0 and "unknown config key 'bogus'" in err


# ------------------------------------------------------------------ (c)

G6 = str(SAMPLES / "gruber6.csv")
M20 = str(SAMPLES / "model20.csv")

#: (arguments, the two options the message must name); LAYOUT is a layout FILE,
#: RECORDS a JSON Lines result of adjust, SWEEP a design --sweep document
MEANINGLESS = [
    (["design", "--layout", "6", "--base", "200"], "--base", "--layout"),
    (["design", "--layout", "6", "--height", "100"], "--height", "--layout"),
    (["design", "--base", "200"], "--base", "--layout"),
    (["design", "--grid", "5,5", "--case", "A"], "--case", "--grid"),
    (["design", "--grid", "5,5", "--base", "90"], "--base", "--grid"),
    (["design", "--d", "40", "--e", "30", "--case", "A"], "--case", "--d/--e"),
    (["design", "LAYOUT", "--b", "80"], "--b", "FILE"),
    (["design", "LAYOUT", "--z", "100"], "--z", "FILE"),
    (["design", "LAYOUT", "--unit", "m"], "--unit", "FILE"),
    (["design", "LAYOUT", "--case", "A"], "--case", "FILE"),
    (["design", "--table1", "--layout", "6"], "--layout", "--table1"),
    (["design", "--table1", "--sigma0", "0.003"], "--sigma0", "--table1"),
    (["design", "--table1", "--angle-unit", "mgon"], "--angle-unit", "--table1"),
    (["design", "--table1", "--grid", "5,5"], "--grid", "--table1"),
    (["design", "--table1", "--steps", "5"], "--steps", "--table1"),
    (["design", "--table1", "LAYOUT"], "FILE", "--table1"),
    (["design", "--sweep", "--case", "A"], "--case", "--sweep"),
    (["design", "--sweep", "--sigma0", "0.003"], "--sigma0", "--sweep"),
    (["design", "--sweep", "--objective", "det"], "--objective", "--sweep"),
    (["design", "--layout", "6", "--steps", "5"], "--steps", "--layout"),
    (["design", "--layout", "6", "--objective", "det"], "--objective", "--layout"),
    (["design", "--optimize", "8", "--layout", "6"], "--layout", "--optimize"),
    (["design", "--optimize", "8", "--case", "A"], "--case", "--optimize"),
    (["design", "--optimize", "8", "--base", "90"], "--base", "--optimize"),
    (["design", "--optimize", "6", "LAYOUT", "--b", "80"], "--b", "--optimize"),
    (["design", "--optimize", "6", "LAYOUT", "--grid", "4,4"], "FILE", "--grid"),
    (["simulate", "--layout", "6", "--base", "200"], "--base", "--layout"),
    (["simulate", "--grid", "4,4", "--case", "A"], "--case", "--grid"),
    (["simulate", "LAYOUT", "--b", "80"], "--b", "FILE"),
    (["simulate", "--height", "100"], "--height", "--layout"),
    (["adjust", G6, "--summary", "--no-residuals"], "--no-residuals", "--summary"),
    (["plot", "--layout", "20", "--centre", "base", "-o", "x.svg"], "--centre", "--layout"),
    (["plot", "--layout", "20", "--snoop", "-o", "x.svg"], "--snoop", "--layout"),
    (["plot", "--layout", "20", "--scale", "2", "-o", "x.svg"], "--scale", "--layout"),
    (["plot", "--layout", "20", "--coords", G6, "-o", "x.svg"], "--coords", "--layout"),
    (["plot", G6, "--case", "A", "-o", "x.svg"], "--case", "CSV"),
    (["plot", M20, "--show", "mdb", "-o", "x.svg"], "--show", "CSV"),
    (["plot", M20, "--coords", G6, "-o", "x.svg"], "--coords", "CSV"),
    (["plot", M20, "--kind", "layout", "--scale", "2", "-o", "x.svg"], "--scale", "layout"),
    (["plot", "LAYOUT", "--centre", "base", "-o", "x.svg"], "--centre", "layout CSV"),
    (["plot", "LAYOUT", "--robust", "huber", "-o", "x.svg"], "--robust", "layout CSV"),
    (["plot", "LAYOUT", "--scale", "2", "-o", "x.svg"], "--scale", "layout CSV"),
    (["plot", "RECORDS", "--centre", "base", "-o", "x.svg"], "--centre", "adjust records"),
    (["plot", "RECORDS", "--snoop", "-o", "x.svg"], "--snoop", "adjust records"),
    (["plot", "RECORDS", "--base", "95", "-o", "x.svg"], "--base", "adjust records"),
    (["plot", "RECORDS", "--show", "mdb", "-o", "x.svg"], "--show", "adjust records"),
    (["plot", "SWEEP", "--sigma0", "0.003", "-o", "x.svg"], "--sigma0", "--sweep"),
    (["plot", "SWEEP", "--scale", "2", "-o", "x.svg"], "--scale", "--sweep"),
    (["plot", M20, "--format", "svg", "-o", "x.png"], "--format", "-o"),
]


@pytest.mark.parametrize("args,first,second", MEANINGLESS,
                         ids=[" ".join(Path(a).name for a in args) for args, _, _
                              in MEANINGLESS])
def test_a_meaningless_flag_is_a_usage_error_naming_both(
        args, first, second, _clean_settings, capsys):
    work = _clean_settings
    files = {"LAYOUT": _layout_file(work)}
    if "RECORDS" in args:
        _, out, _ = run(["adjust", M20, "--format", "jsonl"], capsys)
        (work / "rec.jsonl").write_text(out)
        files["RECORDS"] = str(work / "rec.jsonl")
    if "SWEEP" in args:
        _, out, _ = run(["design", "--sweep", "--steps", "3", "--format", "json"], capsys)
        (work / "sweep.json").write_text(out)
        files["SWEEP"] = str(work / "sweep.json")
    argv = [files.get(a, a) for a in args]
    code, out, err = run(argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert first in err and second in err, err
    assert not (work / "x.svg").exists() and not (work / "x.png").exists()


def test_the_same_values_in_a_config_file_are_not_errors(_clean_settings, capsys):
    (_clean_settings / "roorient.yaml").write_text(
        "base: 200\nheight: 100\ncentre: base\nsnoop: true\nsigma0: 0.003\nangle_unit: mgon\n")
    for args in (["design", "--layout", "6"], ["design", "--table1"], ["design", "--sweep"],
                 ["simulate", "--layout", "6", "--seed", "1"],
                 ["plot", "--layout", "20", "-o", "x.svg"]):
        code, _, err = run(args, capsys)
        assert code == 0, (args, err)


@pytest.mark.parametrize("args", [
    ["design", "--layout", "6", "--case", "A", "--b", "80", "--k", "70", "--z", "150",
     "--unit", "m", "--sigma0", "0.003", "--angle-unit", "gon"],
    ["design", "--grid", "4,4", "--b", "80", "--z", "150"],
    ["design", "--table1", "--b", "80", "--k", "70", "--z", "150"],
    ["design", "--sweep", "--steps", "3", "--b", "80"],
    ["design", "--optimize", "6", "--grid", "4,4", "--objective", "det", "--sigma0", "0.003"],
    ["design", "LAYOUT", "--base", "95", "--height", "140", "--sigma0", "0.003"],
    ["simulate", "LAYOUT", "--base", "95", "--seed", "2", "--relief", "3"],
    ["plot", "--layout", "20", "--case", "A", "--base", "80", "--show", "mdb", "--sigma0",
     "0.003", "--alpha0", "0.01", "--beta", "0.9", "-o", "x.svg"],
    ["plot", M20, "--centre", "base", "--snoop", "--sigma0", "0.003", "--scale", "2",
     "--method", "qr", "-o", "x.svg"],
    ["plot", "LAYOUT", "--show", "mdb", "--sigma0", "0.003", "-o", "x.svg"],
])
def test_the_options_a_mode_uses_are_accepted(args, _clean_settings, capsys):
    argv = [_layout_file(_clean_settings) if a == "LAYOUT" else a for a in args]
    code, _, err = run(argv, capsys)
    assert code == 0, err


# ------------------------------------------------------------------ (d)


def _imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, [names]) of every import in ``path``, also those inside functions."""
    out: list[tuple[str, list[str]]] = []
    package = "roorient.cli"
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.extend((a.name, []) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            out.append((base, [a.name for a in node.names]))
    return out


def _cli_modules() -> dict[str, Path]:
    return {f"roorient.cli.{p.stem}": p for p in sorted(CLI.glob("*.py"))
            if p.stem != "__init__"}


#: plot_input reads the CSV header with io.parallax's helpers until the one table reader
#: serves it.  The tests below allow no other exception.
KNOWN_MAIN_IMPORTS: set[str] = set()
KNOWN_PRIVATE = {("roorient.cli.plot_input", "roorient.io.parallax._detect_delimiter"),
                 ("roorient.cli.plot_input", "roorient.io.parallax._split")}


def test_no_command_module_imports_main():
    commands = {target.split(":")[0] for target in COMMANDS.values()}
    offenders = {mod for mod, path in _cli_modules().items() if mod != "roorient.cli.main"
                 and any(m == "roorient.cli.main" for m, _ in _imports(path))}
    assert not offenders & commands
    assert offenders <= KNOWN_MAIN_IMPORTS


def test_no_private_names_across_modules_of_cli():
    found = set()
    for mod, path in _cli_modules().items():
        for m, names in _imports(path):
            if m.startswith("roorient") and m != mod:
                found |= {(mod, f"{m}.{n}") for n in names if n.startswith("_")
                          and not n.startswith("__")}
                if any(part.startswith("_") for part in m.split(".")):
                    found.add((mod, m))
    assert found <= KNOWN_PRIVATE, found - KNOWN_PRIVATE


def test_no_import_cycle_in_cli():
    modules = _cli_modules()
    graph = {mod: {m for m, _ in _imports(path) if m in modules and m != mod}
             for mod, path in modules.items()}
    # from-imports of a submodule ("from roorient.cli import settings") count too
    for mod, path in modules.items():
        for m, names in _imports(path):
            if m == "roorient.cli":
                graph[mod] |= {f"roorient.cli.{n}" for n in names} & set(modules)
    # cli.main reaches the commands through COMMANDS (importlib at run time)
    graph["roorient.cli.main"] |= {t.split(":")[0] for t in COMMANDS.values()}
    state: dict[str, int] = {}

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt):] + [nxt] if nxt in stack else [node, nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = 2

    for mod in sorted(graph):
        if mod not in state:
            visit(mod, [mod])


# ------------------------------------------------- option values (issue 17, F20)


@pytest.mark.parametrize("args,flag", [
    (["adjust", G6, "--centre", "1e308,0,0"], "--centre"),
    (["adjust", G6, "--centre", "nan,0,0"], "--centre"),
    (["plot", G6, "--centre", "45,inf,0", "-o", "x.svg"], "--centre"),
    (["adjust", G6, "--alpha0", "1e-17"], "--alpha0"),
    (["adjust", G6, "--alpha", "1e-16"], "--alpha"),
    (["adjust", G6, "--beta", "1"], "--beta"),
    (["plot", "--layout", "20", "--alpha0", "1e-17", "-o", "x.svg"], "--alpha0"),
    (["adjust", G6, "--base", "inf"], "--base"),
    (["adjust", G6, "--base", "1e100"], "--base"),
    (["adjust", G6, "--height", "inf"], "--height"),
    (["adjust", G6, "--sigma0", "inf"], "--sigma0"),
    (["orient", str(SAMPLES / "orient_pair.csv"), "--sigma0", "nan"], "--sigma0"),
    (["design", "--sigma0", "-1"], "--sigma0"),
    (["design", "--z", "1e-200"], "--z"),
    (["design", "--b", "1e100"], "--b"),
    (["design", "--k", "1e100", "--grid", "4,4"], "--k"),
    (["design", "--d", "nan"], "--d"),
    (["design", "--sweep", "--z", "0"], "--z"),
    (["simulate", "--b", "-90"], "--b"),
    (["simulate", "LAYOUT", "--base", "inf"], "--base"),
])
def test_a_bad_option_value_names_the_option(args, flag, _clean_settings, capsys):
    argv = [_layout_file(_clean_settings) if a == "LAYOUT" else a for a in args]
    code, out, err = run(argv, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert f"'{flag}'" in err and "internal error" not in err and "layout" not in err


@pytest.mark.parametrize("args", [
    ["adjust", G6, "--alpha0", "1e-12"], ["adjust", G6, "--beta", "0.999999999999"],
    ["adjust", G6, "--base", "1e12"], ["adjust", G6, "--sigma0", "1e-300"],
    ["design", "--b", "1e12", "--k", "1e12", "--z", "1e-12"],
    ["design", "--b", "1e-12", "--k", "1e-12", "--z", "1e12"],
    # (a grid 1e24 times longer than wide is undetermined for adjust's rank test, which
    # design now shares: the extremes of each option, on a layout of sensible shape)
    ["design", "--grid", "5,5", "--b", "1e12", "--k", "1e12", "--z", "1e12"],
    ["design", "--grid", "5,5", "--b", "1e-12", "--k", "1e-12", "--z", "1e-12"],
])
def test_the_limits_themselves_are_accepted(args, capsys):
    code, _, err = run([*args, "--format", "json"], capsys)
    assert code == 0, err


def test_config_values_obey_the_same_limits(_clean_settings, capsys):
    cfg = _clean_settings / "roorient.yaml"
    cfg.write_text("base: 90\ncentre: 1e308,0,0\n")
    code, _, err = run(["adjust", G6], capsys)
    assert code == 2 and f"{cfg}:2: 'centre'" in err and err.count("\n") == 1
    cfg.write_text("alpha0: 1e-17\n")
    code, _, err = run(["design", "--layout", "6"], capsys)
    assert code == 2 and f"{cfg}:1: 'alpha0'" in err


def test_the_length_limit_is_the_readers():
    from roorient.cli.config import KEYS, max_length
    from roorient.io.parallax import MAX_MAGNITUDE

    assert max_length() == MAX_MAGNITUDE
    limit = f"{MAX_MAGNITUDE:.0e}".replace("e+", "e")  # the messages say 1e12
    assert limit in KEYS["base"][1] and limit in KEYS["centre"][1]
    assert limit in options.LAYOUT_LENGTH.expected


def test_plot_refuses_a_meaningless_flag_before_adjusting(capsys):
    # the model of this file fails; a flag no CSV can use is refused before it is adjusted
    bad = str(ROOT / "tests" / "corpus" / "too_few_points.csv")
    code, _, err = run(["plot", bad, "-o", "x.svg"], capsys)
    assert code == 1 and "failed" in err
    for flag in (["--coords", G6], ["--case", "A"]):
        code, _, err = run(["plot", bad, *flag, "-o", "x.svg"], capsys)
        assert code == 2 and err.count("\n") == 1 and flag[0] in err and "CSV" in err
