"""The release's build folder inside DIR: made fresh for each build, removed afterwards, and
removed by a later build when a SIGKILL left it behind, but only when it is proven ours.

A build folder `.intro-build-XXXX` holds a marker (`MARKER`: host, boot id, pid and the names
we write there) and one folder, `work`, where everything of the build goes. A later build
removes a folder only if its marker names this host, and either another boot or a pid that no
longer runs, and nothing but the marker's names is inside; anything else in DIR that looks like
a build folder (a person's `.intro-build-notes`, a build in progress on another machine sharing
DIR, a folder of ours that something else was put into) is left, with a message naming it.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

BUILD_PREFIX = ".intro-build-"
MARKER = "intro-build.json"
WORK = "work"
_BOOT_ID = Path("/proc/sys/kernel/random/boot_id")


def _boot_id() -> str:
    try:
        return _BOOT_ID.read_text().strip()
    except OSError:
        return ""


def _identity() -> dict[str, object]:
    return {"host": socket.gethostname(), "boot_id": _boot_id(), "pid": os.getpid()}


@contextlib.contextmanager
def build_folder(out_dir: Path, note: Callable[[str], None] = print) -> Iterator[Path]:
    """A fresh build folder in `out_dir` (the `work` folder inside it is yielded), removed
    afterwards however the build ends; folders of our builds that were killed outright are
    removed first, anything else is left and `note`d."""
    for candidate in sorted(out_dir.glob(f"{BUILD_PREFIX}*")):
        why = _why_not_stale(candidate)
        if why is None:
            _remove(candidate, note)
        elif why:
            note(f"left {candidate}: {why}")
    folder = Path(tempfile.mkdtemp(prefix=BUILD_PREFIX, dir=out_dir))
    (folder / MARKER).write_text(json.dumps({**_identity(), "writes": [MARKER, WORK]}) + "\n")
    (folder / WORK).mkdir()
    try:
        yield folder / WORK
    finally:
        _remove(folder, note)


def _why_not_stale(folder: Path) -> str | None:
    """None when `folder` is a build folder of ours whose build is gone; otherwise why it is
    kept ("" for a live build of this process's host: nothing to say)."""
    try:
        marker = json.loads((folder / MARKER).read_text())
        host, boot, pid, writes = marker["host"], marker["boot_id"], marker["pid"], marker["writes"]
    except (OSError, ValueError, KeyError, TypeError):
        return "not made by `sandbox release` (no build marker in it)"
    if host != socket.gethostname():
        return f"a build on host {host} (pid {pid}) may be using it"
    if boot == _boot_id() and _alive(pid):
        return ""  # a build running now on this machine
    extra = sorted(p.name for p in folder.iterdir() if p.name not in writes)
    if extra:
        return f"it holds what no build wrote: {', '.join(extra)}"
    return None


def _remove(folder: Path, note: Callable[[str], None]) -> None:
    """Remove what a build writes in `folder`, then the folder if that emptied it."""
    shutil.rmtree(folder / WORK, ignore_errors=True)
    with contextlib.suppress(FileNotFoundError):
        (folder / MARKER).unlink()
    try:
        folder.rmdir()
    except OSError:
        left = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
        note(f"left {folder}: it holds what no build wrote: {', '.join(left)}")


def _alive(pid: object) -> bool:
    if not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
