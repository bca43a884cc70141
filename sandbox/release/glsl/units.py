"""A shader as the minifier's passes see it: a list of units, each a code token (a string) or a
preprocessor directive kept apart (on its own line when written back). Comments are gone
before this; `tokens` and `join_tokens` live in sandbox/release/glsl/minify.py."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

_DIRECTIVE = re.compile(r"^\s*#\s*(\w*)(.*)$")
_MACRO_HEAD = re.compile(r"\s*(\w+)(\([^)]*\))?")
_NAME = re.compile(r"\s*(\w+)")


@dataclass
class Directive:
    """One preprocessor line: `name` (define, if, version, ...); for define, undef, ifdef and
    ifndef the macro it names; a function-like macro's parameters; the tokens of a define's
    body or an if/elif's expression; the rest of any other directive, spaces collapsed."""

    name: str
    macro: str = ""
    params: list[str] | None = None
    body: list[str] = field(default_factory=list)
    raw: str = ""


Unit = str | Directive


def parse(text: str, tokens: Callable[[str], list[str]]) -> list[Unit]:
    """The units of comment-free `text` (`tokens` splits code into GLSL tokens); `#line`
    directives are dropped."""
    out: list[Unit] = []
    for line in text.split("\n"):
        match = _DIRECTIVE.match(line)
        if match is None:
            out.extend(tokens(line))
            continue
        name, rest = match.groups()
        if name == "line":
            continue
        directive = Directive(name)
        if name == "define":
            head = _MACRO_HEAD.match(rest)
            if head is None:
                directive.raw = " ".join(rest.split())
            else:
                directive.macro = head.group(1)
                if head.group(2):
                    inside = head.group(2)[1:-1]
                    directive.params = [p.strip() for p in inside.split(",") if p.strip()]
                directive.body = tokens(rest[head.end() :])
        elif name in ("undef", "ifdef", "ifndef") and _NAME.match(rest):
            directive.macro = _NAME.match(rest).group(1)
        elif name in ("if", "elif"):
            directive.body = tokens(rest)
        else:
            directive.raw = " ".join(rest.split())
        out.append(directive)
    return out


def write(units: Iterable[Unit], join: Callable[[list[str]], str]) -> str:
    """The units as text: code tokens joined (`join`) on a line between directive lines."""
    lines: list[str] = []
    code: list[str] = []
    for unit in units:
        if isinstance(unit, str):
            code.append(unit)
            continue
        if code:
            lines.append(join(code))
            code = []
        lines.append(_directive_text(unit, join))
    if code:
        lines.append(join(code))
    return "\n".join(lines) + "\n"


def _directive_text(d: Directive, join: Callable[[list[str]], str]) -> str:
    if d.name == "define" and d.macro:
        head = d.macro + ("" if d.params is None else f"({','.join(d.params)})")
        return f"#define {head} {join(d.body)}".rstrip()
    if d.name in ("if", "elif"):
        return f"#{d.name} {join(d.body)}"
    if d.macro:
        return f"#{d.name} {d.macro}"
    return f"#{d.name} {d.raw}".rstrip()


def identifiers(units: Iterable[Unit]) -> Iterable[str]:
    """Every identifier the units use: in code, and in directives' macros, parameters and
    bodies (not in the raw rest of #version, #extension or #pragma)."""
    for unit in units:
        items = [unit] if isinstance(unit, str) else [unit.macro, *(unit.params or []), *unit.body]
        for item in items:
            if item and (item[0].isalpha() or item[0] == "_"):
                yield item
