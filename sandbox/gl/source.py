"""Shader source expansion: `#include` files, inject defines, keep driver line numbers mappable.

Pure text, no GL. `expand()` turns a root shader into one string for the driver plus a file table.

Include rules:
- `#include "name"` resolves relative to the including file's folder first, then relative to
  `<project_root>/shaders/`. Absolute names and anything that resolves outside the project root
  (`..`, symlinks leading out) are errors.
- Each file is included at most once per program, like `#pragma once`: a second `#include` of a
  file already expanded becomes a blank line. A cycle (a file including one of the files that is
  including it) is an error that names the chain.
- `#include` is recognised only as a directive outside comments (`//` and `/* */`, also spanning
  lines). It is not conditional: an `#include` inside `#if 0` is still expanded.

Line mapping: every file's text is preceded by `#line <n> <file-id>`, and after an include ends a
`#line` resumes the including file. Mesa drops the source-string number from most compiler
messages (it prints `0:` for an undeclared name in any file), so the file id is also encoded in
the line number itself: line `n` of file `k` is announced as `k * LINE_STRIDE + n`. The root file
(id 0) keeps its plain line numbers. `decode_line()` undoes this; `sandbox.gl.errors` uses it.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from sandbox.core.errors import ShaderSourceError
from sandbox.core.project import outside, outside_message

MAX_SHADER_BYTES = 256 * 1024
MAX_INCLUDE_DEPTH = 32
# A file of MAX_SHADER_BYTES has at most that many + 1 lines, so a stride of one million keeps
# ids apart and stays readable in a raw log (1000012 = file 1, line 12). GLSL line numbers are
# 32-bit signed ints, which bounds the number of files.
LINE_STRIDE = 1_000_000
MAX_FILES = 2000

_INCLUDE_RE = re.compile(r"^\s*#\s*include\b(.*)$")
_INCLUDE_ARG_RE = re.compile(r'^\s*"([^"]+)"\s*$')
_VERSION_RE = re.compile(r"^\s*#\s*version\b")
_IDENT_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_COMMENT_TOKEN_RE = re.compile(r"//|/\*|\*/")
_BRACKETS = {"{": "}", "(": ")"}
_CONDITIONAL_RE = re.compile(r"^\s*#\s*(if|ifdef|ifndef|elif|else)\b")
_CLOSERS = {"}": "{", ")": "("}


@dataclass(frozen=True)
class ExpandedSource:
    """An expanded shader: the text for the driver and the table of files it was made from."""

    text: str
    files: tuple[Path, ...]

    def includes(self) -> frozenset[Path]:
        """Every file read, root included (resolved paths, for dependency routing)."""
        return frozenset(self.files)


class IncludeError(ShaderSourceError):
    """A ShaderSourceError that also says which files could fix it when they change.

    `paths` holds every file read before the failure plus the candidate paths of a missing
    include, so a watcher can rebuild the program when one of them appears or changes.
    """

    def __init__(self, error: ShaderSourceError, paths: frozenset[Path]):
        super().__init__(error.message, error.path, error.line, error.source_line)
        self.paths = paths


def encode_line(file_id: int, line: int) -> int:
    """The line number announced to the driver for `line` of file `file_id`."""
    return file_id * LINE_STRIDE + line


def decode_line(line: int) -> tuple[int, int]:
    """(file id, 1-based line in that file) for a line number reported by the driver."""
    return divmod(line, LINE_STRIDE)


def normalize_newlines(text: str) -> str:
    """CRLF and lone CR become LF, so that line counting agrees with the driver's."""
    return text.replace("\r\n", "\n").replace("\r", "\n")


def strip_comments(line: str, in_block: bool) -> tuple[str, bool]:
    """The code of one line with comments replaced by a space, and whether a block comment
    is still open at its end. `in_block` says whether the line starts inside one."""
    out: list[str] = []
    pos = 0
    for match in _COMMENT_TOKEN_RE.finditer(line):
        start, token = match.start(), match.group()
        if start < pos:
            continue  # overlaps a token already consumed, e.g. the `*/` in `/*/`
        if in_block:
            if token == "*/":
                in_block = False
                out.append(" ")
                pos = match.end()
        elif token == "//":
            out.append(line[pos:start])
            return "".join(out), False
        elif token == "/*":
            out.append(line[pos:start])
            in_block = True
            pos = match.end()
    if not in_block:
        out.append(line[pos:])
    return "".join(out), in_block


def _read_source(path: Path) -> str:
    """The text of a shader file, or ShaderSourceError located in that file (line 0)."""
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise ShaderSourceError("file not found", path) from None
    except OSError as exc:
        raise ShaderSourceError(f"cannot read: {exc.strerror}", path) from None
    if not path.is_file():
        raise ShaderSourceError("not a regular file", path)
    if size > MAX_SHADER_BYTES:
        raise ShaderSourceError(
            f"file is {size} bytes, more than the limit of {MAX_SHADER_BYTES}", path
        )
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ShaderSourceError(f"cannot read: {exc.strerror}", path) from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ShaderSourceError(
            f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})", path, line
        ) from None
    if "\0" in text:
        line = text.count("\n", 0, text.index("\0")) + 1
        raise ShaderSourceError("not text (contains a NUL byte)", path, line)
    if not text.strip():
        raise ShaderSourceError("file is empty", path)
    return normalize_newlines(text)


def _display(path: Path, root: Path) -> str:
    """A short name for messages: relative to the project root when inside it."""
    return str(path.relative_to(root)) if path.is_relative_to(root) else str(path)


class _Expander:
    """The state of one expansion: file table, include-once set, stack for cycle detection."""

    def __init__(self, project_root: Path):
        self.root = project_root
        self.shaders = project_root / "shaders"
        self.files: list[Path] = []
        self.ids: dict[Path, int] = {}
        self.stack: list[Path] = []
        self.tried: set[Path] = set()
        self.out: list[str] = []

    def resolve(self, name: str, including: Path, line: int) -> Path:
        """The resolved path an `#include "name"` in `including` refers to."""
        if Path(name).is_absolute():
            raise ShaderSourceError(
                f'absolute #include path "{name}" is not allowed', including, line
            )
        try:
            candidates = [(including.parent / name).resolve(), (self.shaders / name).resolve()]
            existing = [c for c in candidates if c.exists()]
        except (OSError, RuntimeError) as exc:  # a name too long; a symlink loop (RuntimeError)
            reason = getattr(exc, "strerror", None) or exc
            raise ShaderSourceError(
                f'#include "{name}" cannot be resolved: {reason}', including, line
            ) from None
        self.tried.update(candidates)
        if existing:
            if not existing[0].is_relative_to(self.root):
                raise ShaderSourceError(
                    f'#include "{name}" resolves outside the project ({existing[0]})',
                    including,
                    line,
                )
            return existing[0]
        if all(not c.is_relative_to(self.root) for c in candidates):
            raise ShaderSourceError(
                f'#include "{name}" resolves outside the project', including, line
            )
        tried = ", ".join(_display(c, self.root) for c in candidates)
        raise ShaderSourceError(f'#include "{name}" not found (tried {tried})', including, line)

    def include(self, name: str, including: Path, line: int) -> None:
        """Expand one `#include` directive found at `including:line`."""
        target = self.resolve(name, including, line)
        if target in self.stack:
            chain = [*self.stack[self.stack.index(target) :], target]
            names = " -> ".join(_display(p, self.root) for p in chain)
            raise ShaderSourceError(f"#include cycle: {names}", including, line)
        if target in self.ids:
            self.out.append("")  # include-once: keep the line count, emit nothing
            return
        if len(self.stack) >= MAX_INCLUDE_DEPTH:
            raise ShaderSourceError(
                f"#include nested deeper than {MAX_INCLUDE_DEPTH} files", including, line
            )
        if len(self.files) >= MAX_FILES:
            raise ShaderSourceError(f"more than {MAX_FILES} included files", including, line)
        try:
            text = _read_source(target)
        except ShaderSourceError as exc:
            where = f" (line {exc.line})" if exc.line else ""
            raise ShaderSourceError(
                f'#include "{name}": {exc.message}{where}', including, line
            ) from None
        self.emit_file(target, text.split("\n"), first=1)
        parent = self.ids[including]
        self.out.append(f"#line {encode_line(parent, line + 1)} {parent}")

    def emit_file(self, path: Path, lines: list[str], first: int) -> None:
        """Append `lines` of `path` (starting at 1-based line `first`) with includes expanded."""
        file_id = self.ids.setdefault(path, len(self.files))
        if file_id == len(self.files):
            self.files.append(path)
        self.stack.append(path)
        self.out.append(f"#line {encode_line(file_id, first)} {file_id}")
        in_block = False
        brackets = _Brackets()
        for number, text in enumerate(lines, start=first):
            code, in_block_after = strip_comments(text, in_block)
            brackets.feed(code, number, starts_in_comment=in_block)
            # A line that starts inside a block comment is not at the start of a logical line.
            directive = None if in_block else _INCLUDE_RE.match(code)
            if directive is None:
                if not in_block and _VERSION_RE.match(code):
                    raise ShaderSourceError(
                        "#version is only allowed in the root shader", path, number
                    )
                self.out.append(text)
            else:
                arg = _INCLUDE_ARG_RE.match(directive.group(1))
                if arg is None:
                    raise ShaderSourceError(
                        'malformed #include, expected #include "file"', path, number
                    )
                if in_block_after:
                    raise ShaderSourceError(
                        "a block comment must not start on an #include line", path, number
                    )
                self.include(arg.group(1), path, number)
            in_block = in_block_after
        if in_block and len(self.stack) > 1:
            raise ShaderSourceError(
                "unterminated /* comment at the end of the file", path, len(lines)
            )
        if brackets.open and not brackets.conditional and len(self.stack) > 1:
            # An included file cut short: the compiler would only stumble in the including file.
            unclosed = " and ".join(f"'{b}' (line {n})" for b, n in brackets.open[-3:])
            last = max(n for n, text in enumerate(lines, start=first) if text.strip())
            raise ShaderSourceError(
                f"the file ends with {unclosed} never closed: is it cut short?", path, last
            )
        self.stack.pop()


class _Brackets:
    """The `{` and `(` still open, with their lines, over the code of one file.

    Preprocessor lines (and their continuations) are left out: a macro may hold half a pair.
    A closer that does not match is left to the compiler, which reports it where it is. A file
    with `#if`/`#else` may open a `{` in each branch, so there the count proves nothing.
    """

    def __init__(self) -> None:
        self.open: list[tuple[str, int]] = []
        self.conditional = False
        self._directive = False

    def feed(self, code: str, number: int, starts_in_comment: bool) -> None:
        """Account for one line's code (comments already removed)."""
        continued, self._directive = self._directive, False
        if continued or (not starts_in_comment and code.lstrip().startswith("#")):
            self._directive = code.rstrip().endswith("\\")
            self.conditional = self.conditional or bool(_CONDITIONAL_RE.match(code))
            return
        for char in code:
            if char in _BRACKETS:
                self.open.append((char, number))
            elif char in _CLOSERS and self.open and self.open[-1][0] == _CLOSERS[char]:
                self.open.pop()


def _split_version(path: Path, lines: list[str], default: str | None = None) -> tuple[str, int]:
    """The `#version` directive of a root shader (comments removed) and its 1-based line;
    (`default`, 0) for a file without one when a default is given."""
    in_block = False
    for number, text in enumerate(lines, start=1):
        code, in_block_after = strip_comments(text, in_block)
        if code.strip():
            if not _VERSION_RE.match(code):
                if default is not None:
                    return default, 0
                raise ShaderSourceError("the shader must start with a #version line", path, number)
            if in_block_after:
                raise ShaderSourceError(
                    "a block comment must not start on the #version line", path, number
                )
            return code.strip(), number
        in_block = in_block_after
    if default is not None:
        return default, 0
    raise ShaderSourceError("the shader must start with a #version line", path, 1)


def _header(defines: Mapping[str, str], prelude: str, path: Path) -> list[str]:
    """The `#define` lines and prelude that go between `#version` and the first `#line`."""
    lines = []
    for key, value in defines.items():
        if not _IDENT_RE.match(key):
            raise ShaderSourceError(f"define name {key!r} is not a GLSL identifier", path)
        value = str(value)
        if "\n" in value or "\r" in value:
            raise ShaderSourceError(f"define {key} has a line break in its value", path)
        lines.append(f"#define {key} {value}".rstrip())
    if prelude:
        lines.extend(normalize_newlines(prelude).rstrip("\n").split("\n"))
    return lines


def expand(
    path: Path,
    project_root: Path,
    defines: Mapping[str, str] | None = None,
    prelude: str = "",
    epilogue: str = "",
    version: str | None = None,
) -> ExpandedSource:
    """Expand the root shader `path`: `#version` first, then `defines` as `#define K V` lines and
    `prelude`, then the root's text with every `#include` replaced by the included file, then
    `epilogue`. `version`: the `#version` line of a root file that has none (else an error).

    `#line` directives keep every line of every file mappable back to (file, line); the defines
    and prelude come before the first of them, so they never shift line numbers. Raises
    `IncludeError` (a ShaderSourceError) with the path and line of the offending `#include`, or
    of the root file itself.
    """
    root_dir = project_root.resolve()
    expander = _Expander(root_dir)
    root = path.resolve()
    try:
        if outside(path, root_dir) is not None:
            raise ShaderSourceError(outside_message(root), path)
        lines = _read_source(root).split("\n")
        version, version_line = _split_version(root, lines, version)
        expander.out = [version, *_header(defines or {}, prelude, root)]
        expander.emit_file(root, lines[version_line:], first=version_line + 1)
    except ShaderSourceError as exc:
        raise IncludeError(exc, frozenset(expander.files) | expander.tried | {root}) from None
    if epilogue:
        expander.out.extend(normalize_newlines(epilogue).rstrip("\n").split("\n"))
    return ExpandedSource("\n".join(expander.out) + "\n", tuple(expander.files))
