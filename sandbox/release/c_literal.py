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

from sandbox.core.errors import SandboxError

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
    *lines, last = data.split(b"\n")
    pieces = [line + b"\n" for line in lines] + ([last] if last or not lines else [])
    return "\n".join('"' + "".join(map(_escape_byte, piece)) + '"' for piece in pieces)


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


def c_float(value: float) -> str:
    """A float32 literal that round-trips exactly (`%.9g`, with a point: `0f` is no float)."""
    text = f"{_finite(value):.9g}"
    return (text if "." in text or "e" in text else text + ".0") + "f"


def c_floats(values: Iterable[float]) -> str:
    """Comma-separated float32 literals (`c_float`); a single 0 for none."""
    return ",".join(map(c_float, values)) or "0"
