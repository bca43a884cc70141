"""Build outputs kept between releases, keyed by a hash of everything that made them: the
packer's encoder and stub, and the player's compiled code (sandbox/release/compile.py), so a
release or a budget measurement after a save compiles only what the save changed.

The cache is `$SANDBOX_CACHE` or `$XDG_CACHE_HOME/intro-sandbox` (`~/.cache/intro-sandbox`).
An entry is written to a temporary name in the cache and renamed into place, so two builds
at once (two windows, a release beside the panel's meter) never see half an entry.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import subprocess
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

from sandbox.core.errors import SandboxError


def cache_dir() -> Path:
    """The folder the entries live in (created on first use)."""
    root = os.environ.get("SANDBOX_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "intro-sandbox"


@functools.cache
def compiler_identity(gcc: str) -> str:
    """gcc's version and target: a new compiler makes new entries."""
    result = subprocess.run([gcc, "-v"], capture_output=True, text=True)
    if result.returncode != 0:
        raise SandboxError(f"{gcc} -v failed:\n{result.stderr.strip()}")
    return result.stderr.strip().splitlines()[-1]


def content_key(parts: Iterable[str | bytes | Path]) -> str:
    """A hash of strings, bytes and files' contents (paths are read, not named)."""
    digest = hashlib.sha256()
    for part in parts:
        if isinstance(part, Path):
            data = part.read_bytes()
            digest.update(part.name.encode())
        else:
            data = part.encode() if isinstance(part, str) else part
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)
    return digest.hexdigest()[:32]


def cached(name: str, key: str, make: Callable[[Path], None]) -> Path:
    """The entry `name` for `key`: `make(path)` writes it when it is not there yet."""
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    entry = folder / f"{name}-{key}"
    if entry.exists():
        return entry
    handle, temp = tempfile.mkstemp(prefix=f".{name}-", dir=folder)
    os.close(handle)
    try:
        make(Path(temp))
        os.replace(temp, entry)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp)
    return entry
