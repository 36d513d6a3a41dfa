"""The table reader's modules (roorient/io and the readers' callers): no import cycle,
no import of another module's private names, and the fast path built on the table
reader's public functions (issue 11, items 3 and 4).  Parsed with ``ast``."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import roorient

PACKAGE = Path(roorient.__file__).parent
CHECKED = sorted((PACKAGE / "io").glob("*.py")) + [
    PACKAGE / "cli" / "plot_input.py", PACKAGE / "cli" / "design.py",
    PACKAGE / "design" / "layouts.py",
]


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, names) of every ``import`` and ``from ... import`` in a file."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out.extend((a.name, []) for a in node.names)
    return out


def test_no_private_names_imported_from_another_module():
    bad = []
    for path in CHECKED:
        for module, names in imports(path):
            if module.startswith("roorient"):
                bad += [f"{module_name(path)}: {module}.{n}" for n in names if n.startswith("_")]
                if any(part.startswith("_") for part in module.split(".")):
                    bad.append(f"{module_name(path)}: {module}")
    assert bad == []


def test_no_import_cycle_among_the_io_modules():
    graph: dict[str, set[str]] = {}
    for path in sorted((PACKAGE / "io").glob("*.py")):
        deps = set()
        for module, names in imports(path):
            if module.startswith("roorient.io"):
                deps.add(module)
                deps.update(f"{module}.{n}" for n in names)  # from roorient.io import table
        graph[module_name(path)] = deps
    graph = {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}
    done: set[str] = set()

    def visit(m: str, stack: list[str]) -> None:
        assert m not in stack, " -> ".join([*stack[stack.index(m):], m])
        if m in done:
            return
        for d in sorted(graph[m]):
            visit(d, [*stack, m])
        done.add(m)

    for m in graph:
        visit(m, [])


def test_the_fast_path_uses_the_table_reader_not_a_copy():
    """io.fast and io.clean_chunk define no number, blank-row or id rule of their own."""
    for name in ("fast.py", "clean_chunk.py"):
        src = (PACKAGE / "io" / name).read_text(encoding="utf-8")
        for own in (r"1e12", r"(?<![_\w])float\(", r"MAX_MAGNITUDE =", r"MAX_LINE =",
                    r"startswith\(b?\"#\"\)", r"META_RE"):
            assert not re.search(own, src), (name, own)
        assert "table." in src
