"""Conditional compilation resolved ahead of the driver: `#if`, `#ifdef`, `#ifndef`, `#elif`,
`#else` and `#endif` evaluated with the program's own `#define`s (the slot's defines are among
them once expanded), the inactive branches dropped, so that the pruning pass sees one program.

What the GLSL preprocessor does, for what shaders here use: `defined NAME`, object-like macros
(expanded, then integers), and C's integer operators (`?:` included, `/` and `%` truncating).
Anything else (a function-like macro in a condition, an identifier that is no macro, a float)
raises Unresolved, and the minifier keeps every directive for the driver to evaluate."""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from sandbox.release.glsl.units import Directive, Unit

CONDITIONALS = ("if", "ifdef", "ifndef", "elif", "else", "endif")


class Unresolved(Exception):
    """A condition this evaluator does not handle."""


def resolve(units: Sequence[Unit]) -> list[Unit]:
    """The units with every conditional directive and inactive branch removed."""
    macros: dict[str, Directive] = {}
    out: list[Unit] = []
    # One entry per open #if: (this branch is active, some branch was taken, enclosing active)
    stack: list[tuple[bool, bool, bool]] = []
    active = True
    for unit in units:
        if isinstance(unit, str):
            if active:
                out.append(unit)
            continue
        name = unit.name
        if name in ("if", "ifdef", "ifndef"):
            taken = active and _condition(unit, macros)
            stack.append((taken, taken, active))
        elif name == "elif":
            if not stack:
                raise Unresolved("#elif without #if")
            _, done, outer = stack.pop()
            taken = outer and not done and _condition(unit, macros)
            stack.append((taken, done or taken, outer))
        elif name == "else":
            if not stack:
                raise Unresolved("#else without #if")
            _, done, outer = stack.pop()
            stack.append((outer and not done, True, outer))
        elif name == "endif":
            if not stack:
                raise Unresolved("#endif without #if")
            stack.pop()
        elif active:
            if name == "define" and unit.macro:
                macros[unit.macro] = unit
            elif name == "undef":
                macros.pop(unit.macro, None)
            out.append(unit)
        active = stack[-1][0] if stack else True
    if stack:
        raise Unresolved("#if without #endif")
    return out


def _condition(d: Directive, macros: dict[str, Directive]) -> bool:
    if d.name == "ifdef":
        return d.macro in macros
    if d.name == "ifndef":
        return d.macro not in macros
    return _Expression(_expand(d.body, macros)).value() != 0


def _expand(tokens: Sequence[str], macros: dict[str, Directive], depth: int = 0) -> list[str]:
    """`defined` resolved, object-like macros replaced by their (expanded) bodies."""
    if depth > 32:
        raise Unresolved("macros nest too deep")
    out: list[str] = []
    i = 0
    while i < len(tokens):
        token = tokens[i]
        if token == "defined":
            if tokens[i + 1 : i + 2] == ["("] and tokens[i + 3 : i + 4] == [")"]:
                name, i = tokens[i + 2], i + 4
            elif i + 1 < len(tokens):
                name, i = tokens[i + 1], i + 2
            else:
                raise Unresolved("defined without a name")
            out.append("1" if name in macros else "0")
            continue
        macro = macros.get(token)
        if macro is not None:
            if macro.params is not None:
                raise Unresolved(f"function-like macro {token} in a condition")
            out += _expand(macro.body, macros, depth + 1)
        else:
            out.append(token)
        i += 1
    return out


class _Expression:
    """C's integer constant expressions, by precedence climbing."""

    BINARY: ClassVar[dict[str, int]] = {
        "*": 10, "/": 10, "%": 10, "+": 9, "-": 9, "<<": 8, ">>": 8, "<": 7, ">": 7, "<=": 7,
        ">=": 7, "==": 6, "!=": 6, "&": 5, "^": 4, "|": 3, "&&": 2, "||": 1,
    }  # fmt: skip

    def __init__(self, tokens: list[str]) -> None:
        self.tokens, self.at = tokens, 0

    def value(self) -> int:
        result = self._ternary()
        if self.at != len(self.tokens):
            raise Unresolved(f"unexpected {self.tokens[self.at]!r} in a condition")
        return result

    def _peek(self) -> str | None:
        return self.tokens[self.at] if self.at < len(self.tokens) else None

    def _take(self) -> str:
        token = self._peek()
        if token is None:
            raise Unresolved("a condition ends early")
        self.at += 1
        return token

    def _ternary(self) -> int:
        condition = self._binary(1)
        if self._peek() != "?":
            return condition
        self._take()
        yes = self._ternary()
        if self._take() != ":":
            raise Unresolved("? without :")
        no = self._ternary()
        return yes if condition else no

    def _binary(self, lowest: int) -> int:
        left = self._unary()
        while (op := self._peek()) in self.BINARY and self.BINARY[op] >= lowest:
            self._take()
            right = self._binary(self.BINARY[op] + 1)
            left = _apply(op, left, right)
        return left

    def _unary(self) -> int:
        token = self._take()
        if token in ("+", "-", "!", "~"):
            operand = self._unary()
            return {"+": operand, "-": -operand, "!": int(not operand), "~": ~operand}[token]
        if token == "(":
            inner = self._ternary()
            if self._take() != ")":
                raise Unresolved("unbalanced parentheses in a condition")
            return inner
        number = token.rstrip("uU")
        base = 16 if number[:2].lower() == "0x" else 8 if number[:1] == "0" else 10
        try:
            return int(number, base)
        except ValueError:
            raise Unresolved(f"{token!r} is not an integer") from None


def _apply(op: str, a: int, b: int) -> int:
    if op in ("/", "%"):
        if b == 0:
            raise Unresolved("division by zero in a condition")
        quotient = abs(a) // abs(b) * (1 if (a < 0) == (b < 0) else -1)  # C truncates
        return quotient if op == "/" else a - b * quotient
    return {
        "*": lambda: a * b, "+": lambda: a + b, "-": lambda: a - b, "<<": lambda: a << b,
        ">>": lambda: a >> b, "<": lambda: int(a < b), ">": lambda: int(a > b),
        "<=": lambda: int(a <= b), ">=": lambda: int(a >= b), "==": lambda: int(a == b),
        "!=": lambda: int(a != b), "&": lambda: a & b, "^": lambda: a ^ b, "|": lambda: a | b,
        "&&": lambda: int(bool(a) and bool(b)), "||": lambda: int(bool(a) or bool(b)),
    }[op]()  # fmt: skip
