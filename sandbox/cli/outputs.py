"""Checks on where a command will write (`--out`, `--frames`), made before any slow work, so a
typo in a path is a one-line message at once instead of a traceback after a minute's build.

What they catch: a folder that is a file, a path through a file, a name longer than the file
system allows, a folder where the command writes a file (`DIR/intro` a directory), and a place
nobody may write to. What can still fail later (a full disk, a folder removed meanwhile) the
commands report as a SandboxError too.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from sandbox.core.errors import SandboxError

PATH_MAX = 4096  # Linux's; a longer path cannot be opened whatever its parts


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _existing_ancestor(path: Path) -> Path:
    """The nearest of `path` and its parents that exists (as anything)."""
    for candidate in (path, *path.parents):
        if os.path.lexists(candidate):
            return candidate
    return Path(".")


def check_output_folder(
    folder: Path, files: Iterable[str] = (), flag: str = "--out", given: Path | None = None
) -> None:
    """SandboxError unless `folder` is, or can be made as, a writable folder in which each of
    `files` can be written as a file. `given`: the path as the user typed it (for messages)."""
    said = f"{flag} {given or folder}"
    absolute = Path(os.path.abspath(folder))
    files = list(files)
    longest = max((absolute / name for name in files), key=lambda p: len(str(p)), default=absolute)
    if len(os.fsencode(longest)) >= PATH_MAX:
        raise SandboxError(f"{flag}: the path is longer than {PATH_MAX - 1} bytes")
    base = _existing_ancestor(absolute)
    limit = _name_max(base if base.is_dir() else base.parent)
    for part in (*absolute.parts, *files):
        if len(os.fsencode(part)) > limit:
            raise SandboxError(f"{flag}: the name {part[:40]!r}… is longer than {limit} bytes")
    if not base.is_dir():
        if base == absolute and given is None:
            raise SandboxError(f"{said}: this is a file, not a folder")
        raise SandboxError(f"{said}: {base} is a file, so nothing can be made under it")
    if not os.access(base, os.W_OK | os.X_OK):
        raise SandboxError(f"{said}: {base} is not writable")
    for name in files:
        target = absolute / name
        if os.path.lexists(target) and target.is_dir():
            raise SandboxError(f"{said}: {target} is a folder; this command writes a file there")


def check_output_file(path: Path, flag: str = "--out") -> None:
    """SandboxError unless `path` can be written as a file (its folder made if need be)."""
    absolute = Path(os.path.abspath(path))
    check_output_folder(absolute.parent, [absolute.name], flag, given=path)
