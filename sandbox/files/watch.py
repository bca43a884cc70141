"""Watch folders for saved files: debounced, content-compared, editor-agnostic. Never touches GL.

A watchdog Observer watches each root DIRECTORY recursively (never file handles, which editors
that rename over a file would leave behind). Its callbacks only note "something happened to this
path at time t" under a lock; `poll()`, on the caller's thread, picks the paths that are due,
reads them and reports those whose content hash changed or that were deleted. A path is due at
once when its save is complete: closed after writing (inotify's IN_CLOSE_WRITE, watchdog's
FileClosedEvent) or renamed into place. Other events (a write to a file an editor keeps open, a
delete) make it due once quiet for `debounce_s`; so do completed saves that follow each other
within `debounce_s` (a burst of writes is reported at its start and its end, not every time).
So every editor's save pattern reduces to the same thing:
- write in place, several writes, truncate then write: one report once quiet;
- temp file renamed over the target (vim, VS Code, JetBrains safe write): the rename's target is
  noted, the temp file is never reported (see `is_temp_file`);
- delete then create, or rename away then write anew: absence is a transient state.
A file found empty or missing when its window closes gets up to `SETTLE_S` more to come back
before it is reported (an empty file is then reported so that the consumer shows an error; a
deleted one is reported so that the consumer can check `.exists()`).
"""

from __future__ import annotations

import fnmatch
import hashlib
import os
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from types import TracebackType

from watchdog.events import (
    DirCreatedEvent,
    DirDeletedEvent,
    DirMovedEvent,
    FileClosedEvent,
    FileCreatedEvent,
    FileDeletedEvent,
    FileModifiedEvent,
    FileMovedEvent,
    FileSystemEvent,
    FileSystemEventHandler,
)
from watchdog.observers import Observer
from watchdog.observers.api import ObservedWatch

# How long a file may stay empty or missing after its debounce window before it is reported.
SETTLE_S = 0.15
# Completed-save times kept before the stale ones (older than the debounce) are dropped.
_COMPLETED_KEPT = 256
# How often wait() looks for a watched root that is missing (deleted, or not created yet).
LOST_ROOT_RECHECK_S = 0.1
# Editors' temp, backup and swap files: vim (`.x.swp`, `x~`, `4913`), emacs (`.#x`, `#x#`),
# JetBrains safe write, gedit, Kate, and generic `.tmp`.
TEMP_PATTERNS = (
    "*.swp",
    "*.swo",
    "*.swx",
    "*~",
    ".#*",
    "#*#",
    "4913",
    "*___jb_tmp___",
    "*___jb_old___",
    ".goutputstream-*",
    "*.kate-swp",
    "*.tmp",
)
# Opened/closed-without-write events are left out: poll() itself opens files to hash them.
_EVENTS = [
    FileCreatedEvent,
    FileModifiedEvent,
    FileMovedEvent,
    FileDeletedEvent,
    FileClosedEvent,
    DirCreatedEvent,
    DirMovedEvent,
    DirDeletedEvent,
]


def is_temp_file(path: Path) -> bool:
    """Whether `path` names an editor's temp, backup or swap file (never reported)."""
    return any(fnmatch.fnmatchcase(path.name, pattern) for pattern in TEMP_PATTERNS)


def _digest(path: Path) -> str | None:
    """sha1 of a file's bytes; None when it is missing or unreadable."""
    try:
        return hashlib.sha1(path.read_bytes()).hexdigest()
    except OSError:
        return None


class _Recorder(FileSystemEventHandler):
    """Watchdog callback: records touched paths with the time they become due, nothing more."""

    def __init__(self, watcher: ChangeWatcher):
        self._watcher = watcher

    def on_any_event(self, event: FileSystemEvent) -> None:
        if event.is_directory and event.event_type == "modified":
            return  # a folder's own mtime: the entries' events say what changed
        source = Path(os.fsdecode(event.src_path))
        if isinstance(event, FileClosedEvent):
            self._watcher._note([], complete=[source])  # the writer is done with it
        elif isinstance(event, FileMovedEvent):  # renamed into place: its content is whole
            self._watcher._note([source], complete=[Path(os.fsdecode(event.dest_path))])
        else:
            destination = [Path(os.fsdecode(event.dest_path))] if event.dest_path else []
            self._watcher._note([source, *destination])
        if isinstance(event, DirDeletedEvent):
            self._watcher._lose(Path(os.fsdecode(event.src_path)))


class ChangeWatcher:
    """Reports files under `roots` whose content changed (or that were deleted).

    `ignore(path)` may exclude more files; it is called on the caller's thread of `poll()`.
    Thread-safe: `poll()` and `wait()` may be called from any one thread while watchdog's thread
    records events.
    """

    def __init__(
        self,
        roots: Sequence[Path],
        debounce_s: float = 0.03,
        ignore: Callable[[Path], bool] | None = None,
    ):
        self.roots = tuple(Path(r).resolve() for r in roots)
        self.debounce_s = debounce_s
        self._ignore = ignore
        self._cond = threading.Condition()
        self._due: dict[Path, float] = {}  # path -> monotonic time it may be checked
        self._completed: dict[Path, float] = {}  # path -> time of its last completed save
        self._poll_lock = threading.Lock()
        self._hashes: dict[Path, str] = {}
        self._unsettled: dict[Path, float] = {}  # path -> deadline to become non-empty again
        self._handler = _Recorder(self)
        self._observer: Observer | None = None
        self._watches: dict[Path, ObservedWatch] = {}
        self._lost: set[Path] = set()  # roots without a live watch: missing, or were deleted

    def start(self) -> None:
        """Hash every existing file (the baseline), then start watching."""
        with self._poll_lock:
            for root in self.roots:
                for path in self._files_under(root):
                    digest = _digest(path)
                    if digest is not None:
                        self._hashes[path] = digest
        self._observer = Observer()
        self._observer.start()  # before scheduling, so that a missing root fails right here
        for root in self.roots:
            self._watch(root)

    def stop(self) -> None:
        """Stop watching; pending changes are dropped."""
        if self._observer is not None:
            self._observer.stop()
            self._observer.join(timeout=2.0)
            self._observer = None
            self._watches.clear()

    def __enter__(self) -> ChangeWatcher:
        self.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    def poll(self) -> set[Path]:
        """Resolved paths whose content changed since last reported, or that were deleted,
        among those quiet for `debounce_s`. Never blocks on the file system's events."""
        self._rewatch()
        now = time.monotonic()
        with self._cond:
            ready = [p for p, due in self._due.items() if due <= now]
            for path in ready:
                del self._due[path]
        if not ready:
            return set()
        with self._poll_lock:
            changed = set()
            for path in self._expand(ready):
                if self._wanted(path) and self._changed(path, now):
                    changed.add(path.resolve())
            return changed

    def expect(self, path: Path, data: bytes) -> None:
        """The caller is about to write `data` to `path` itself: that save is not a change to
        report (a later save with other content is). Call it before writing."""
        with self._poll_lock:
            self._hashes[Path(path).resolve()] = hashlib.sha1(data).hexdigest()

    def wait(self, timeout: float) -> set[Path]:
        """Block until `poll()` has something to report, or `timeout` seconds pass (→ empty)."""
        deadline = time.monotonic() + timeout
        while True:
            changed = self.poll()
            if changed:
                return changed
            now = time.monotonic()
            if now >= deadline:
                return set()
            with self._cond:
                next_due = min(self._due.values(), default=deadline)
                if self._lost:  # a lost root sends no events: look for it again soon
                    next_due = min(next_due, now + LOST_ROOT_RECHECK_S)
                self._cond.wait(max(0.0, min(deadline, next_due) - now))

    def _note(self, paths: list[Path], complete: Sequence[Path] = ()) -> None:
        """Called on watchdog's thread: these paths changed just now; the `complete` ones were
        closed after writing or renamed into place, so they are due at once (unless another
        completed save of the same path came within the debounce: a burst, coalesced)."""
        now = time.monotonic()
        due = now + self.debounce_s
        with self._cond:
            for path in paths:
                self._due[path] = due
            for path in complete:
                last = self._completed.get(path, -self.debounce_s)
                self._due[path] = now if now - last >= self.debounce_s else due
                self._completed[path] = now
            if len(self._completed) > _COMPLETED_KEPT:  # temp files' names are new each save
                for path, when in list(self._completed.items()):
                    if now - when >= self.debounce_s:
                        del self._completed[path]
            self._cond.notify_all()

    def _lose(self, path: Path) -> None:
        """Called on watchdog's thread: a folder was deleted; if it is a root, its watch died."""
        if path in self.roots:
            with self._cond:
                self._lost.add(path)

    def _watch(self, root: Path) -> None:
        """Start watching `root`, or remember it as lost when it does not exist yet."""
        assert self._observer is not None
        try:
            self._watches[root] = self._observer.schedule(
                self._handler, str(root), recursive=True, event_filter=_EVENTS
            )
        except OSError:
            with self._cond:
                self._lost.add(root)

    def _rewatch(self) -> None:
        """Watch again the lost roots that exist now; their files are checked like new ones."""
        with self._cond:
            back = [root for root in self._lost if root.is_dir()]
            self._lost.difference_update(back)
        for root in back:
            old = self._watches.pop(root, None)
            if old is not None and self._observer is not None:
                self._observer.unschedule(old)
            self._watch(root)
            self._note([root])

    def _defer(self, path: Path, until: float) -> None:
        """Check `path` again at `until`, unless a newer event already scheduled it."""
        with self._cond:
            self._due.setdefault(path, until)
            self._cond.notify_all()

    def _expand(self, paths: list[Path]) -> set[Path]:
        """Files meant by noted paths: a folder stands for its files now and those known in it."""
        files = set()
        for path in paths:
            if path.is_dir():
                files.update(self._files_under(path))
            else:
                files.add(path)
            files.update(known for known in self._hashes if known.is_relative_to(path))
        return files

    def _changed(self, path: Path, now: float) -> bool:
        """Whether `path` is to be reported: its content differs from the last one reported."""
        try:
            empty = path.stat().st_size == 0
        except OSError:
            empty = True  # missing: like empty, maybe on its way back (delete then create)
        if empty and (path in self._hashes or path.exists()):
            deadline = self._unsettled.setdefault(path, now + SETTLE_S)
            if now < deadline:
                self._defer(path, deadline)
                return False
        self._unsettled.pop(path, None)
        digest = _digest(path)
        if digest == self._hashes.get(path):
            return False
        if digest is None:
            del self._hashes[path]
        else:
            self._hashes[path] = digest
        return True

    def _wanted(self, path: Path) -> bool:
        return not is_temp_file(path) and not (self._ignore and self._ignore(path))

    def _files_under(self, folder: Path) -> list[Path]:
        """The wanted regular files below `folder` (following no symlinked folders)."""
        out = []
        for dirpath, _dirs, names in os.walk(folder):
            for name in names:
                path = Path(dirpath, name)
                if path.is_file() and self._wanted(path):
                    out.append(path)
        return out
