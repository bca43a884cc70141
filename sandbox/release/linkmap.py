"""GNU ld's link map (`-Wl,-Map=FILE`): which input section of which object file landed at
which address of the executable, after --gc-sections. With -ffunction-sections and
-fdata-sections every function and datum is an input section of its own (`.text.play`,
`.rodata.intro_params`), so the map names the bytes of the release one by one."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

# ` .text.play  0x0000000000411cc0  0x468 /path/obj.o`, the name alone on its line when long.
_INPUT = re.compile(r"^ (\S+)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
_NAME_ONLY = re.compile(r"^ (\S+)$")
_ADDRESS_SIZE_FILE = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")


@dataclass(frozen=True)
class InputSection:
    """One input section placed in the executable."""

    name: str  # e.g. ".text.play", ".rodata.intro_params", ".rodata.str1.1"
    address: int
    size: int
    file: str  # the object (or archive member) it came from


def read_map(path: Path) -> list[InputSection]:
    """The placed, non-empty input sections of the map at `path`, by address."""
    lines = path.read_text(errors="replace").splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith("Linker script and")), 0)
    found: list[InputSection] = []
    pending: str | None = None
    for line in lines[start:]:
        if pending is not None:
            match = _ADDRESS_SIZE_FILE.match(line)
            if match:
                found.append(_section(pending, *match.groups()))
            pending = None
            continue
        match = _INPUT.match(line)
        if match:
            found.append(_section(*match.groups()))
            continue
        name = _NAME_ONLY.match(line)
        if name and not name.group(1).startswith(("*", "0x")):
            pending = name.group(1)
    return sorted((s for s in found if s.size and s.address), key=lambda s: s.address)


def _section(name: str, address: str, size: str, file: str) -> InputSection:
    return InputSection(name, int(address, 16), int(size, 16), file.strip())
