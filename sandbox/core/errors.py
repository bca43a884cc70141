"""The project's own error types: everything a user can cause ends up as one of these.

Each carries the file and line it is about, so the CLI and the panel can print
`path:line: message` instead of a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Problem:
    """One located problem: a file, a 1-based line (0 when unknown) and a message."""

    path: str
    line: int
    message: str
    source_line: str = ""

    def __str__(self) -> str:
        where = f"{self.path}:{self.line}" if self.line > 0 else self.path
        return f"{where}: {self.message}"


class SandboxError(Exception):
    """Base class of every error the user can cause (bad file, bad value, missing file)."""

    def __init__(self, message: str, path: str | Path = "", line: int = 0, source_line: str = ""):
        super().__init__(message)
        self.message = message
        self.path = str(path)
        self.line = line
        self.source_line = source_line

    @property
    def problem(self) -> Problem:
        return Problem(self.path, self.line, self.message, self.source_line)

    def __str__(self) -> str:
        return str(self.problem) if self.path else self.message


class ShaderSourceError(SandboxError):
    """An #include could not be expanded: missing file, cycle, bad encoding, empty, too big."""


class ShaderCompileError(SandboxError):
    """The driver rejected a program; `problems` holds every located error of its log."""

    def __init__(self, problems: list[Problem], log: str):
        first = problems[0] if problems else Problem("", 0, log.strip() or "compile failed")
        super().__init__(first.message, first.path, first.line, first.source_line)
        self.problems = problems
        self.log = log


class ParamError(SandboxError):
    """A bad parameter annotation, unknown id or value out of range."""


class SceneError(SandboxError):
    """A scene file (or folder of them) that does not validate; `problems` lists every one."""

    problems: list[Problem]


class PresetError(SandboxError):
    """A preset file that does not validate."""


class MidiError(SandboxError):
    """A MIDI file that cannot be read."""
