"""What `sandbox events` and `sandbox keys` share: a subcommand that takes free words
(`ACTION [PROJECT] ...`), the project's scene files and tempo map, and how a refused edit is
reported (every problem at path:line, then "nothing written", status 2)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sandbox.core.errors import SandboxError


def add_words_parser(
    commands: Any, name: str, *, help: str, description: str, epilog: str
) -> argparse.ArgumentParser:
    """Register the subcommand `name` taking free words and --json (listing as JSON)."""
    parser = commands.add_parser(
        name,
        help=help,
        description=description,
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("words", nargs="*", metavar="ARG", help="see above")
    parser.add_argument("--json", action="store_true", help="list as JSON")
    return parser


def split_words(words: Sequence[str], actions: Sequence[str]) -> tuple[str, Any, list[str]]:
    """(action, project, the words after them): the action defaults to "list" and the project
    to the one `open_project` finds when the first remaining word is not a folder."""
    from sandbox.core.project import open_project

    rest = list(words)
    action = rest.pop(0) if rest and rest[0] in actions else "list"
    folder = rest.pop(0) if rest and Path(rest[0]).is_dir() else None
    return action, open_project(folder), rest


def report_refused(exc: Any) -> int:
    """Print a refused edit's problems (an EditError) and say nothing was written; status 2."""
    for problem in getattr(exc, "problems", None) or [exc.problem]:
        print(problem, file=sys.stderr)
    print("nothing written", file=sys.stderr)
    return 2


def tempo_map(project: Any) -> Any:
    """The project's tempo map from its music (None without music: seconds only)."""
    from sandbox.audio.midi import load_midi

    midi = project.music_file
    return load_midi(midi).tempo_map if midi.exists() else None


def scene_paths(project: Any) -> list[Path]:
    """The project's scene files, in play order; none at all is an error naming the folder."""
    from sandbox.files.scenes import scene_files

    paths = scene_files(project.scenes) if project.scenes.is_dir() else []
    if not paths:
        raise SandboxError("no scene files", project.scenes)
    return paths


def read_scene(path: Path) -> str:
    """A scene file's text; a missing file is an error naming it."""
    from sandbox.files.scene_session import read_text

    text = read_text(path)
    if text is None:
        raise SandboxError("file not found", path)
    return text
