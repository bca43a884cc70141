"""The code of a shader as the GLSL preprocessor leaves it: object-like and function-like macros
expanded, `##` pastes joined, `#define`/`#undef` taken in order. The minifier's renaming uses
it to know every identifier a program really has (a paste makes names no token spells) and to
check that a renamed shader still preprocesses to the same program (sandbox/release/glsl/
rename.py). Conditionals are not evaluated here: both branches count, which only makes the
set of names larger."""

from __future__ import annotations

from collections.abc import Sequence

from sandbox.release.glsl.units import Directive, Unit

_DEPTH = 64  # a macro expansion deeper than this is left unexpanded (the driver reports it)


def expand(units: Sequence[Unit], pasted: set[str] | None = None) -> list[str]:
    """The code tokens of `units` with every macro use expanded by the definitions in force;
    the tokens `##` made are added to `pasted`."""
    made = pasted if pasted is not None else set()
    macros: dict[str, Directive] = {}
    out: list[str] = []
    chunk: list[str] = []
    for unit in units:
        if isinstance(unit, str):
            chunk.append(unit)
            continue
        out += _expand(chunk, macros, frozenset(), 0, made)
        chunk = []
        if unit.name == "define" and unit.macro:
            macros[unit.macro] = unit
        elif unit.name == "undef":
            macros.pop(unit.macro, None)
    return out + _expand(chunk, macros, frozenset(), 0, made)


def pastes(units: Sequence[Unit]) -> bool:
    """Whether any macro of `units` pastes tokens (`##`)."""
    return any(isinstance(u, Directive) and "##" in u.body for u in units)


def _expand(
    tokens: Sequence[str],
    macros: dict[str, Directive],
    hidden: frozenset[str],
    depth: int,
    made: set[str],
) -> list[str]:
    if depth > _DEPTH:
        return list(tokens)
    out: list[str] = []
    i = 0
    while i < len(tokens):
        token = tokens[i]
        macro = macros.get(token)
        if macro is None or token in hidden:
            out.append(token)
            i += 1
            continue
        if macro.params is None:
            body = _paste(list(macro.body), made)
            out += _expand(body, macros, hidden | {token}, depth + 1, made)
            i += 1
            continue
        args, after = _arguments(tokens, i + 1)
        if args is None:  # a function-like macro's name without `(`: just a name
            out.append(token)
            i += 1
            continue
        body = _substitute(macro, args, macros, hidden, depth, made)
        out += _expand(body, macros, hidden | {token}, depth + 1, made)
        i = after
    return out


def _arguments(tokens: Sequence[str], start: int) -> tuple[list[list[str]] | None, int]:
    """The arguments of a macro call whose `(` is at `start`, and the index after its `)`."""
    if start >= len(tokens) or tokens[start] != "(":
        return None, start
    args: list[list[str]] = [[]]
    depth = 0
    for i in range(start + 1, len(tokens)):
        token = tokens[i]
        if token == ")" and depth == 0:
            return ([] if args == [[]] else args), i + 1
        if token == "," and depth == 0:
            args.append([])
            continue
        depth += token in "([{"
        depth -= token in ")]}"
        args[-1].append(token)
    return None, start  # unclosed: the driver reports it


def _substitute(
    macro: Directive,
    args: list[list[str]],
    macros: dict[str, Directive],
    hidden: frozenset[str],
    depth: int,
    made: set[str],
) -> list[str]:
    """The body of `macro` with its parameters replaced: an argument beside `##` as written,
    any other expanded first (as C's preprocessor does)."""
    params = macro.params or []
    body = macro.body
    out: list[str] = []
    for k, token in enumerate(body):
        if token not in params:
            out.append(token)
            continue
        index = params.index(token)
        arg = args[index] if index < len(args) else []
        beside_paste = (k and body[k - 1] == "##") or (k + 1 < len(body) and body[k + 1] == "##")
        out += arg if beside_paste else _expand(arg, macros, hidden, depth + 1, made)
    return _paste(out, made)


def _paste(tokens: list[str], made: set[str]) -> list[str]:
    """`a ## b` joined into `ab` (an empty side pastes nothing), each join added to `made`."""
    out: list[str] = []
    i = 0
    while i < len(tokens):
        if tokens[i] == "##" and i + 1 < len(tokens):
            right = tokens[i + 1]
            out.append(out.pop() + right if out else right)
            made.add(out[-1])
            i += 2
            continue
        out.append(tokens[i])
        i += 1
    return out
