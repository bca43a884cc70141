"""C literals for the release's generated data: strings, bytes and numbers written so that gcc
(`-std=c11 -Wall -Wextra -Werror`) reads back exactly the value the sandbox had.

Strings are escaped completely, whatever they hold: `\\` and `"`, `?` (so `??!` and the other
trigraphs stay three characters), every control character (`\\n`, `\\r`, `\\t`, the rest as
three-digit octal, which cannot swallow a digit after it as a hex escape would) and every byte
above ASCII (UTF-8, octal). NUL cannot be written: C strings end there, so the player would read
a shorter string than the sandbox did. The places a string comes from (scene files, shaders)
refuse NUL at their own `path:line` first; `c_string` refuses it again, naming the string.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from sandbox.errors import SandboxError

_NAMED = {ord("\\"): "\\\\", ord('"'): '\\"', ord("?"): "\\?", 10: "\\n", 13: "\\r", 9: "\\t"}


class CLiteralError(SandboxError):
    """A value that has no C literal (a NUL inside a string, a number that is not finite)."""


def _escape_byte(byte: int) -> str:
    named = _NAMED.get(byte)
    if named is not None:
        return named
    if 0x20 <= byte < 0x7F:
        return chr(byte)
    return f"\\{byte:03o}"


def c_string(text: str) -> str:
    """A C string literal holding exactly `text`'s UTF-8 bytes; split after each newline into
    adjacent literals, so a generated shader stays readable. CLiteralError for a NUL."""
    if "\0" in text:
        shown = text[: text.index("\0")][-40:]
        raise CLiteralError(f"a NUL character cannot go into the intro's C data (after {shown!r})")
    # surrogateescape: a file name that is not UTF-8 keeps the bytes it had on disk
    data = text.encode("utf-8", "surrogateescape")
    lines = data.splitlines(keepends=True) or [b""]
    out = []
    for line in lines:
        body = "".join(_escape_byte(b) for b in line)
        out.append(f'"{body}"')
    return "\n".join(out)


def c_bytes(name: str, data: bytes, per_line: int = 24) -> str:
    """`const unsigned char name[] = {...}; const unsigned name_size = N;` for raw bytes."""
    rows = (",".join(str(b) for b in data[i : i + per_line]) for i in range(0, len(data), per_line))
    body = ",\n".join(rows) or "0"
    return (
        f"const unsigned char {name}[] = {{\n{body}\n}};\n"
        f"const unsigned {name}_size = {len(data)}u;\n"
    )


def _finite(value: float) -> float:
    number = float(value)
    if not math.isfinite(number):
        raise CLiteralError(f"{number} has no C literal: the intro's data must be finite numbers")
    return number


def c_double(value: float) -> str:
    """A double literal that round-trips exactly; CLiteralError for inf and NaN."""
    return repr(_finite(value))


def c_floats(values: Iterable[float]) -> str:
    """Comma-separated float32 literals that round-trip exactly (`%.9g`); finite only."""
    return ",".join(f"{_finite(v):.9g}f" for v in values) or "0"
