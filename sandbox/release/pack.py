"""Pack the stripped player into one self-extracting file: our own stub (sandbox/release/stub.py)
ahead of the player coded by our context-mixing coder (sandbox/release/cm.py).

Run, the file decodes the player into memory and runs it from there (memfd_create and
execveat; an unnamed O_TMPFILE in $XDG_RUNTIME_DIR or /tmp where memory files are refused), so
it needs no shell, no `xzcat` and no path anyone else can write to, and leaves nothing behind.
Against xz (the shell dropper it replaces) it is smaller by more than the stub's own bytes:
the measurements are in bench/README.md ("release").
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sandbox.release import cm, stub

PACKER = "context mixing (sandbox/release/packer), x86 call filter, memfd stub"


@dataclass(frozen=True)
class Packed:
    """The packed file and its parts: the stub (headers and decoder) and the payload."""

    data: bytes
    stub: int
    coded: cm.Coded
    options: str = PACKER

    @property
    def payload(self) -> int:
        return len(self.coded.payload)

    @property
    def total(self) -> int:
        return len(self.data)


def pack(elf: bytes, folder: Path, code: tuple[int, int] | None = None) -> Packed:
    """The self-extracting intro of the executable `elf` (the coder's files in `folder`);
    `code` is the file range of its machine code (cm.code_range of it, or of the file it was
    stripped from when its section headers are gone)."""
    coded = cm.encode(elf, cm.code_range(elf) if code is None else code, folder)
    image = stub.stub_image()
    # The stub's row: its headers and code, and the zeros after the payload.
    return Packed(stub.self_extracting(coded.payload, image), image.size + len(stub.TAIL), coded)
