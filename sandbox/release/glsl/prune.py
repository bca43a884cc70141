"""Dead code out of one expanded shader: the functions `main` never reaches, and the global
constants, variables and macros nothing kept reads. An included library brings every function
it has into every program that includes it; the driver drops the unused ones when it compiles,
but they would still be in the intro's bytes.

The top level is split into items: a function definition (a name, `(`, `)`, then a body in
braces), a function prototype, a statement up to its `;` (global declarations; interface
declarations with in/out/uniform, structs and `precision` always stay), or a directive. Kept
are `main`, what can never go, and, until nothing changes, every item whose name a kept item
uses (overloads of a name go or stay together). Directives other than `#define` always stay,
and whatever they name stays with them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from sandbox.release.glsl.names import is_reserved
from sandbox.release.glsl.units import Directive, Unit, identifiers

INTERFACE = frozenset(
    ("in", "out", "inout", "uniform", "attribute", "varying", "buffer", "shared", "layout",
     "flat", "smooth", "noperspective", "centroid", "sample", "patch")
)  # fmt: skip
ALWAYS = frozenset(("struct", "precision", "invariant", "precise"))


@dataclass
class _Item:
    units: list[Unit]
    names: set[str] = field(default_factory=set)  # what it defines ({} for what always stays)
    root: bool = False


def prune(units: Sequence[Unit]) -> list[Unit]:
    """`units` without the items no kept item uses (see the module docstring)."""
    items = _items(units)
    used: set[str] = set()
    kept = [item.root for item in items]
    for item in items:
        if item.root:
            used.update(identifiers(item.units))
    changed = True
    while changed:
        changed = False
        for i, item in enumerate(items):
            if not kept[i] and item.names & used:
                kept[i] = changed = True
                used.update(identifiers(item.units))
    return [unit for item, keep in zip(items, kept, strict=True) if keep for unit in item.units]


def _items(units: Sequence[Unit]) -> list[_Item]:
    items: list[_Item] = []
    current: list[Unit] = []
    depth = 0  # of braces and parentheses
    for unit in units:
        if isinstance(unit, Directive):
            if depth == 0 and not current:
                define = unit.name == "define" and unit.macro
                items.append(_Item([unit], {unit.macro} if define else set(), root=not define))
            else:
                current.append(unit)  # inside a statement or a body: part of it
            continue
        current.append(unit)
        if unit in "({[":
            depth += 1
        elif unit in ")}]":
            depth -= 1
        if depth == 0 and (unit == ";" or (unit == "}" and _is_function(current))):
            items.append(_classify(current))
            current = []
    if current:
        items.append(_Item(current, root=True))  # unfinished: leave it to the driver
    return items


def _code(units: Sequence[Unit]) -> list[str]:
    return [u for u in units if isinstance(u, str)]


def _is_function(units: Sequence[Unit]) -> bool:
    """A definition: ... name ( ... ) { ... } with the body's brace the first at depth 0."""
    code = _code(units)
    if "{" not in code or "(" not in code:
        return False
    paren, brace = code.index("("), code.index("{")
    if paren > brace or paren == 0 or code[0] in ALWAYS or code[0] in INTERFACE:
        return False
    closing = _matching(code, paren)
    return closing is not None and closing + 1 == brace


def _matching(code: Sequence[str], opening: int) -> int | None:
    depth = 0
    for i in range(opening, len(code)):
        depth += code[i] == "("
        depth -= code[i] == ")"
        if depth == 0:
            return i
    return None


def _classify(units: list[Unit]) -> _Item:
    code = _code(units)
    if not code or code[0] in ALWAYS or code[0] in INTERFACE or code[0] == ";":
        return _Item(units, root=True)
    if "(" in code and code.index("(") > 0:
        name = code[code.index("(") - 1]
        declaration = not ("=" in code and code.index("=") < code.index("("))
        if declaration and _is_name(name):  # a function or its prototype
            return _Item(units, {name}, root=name == "main")
    names = _declared(code)
    return _Item(units, names) if names else _Item(units, root=True)


def _declared(code: Sequence[str]) -> set[str]:
    """The names a global declaration statement declares: at depth 0, each identifier followed
    by `=`, `,`, `;` or `[`."""
    found: set[str] = set()
    depth = 0
    for i, token in enumerate(code[:-1]):
        if token in "([{":
            depth += 1
        elif token in ")]}":
            depth -= 1
        elif depth == 0 and _is_name(token) and code[i + 1] in ("=", ",", ";", "["):
            found.add(token)
    return found


def _is_name(token: str) -> bool:
    return (token[0].isalpha() or token[0] == "_") and not is_reserved(token)
