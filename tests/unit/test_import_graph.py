"""The package's import graph: no circle, and no arrow up the layers (docs/architecture.md).

Every `import` inside `sandbox/` counts, also the ones inside functions (a lazy import still
ties two modules together). The command layer (cli, live/app, live/ui/panel_ui) and the
release's C data (release/data.py and its parts) were circles once; they lean on leaf modules
now (live/shortcuts, cli/headless, release/c_literal, release/part)."""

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
    assert "sandbox.cli.commands" in graph["sandbox.cli"]  # the graph is read at all
    assert circles(graph) == []


def test_the_command_layer_leans_on_leaves():
    graph = import_graph()
    for name in (
        "sandbox.live.shortcuts",
        "sandbox.cli.headless",
        "sandbox.release.c_literal",
        "sandbox.release.part",
    ):
        assert name in graph, name
        assert not graph[name] & {
            "sandbox.cli",
            "sandbox.cli.commands",
            "sandbox.cli.release_commands",
            "sandbox.live.app",
            "sandbox.live.ui.panel_ui",
            "sandbox.release.data",
        }, name


# The package's layers, lowest first: a module imports only from its own layer's package or
# from lower layers (packages that share a layer do not import each other).
LAYERS: tuple[tuple[str, ...], ...] = (
    ("core",),
    ("procgen",),
    ("audio", "timeline"),
    ("files", "gl"),
    ("render",),
    ("engine",),
    ("release",),
    ("live",),
    ("cli",),
)
RANK = {package: rank for rank, packages in enumerate(LAYERS) for package in packages}
# Layers a person reads and tests without a GL context or a window.
NO_GL_LAYERS = ("core", "procgen", "audio", "timeline", "files")
GL_AND_UI = ("moderngl", "moderngl_window", "imgui_bundle", "pyglet")


def package_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and parts[1] in RANK) else None


def upward_arrows(graph: dict[str, set[str]]) -> list[str]:
    arrows = []
    for module, imports in sorted(graph.items()):
        mine = package_of(module)
        for other in sorted(imports):
            theirs = package_of(other)
            if mine is None or theirs is None or mine == theirs:
                continue
            if RANK[theirs] >= RANK[mine]:
                arrows.append(f"{module} -> {other}")
    return arrows


def test_every_module_lives_in_a_layer():
    graph = import_graph()
    loose = [m for m in graph if m not in ("sandbox", "sandbox.__main__") and package_of(m) is None]
    assert loose == []
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert top == ["__init__.py", "__main__.py"]


def test_the_layer_checker_sees_an_upward_arrow():
    assert upward_arrows({"sandbox.files.scenes": {"sandbox.gl.source"}}) == [
        "sandbox.files.scenes -> sandbox.gl.source"
    ]
    assert upward_arrows({"sandbox.render.scene": {"sandbox.gl.source"}}) == []


def test_no_module_imports_a_higher_layer():
    assert upward_arrows(import_graph()) == []


def external_imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_the_lower_layers_never_touch_gl_or_the_window():
    offenders = {
        module: sorted(external_imports(path) & set(GL_AND_UI))
        for module, path in module_files().items()
        if package_of(module) in NO_GL_LAYERS and external_imports(path) & set(GL_AND_UI)
    }
    assert offenders == {}
