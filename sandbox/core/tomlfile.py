"""Reading TOML data files with line numbers for every key, so errors can say `path:line`.

tomllib gives values but no positions; `KeyLines` recovers them with a line scanner that
understands what our scene and preset files use: `[table]`, `[[array.of.tables]]`, `key = value`,
dotted and quoted keys. Multi-line values are attributed to the line their key starts on.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from sandbox.core.errors import SandboxError

MAX_DATA_FILE_BYTES = 4 * 1024 * 1024

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY_PART = r"""(?:[A-Za-z0-9_\-]+|"[^"]*"|'[^']*')"""
_KEY = re.compile(rf"^\s*({_KEY_PART}(?:\s*\.\s*{_KEY_PART})*)\s*=")
_TOML_POS = re.compile(r"\(at line (\d+), column (\d+)\)")

KeyPath = tuple[str | int, ...]


def _split_key(text: str) -> list[str]:
    parts = re.findall(r"""[A-Za-z0-9_\-]+|"[^"]*"|'[^']*'""", text)
    return [p[1:-1] if p[0] in "\"'" else p for p in parts]


class KeyLines:
    """Maps key paths (`("events", 2, "start")`) to 1-based line numbers of one TOML text."""

    def __init__(self, text: str):
        self._lines: dict[KeyPath, int] = {}
        table: KeyPath = ()
        array_counts: dict[KeyPath, int] = {}
        depth = 0  # bracket depth of multi-line arrays/inline tables: keys inside are skipped
        in_string = False
        # Split on LF only, as tomllib counts lines (splitlines would also split on U+2028).
        for number, line in enumerate(text.split("\n"), start=1):
            if in_string:
                if '"""' in line or "'''" in line:
                    in_string = False
                continue
            if depth == 0:
                header = _HEADER.match(line)
                if header:
                    path = tuple(_split_key(header.group(2)))
                    if header.group(1) == "[[":
                        index = array_counts.get(path, 0)
                        array_counts[path] = index + 1
                        table = (*path, index)
                    else:
                        table = path
                    self._lines.setdefault(table, number)
                    continue
                key = _KEY.match(line)
                if key:
                    self._lines.setdefault((*table, *_split_key(key.group(1))), number)
                    rest = line[key.end() :]
                    if rest.count('"""') == 1 or rest.count("'''") == 1:
                        in_string = True
                    depth += _bracket_balance(rest)
                    continue
            depth = max(0, depth + _bracket_balance(line))

    def line(self, *path: str | int) -> int:
        """Line of the longest known prefix of `path` (0 when nothing matches)."""
        key: KeyPath = tuple(path)
        while key:
            if key in self._lines:
                return self._lines[key]
            key = key[:-1]
        return 0


def _bracket_balance(text: str) -> int:
    text = re.sub(r'"(?:[^"\\]|\\.)*"|\'[^\']*\'', "", text).split("#", 1)[0]
    return text.count("[") + text.count("{") - text.count("]") - text.count("}")


def read_toml(
    path: Path, error: type[SandboxError] = SandboxError
) -> tuple[dict[str, Any], KeyLines]:
    """Parse a TOML data file; any failure is raised as `error` naming the file and line."""
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise error("file not found", path) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror}", path) from None
    if len(raw) > MAX_DATA_FILE_BYTES:
        raise error(f"file is {len(raw)} bytes, over the {MAX_DATA_FILE_BYTES} byte limit", path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise error("not UTF-8 text", path, line) from None
    return parse_toml(text, path, error)


def parse_toml(
    text: str, path: Path | str, error: type[SandboxError] = SandboxError
) -> tuple[dict[str, Any], KeyLines]:
    """Parse TOML text that came from `path`; syntax errors become `error` with the line."""
    if text.startswith("\ufeff"):  # TOML has no byte order mark; tomllib's error says nothing
        raise error(
            "the file starts with a UTF-8 byte order mark, which TOML does not allow: remove "
            "the BOM (save as UTF-8 without BOM)",
            path,
            1,
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        pos = _TOML_POS.search(message)
        line = int(pos.group(1)) if pos else 0
        raise error(f"TOML syntax: {_TOML_POS.sub('', message).strip()}", path, line) from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise error(f"TOML value: {exc}", path) from None
    except RecursionError:
        raise error("TOML nesting too deep", path) from None
    return data, KeyLines(text)
