"""Driver info logs (Mesa, NVIDIA, AMD/ATI, moderngl's wrapper) → located Problems.

Line numbers are mapped back through the `#line` directives that `sandbox.gl.source.expand`
writes: the file id is decoded from the line number (see `source.decode_line`), because Mesa
prints source number 0 for most messages whatever the real source string is. A reported source
number is used only when the line number carries no file id.

Formats understood (one message per line):
- Mesa:        `0:12(5): error: msg`, `0:12(5): preprocessor error: msg`
- NVIDIA:      `0(12) : error C0000: msg`
- AMD/ATI/Intel/Apple: `ERROR: 0:12: msg`
- moderngl:    `GLSL Compiler failed` / `GLSL Linker failed`, a section name (`fragment_shader`,
               `Program`) underlined with `=`, then the driver's log.
Linker messages carry no line: each becomes a Problem on the root file with line 0. `parse_log`
returns errors only; `parse_warnings` returns the warnings, kept apart so that a program that
compiles is never reported as broken.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from sandbox.core.errors import Problem
from sandbox.gl.source import decode_line, normalize_newlines

Files = Sequence[Path] | Mapping[str, Sequence[Path]]

_MESA_RE = re.compile(
    r"^(?P<src>\d+):(?P<line>\d+)\(\d+\):\s*(?:preprocessor\s+)?(?P<sev>error|warning)\s*:\s*(?P<msg>.*)$",
    re.IGNORECASE,
)
_NVIDIA_RE = re.compile(
    r"^(?P<src>\d*)\((?P<line>\d+)\)\s*:\s*(?P<sev>error|warning)\s*(?:[A-Z]\d+)?\s*:\s*(?P<msg>.*)$",
    re.IGNORECASE,
)
_AMD_RE = re.compile(
    r"^(?P<sev>ERROR|WARNING):\s*(?P<src>\d+):(?P<line>\d+):\s*(?P<msg>.*)$", re.IGNORECASE
)
_UNLOCATED_RE = re.compile(
    r"^(?:[\w ]*\s)?(?P<sev>error|warning)\s*(?:[A-Z]\d+)?\s*:\s*(?P<msg>.*)$", re.IGNORECASE
)
# Summary lines that add nothing to the located messages before them.
_SUMMARY_RE = re.compile(r"^(?:ERROR|WARNING):\s*\d+\s+compilation errors?", re.IGNORECASE)
_WRAPPER_RE = re.compile(r"^GLSL (?:Compiler|Linker) failed$")
_UNDERLINE_RE = re.compile(r"^=+$")
_LINKER_SECTION = "Program"


def parse_log(log: str, files: Files) -> list[Problem]:
    """Every error of a driver or moderngl log, mapped to (original file, 1-based line).

    `files` is the file table of the expanded source (`ExpandedSource.files`), or a mapping from
    moderngl stage name (`vertex_shader`, `fragment_shader`, ...) to each stage's file table so
    that a wrapped log picks the right table. A log with no recognisable message but some text
    gives one Problem with the whole text on the root file, line 0.
    """
    errors = _parse(log, files, "error")
    if errors or _parse(log, files, "warning"):
        return errors
    text = "\n".join(line for line, _ in _content_lines(log)).strip()
    return [Problem(str(_root(files)), 0, text)] if text else []


def parse_warnings(log: str, files: Files) -> list[Problem]:
    """Every warning of a log, mapped like `parse_log` maps errors."""
    return _parse(log, files, "warning")


def _parse(log: str, files: Files, severity: str) -> list[Problem]:
    problems = []
    cache: dict[Path, list[str]] = {}
    for text, section in _content_lines(log):
        table = _table(files, section)
        match = _MESA_RE.match(text) or _NVIDIA_RE.match(text) or _AMD_RE.match(text)
        if match is not None:
            if match["sev"].lower() != severity:
                continue
            path, line = _locate(table, match["src"], int(match["line"]))
            problems.append(
                Problem(str(path), line, match["msg"].strip(), _line(cache, path, line))
            )
            continue
        unlocated = _UNLOCATED_RE.match(text)
        if unlocated and unlocated["sev"].lower() == severity and not _SUMMARY_RE.match(text):
            problems.append(Problem(str(table[0]) if table else "", 0, unlocated["msg"].strip()))
    return problems


def _content_lines(log: str) -> list[tuple[str, str | None]]:
    """The driver's own lines of a log, each with the moderngl section it is in (or None)."""
    lines = [line.strip() for line in normalize_newlines(log).split("\n")]
    out: list[tuple[str, str | None]] = []
    section = None
    for i, line in enumerate(lines):
        if not line or _WRAPPER_RE.match(line) or _UNDERLINE_RE.match(line):
            continue
        if i + 1 < len(lines) and _UNDERLINE_RE.match(lines[i + 1]):
            section = line
            continue
        out.append((line, section))
    return out


def _table(files: Files, section: str | None) -> Sequence[Path]:
    """The file table for a log section: the stage's own, or the first one for the linker."""
    if not isinstance(files, Mapping):
        return files
    if section in files:
        return files[section]
    return next(iter(files.values()), ())


def _root(files: Files) -> Path | str:
    table = _table(files, _LINKER_SECTION)
    return table[0] if table else ""


def _locate(table: Sequence[Path], source: str, line: int) -> tuple[Path | str, int]:
    """(path, line in it) for a reported (source number, line number)."""
    file_id, local = decode_line(line)
    if file_id == 0 and source:
        file_id = int(source)
    if 0 <= file_id < len(table):
        return table[file_id], local
    return (table[0] if table else ""), 0


def _line(cache: dict[Path, list[str]], path: Path | str, line: int) -> str:
    """The stripped text of a 1-based line of a file on disk; '' when unavailable."""
    if not isinstance(path, Path) or line < 1:
        return ""
    if path not in cache:
        try:
            text = path.read_text(encoding="utf-8-sig", errors="replace")
        except OSError:
            text = ""
        cache[path] = normalize_newlines(text).split("\n")
    lines = cache[path]
    return lines[line - 1].strip() if line <= len(lines) else ""
