"""What every headless command shares: the project named on its command line, an engine loaded
on an EGL context with its `--preset` and `--set`, and problems printed as `path:line: message`.

Used by `sandbox.cli.commands` and `sandbox.cli.release_commands` alike, so neither imports
the other.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from sandbox.core.errors import Problem, SandboxError

if TYPE_CHECKING:
    from sandbox.core.project import Project
    from sandbox.engine.engine import Engine


def project_of(args: argparse.Namespace) -> Project:
    """The project folder of the command line (the bundled intro when none is given)."""
    from sandbox.core.project import open_project

    return open_project(getattr(args, "project", None))


def load_engine(args: argparse.Namespace) -> Engine:
    """A loaded engine on a headless context, with the command's preset and overrides; a
    preset that is missing or does not validate is the user's error."""
    from sandbox.engine.engine import Engine
    from sandbox.gl.context import headless_context

    project = project_of(args)
    preset = Path(args.preset) if getattr(args, "preset", None) else None
    if preset is not None and not preset.exists():
        raise SandboxError("preset not found", preset)
    engine = Engine(headless_context(), project, preset=preset, overrides=args.set or [])
    engine.load()
    if preset is not None and engine.preset_problems:
        first = engine.preset_problems[0]
        raise SandboxError(first.message, first.path, first.line)
    return engine


def print_problems(problems: Iterable[Problem]) -> None:
    """Each problem as `path:line: message` (and its source line) on stderr."""
    for problem in problems:
        print(problem, file=sys.stderr)
        if problem.source_line:
            print(f"    {problem.source_line}", file=sys.stderr)


def fail_on_problems(engine: Engine) -> None:
    """Offline output from a broken project would be misleading: stop and say why."""
    problems = engine.problems()
    if problems:
        print_problems(problems)
        raise SandboxError(f"{len(problems)} problem(s) in the project; `sandbox check` lists them")
