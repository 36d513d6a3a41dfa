"""The shape of the package (STYLE.md): one-way imports, no private names across
modules, small modules, a library free of the CLI's dependencies.

The package is parsed with ``ast``; nothing is imported.  Imports under
``if TYPE_CHECKING:`` are for type checkers only and are not counted; every other
import is, including those inside functions (a lazy import is still a dependency).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "roorient"
#: "a file that grows past ~400 lines is two ideas"
MAX_LINES = 400
#: what the library (everything outside roorient/cli) may import from outside the
#: standard library
LIBRARY_THIRD_PARTY: dict[str, set[str] | None] = {
    "numpy": None,  # anywhere
    "matplotlib": {"roorient.plot.canvas", "roorient.plot.draw"},  # inside functions
    "yaml": {"roorient.io.manifest", "roorient.io.camera", "roorient.io.yaml_guard"},  # readers
    # an optional accelerator with a fallback giving the same text (tests/test_record_spelling)
    "orjson": {"roorient.template"},
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _walk(tree: ast.AST):
    """Every node, skipping the bodies of ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        yield node
        stack.extend(ast.iter_child_nodes(node))


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    is_pkg = MODULES[module].name == "__init__.py"
    base = module.split(".")
    base = base if is_pkg else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str) -> list[tuple[str, str | None, int]]:
    """(imported module, imported name or None, line) of every import in ``module``."""
    tree = ast.parse(MODULES[module].read_text("utf-8"))
    out: list[tuple[str, str | None, int]] = []
    for node in _walk(tree):
        if isinstance(node, ast.Import):
            out.extend((a.name, None, node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            for a in node.names:
                sub = f"{target}.{a.name}"
                if sub in MODULES:  # `from pkg import module`
                    out.append((sub, None, node.lineno))
                else:
                    out.append((target, a.name, node.lineno))
    return out


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for m in MODULES:
        for target, _, _ in _imports(m):
            if target in MODULES and target != m:
                graph[m].add(target)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _ancestor(a: str, b: str) -> bool:
    """Whether package ``a`` contains ``b`` (importing a package's own parts is no cycle
    of ideas: the package __init__ only documents them)."""
    return b.startswith(a + ".")


def test_no_import_cycles():
    graph = _graph()
    for m in graph:
        graph[m] = {t for t in graph[m] if not _ancestor(t, m) and not _ancestor(m, t)}
    assert _cycles(graph) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def _private(name: str | None) -> bool:
    return bool(name) and name.startswith("_") and not name.startswith("__")


def test_no_private_names_imported_across_modules():
    bad = []
    for m in MODULES:
        tree = ast.parse(MODULES[m].read_text("utf-8"))
        aliases: dict[str, str] = {}  # local name -> roorient module
        for target, name, line in _imports(m):
            if target.startswith("roorient") and target != m and _private(name):
                bad.append(f"{m}:{line} imports {target}.{name}")
        for node in _walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _resolve(m, node)
                for a in node.names:
                    if f"{target}.{a.name}" in MODULES:
                        aliases[a.asname or a.name] = f"{target}.{a.name}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in MODULES and a.asname:
                        aliases[a.asname] = a.name
        for node in _walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and aliases[node.value.id] != m
                    and _private(node.attr)):
                bad.append(f"{m}:{node.lineno} uses {aliases[node.value.id]}.{node.attr}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_module_is_small(module):
    lines = len(MODULES[module].read_text("utf-8").splitlines())
    assert lines <= MAX_LINES, f"{module} has {lines} lines; split it (STYLE.md)"


def test_library_depends_on_numpy_only():
    import sys

    std = set(sys.stdlib_module_names)
    bad = []
    for m in MODULES:
        if m == "roorient.cli" or m.startswith("roorient.cli."):
            continue
        for target, _, line in _imports(m):
            top = target.split(".")[0]
            if top in ("roorient", "__future__") or top in std:
                continue
            allowed = LIBRARY_THIRD_PARTY.get(top, set())
            if allowed is not None and m not in allowed:
                bad.append(f"{m}:{line} imports {target}")
    assert not bad, "\n".join(bad)


def test_no_module_is_named_after_a_top_level_export():
    """STYLE.md: no library module named ``core`` or ``api``, nor after a function that
    the package exports (``roorient.adjust`` must be the function, not a module).  The
    command modules of roorient/cli are named after their commands, as in rio."""
    import roorient

    leaves = {m.rsplit(".", 1)[-1] for m in MODULES if not m.startswith("roorient.cli")}
    assert not leaves & {"core", "api"}
    assert not leaves & set(roorient.__all__)
