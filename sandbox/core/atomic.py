"""Atomic file writes: a crash or a full disk mid-save leaves the previous file intact.

A process killed mid-save leaves its temp file (`.<name>.XXXXXXXX.tmp`) behind; readers never see
it (it does not end in the target's suffix, and the watcher ignores `*.tmp`), and the next
successful save of the same file removes those older than STALE_TEMP_S (a younger one may be
another process's save in progress).

The temp file is created with mode 0666 for the kernel to apply the umask, as `open()` would
(`tempfile.mkstemp` makes it 0600, and the rename would carry that over); a file that already
exists keeps its own mode.
"""

from __future__ import annotations

import contextlib
import os
import random
import re
import stat
import time
from collections.abc import Callable
from pathlib import Path

STALE_TEMP_S = 60.0
_TEMP_CHARS = "abcdefghijklmnopqrstuvwxyz0123456789_"  # the characters mkstemp names use
_RANDOM = random.SystemRandom()


class FileChanged(OSError):
    """The file changed on disk while its new version was being made; nothing was written."""


def write_atomic(
    path: Path, data: bytes | str, unchanged: Callable[[], bool] | None = None
) -> None:
    """Write `data` to `path` via a temp file in the same folder, fsync, rename, fsync folder.
    With `unchanged`, it is asked just before the rename whether `path` is still what the
    new version was made from; if not, FileChanged is raised and `path` is left alone."""
    payload = data.encode("utf-8") if isinstance(data, str) else data
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temp_name = _create_temp(path)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        if unchanged is not None and not unchanged():
            raise FileChanged(f"{path} changed on disk meanwhile")
        os.replace(temp_name, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp_name)
        raise
    with contextlib.suppress(OSError):  # not every file system lets a folder be fsynced
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    remove_stale_temps(path)


def _create_temp(path: Path) -> tuple[int, str]:
    """A new `.<name>.XXXXXXXX.tmp` beside `path`, open for writing, with the mode `path` has
    (or the umask gives a new file)."""
    for _ in range(100):
        suffix = "".join(_RANDOM.choices(_TEMP_CHARS, k=8))
        name = str(path.parent / f".{path.name}.{suffix}.tmp")
        try:
            fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        try:
            os.fchmod(fd, stat.S_IMODE(path.stat().st_mode))
        except FileNotFoundError:
            pass
        except OSError:
            os.close(fd)
            os.unlink(name)
            raise
        return fd, name
    raise FileExistsError(f"no free temporary name beside {path}")


def remove_stale_temps(path: Path, max_age_s: float = STALE_TEMP_S) -> list[Path]:
    """Delete temp files of interrupted saves of `path` older than `max_age_s`; returns them."""
    # mkstemp's names: the prefix, 8 characters from [a-z0-9_], the suffix.
    pattern = re.compile(rf"\.{re.escape(path.name)}\.[a-z0-9_]{{8}}\.tmp")
    cutoff = time.time() - max_age_s
    removed: list[Path] = []
    try:
        entries = list(path.parent.iterdir())
    except OSError:  # the save itself succeeded; cleaning up is best effort
        return removed
    for entry in entries:
        if pattern.fullmatch(entry.name):
            with contextlib.suppress(OSError):  # gone already, or not ours to delete
                if entry.lstat().st_mtime < cutoff:
                    entry.unlink()
                    removed.append(entry)
    return removed
