"""The package's import graph has no circle: every `import` inside `sandbox/` counts, also the
ones inside functions (a lazy import still ties two modules together). The command layer
(cli, commands, release_commands, app, ui/panel_ui) and the release's C data (release/data.py
and its parts) were circles once; they lean on leaf modules now (shortcuts, headless,
release/c_literal, release/part)."""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import sandbox

PACKAGE = Path(sandbox.__file__).resolve().parent


def module_files() -> dict[str, Path]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = ["sandbox", *path.relative_to(PACKAGE).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        modules[".".join(parts)] = path
    return modules


def imported(module: str, path: Path, modules: dict[str, Path]) -> Iterator[str]:
    """The package's modules that `module` imports anywhere in its text."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names if alias.name in modules)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                prefix = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*prefix, *([base] if base else [])])
            for alias in node.names:
                if f"{base}.{alias.name}" in modules:
                    yield f"{base}.{alias.name}"
                elif base in modules:
                    yield base


def import_graph() -> dict[str, set[str]]:
    modules = module_files()
    return {m: set(imported(m, p, modules)) - {m} for m, p in modules.items()}


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_circle_finder_finds_a_circle():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_package_has_no_import_circle():
    graph = import_graph()
    assert "sandbox.commands" in graph["sandbox.cli"]  # the graph is read at all
    assert circles(graph) == []


def test_the_command_layer_leans_on_leaves():
    graph = import_graph()
    for leaf in ("shortcuts", "headless", "release.c_literal", "release.part"):
        name = f"sandbox.{leaf}"
        assert name in graph, name
        assert not graph[name] & {
            "sandbox.cli",
            "sandbox.commands",
            "sandbox.release_commands",
            "sandbox.app",
            "sandbox.ui.panel_ui",
            "sandbox.release.data",
        }, name
