"""The size table of a release: code, each data part, the dropper and the packed total,
against the 64 KiB limit.

What each figure means (a packer sees one stream, so no part has an exact packed size):
- a data part's *in ELF* is the bytes it puts into the executable: its C definitions compiled
  alone with the size flags (`.rodata`/`.data` of that object file, strings included);
- its *packed alone* is those bytes compressed by themselves, as the payload is: an upper
  bound of its share (inside the one stream it also shares matches with the rest);
- *code + ELF* is everything else of the stripped executable (machine code, ELF headers,
  dynamic linking tables, padding); its packed figure is the payload less the data parts
  packed alone, so the rows add up to the total exactly;
- *dropper* is the shell line ahead of the payload; *total* is the size of `DIR/intro`.
"""

from __future__ import annotations

import struct
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sandbox.errors import SandboxError
from sandbox.release.compile import (
    PLAYER_DIR,
    SIZE_FLAGS,
    WARNINGS,
    explain_compiler_error,
    find_gcc,
)
from sandbox.release.data import DataPart
from sandbox.release.pack import Packed, smallest_stream

LIMIT = 65_536
# What a target's table calls its executable and the part ahead of the packed stream.
EXECUTABLE = {"linux": "ELF", "windows": "PE"}
LOADER = {"linux": "dropper", "windows": "stub (decoder, loader)"}
OUTPUT = {"linux": "intro", "windows": "intro.exe"}
SHF_ALLOC, SHF_EXECINSTR, SHT_PROGBITS = 0x2, 0x4, 1


@dataclass(frozen=True)
class SizeRow:
    """One row of the table: bytes in the executable and packed."""

    name: str
    raw: int
    packed: int


@dataclass(frozen=True)
class SizeTable:
    """A release's sizes; `total` is the packed file's size."""

    rows: tuple[SizeRow, ...]  # code + ELF, then each data part
    elf: int
    payload: int
    dropper: int
    options: str
    limit: int = LIMIT
    target: str = "linux"

    @property
    def total(self) -> int:
        return self.dropper + self.payload

    @property
    def headroom(self) -> int:
        """Bytes left under the limit (negative when over)."""
        return self.limit - self.total

    @property
    def over_limit(self) -> bool:
        return self.total > self.limit

    @property
    def fraction(self) -> float:
        """Share of the limit in use, for a meter (above 1.0 when over)."""
        return self.total / self.limit

    def to_json(self) -> dict:
        """Plain data (the panel gets the table from a child process this way)."""
        return {
            "rows": [[r.name, r.raw, r.packed] for r in self.rows],
            "elf": self.elf,
            "payload": self.payload,
            "dropper": self.dropper,
            "options": self.options,
            "limit": self.limit,
            "target": self.target,
        }

    @classmethod
    def from_json(cls, data: dict) -> SizeTable:
        rows = tuple(SizeRow(name, raw, packed) for name, raw, packed in data["rows"])
        fields = ("elf", "payload", "dropper", "options", "limit", "target")
        return cls(rows, **{k: data[k] for k in fields if k in data})


def object_data(path: Path) -> bytes:
    """The allocated, non-code PROGBITS sections of an ELF64 object file (unwinding tables
    aside), concatenated: the bytes its definitions add to an executable."""
    blob = path.read_bytes()
    shoff = struct.unpack_from("<Q", blob, 0x28)[0]
    entsize, count, names_index = struct.unpack_from("<HHH", blob, 0x3A)
    headers = [shoff + i * entsize for i in range(count)]
    names_offset = struct.unpack_from("<Q", blob, headers[names_index] + 0x18)[0]
    out = bytearray()
    for header in headers:
        name, kind, flags = struct.unpack_from("<IIQ", blob, header)
        offset, size = struct.unpack_from("<QQ", blob, header + 0x18)
        title = blob[names_offset + name : blob.index(b"\0", names_offset + name)]
        data = kind == SHT_PROGBITS and flags & SHF_ALLOC and not flags & SHF_EXECINSTR
        if data and not title.startswith(b".eh_frame"):
            out += blob[offset : offset + size]
    return bytes(out)


def part_bytes(part: DataPart, player_dir: Path = PLAYER_DIR) -> bytes:
    """What `part` alone puts into the executable: its definitions compiled with the size flags
    (pointers between its tables are relocations, left as zeros in an object file)."""
    if not part.source.strip():
        return b""
    with tempfile.TemporaryDirectory(prefix="intro-part-") as folder:
        source = Path(folder) / f"data_{part.name}.c"
        source.write_text(f'#include "data.h"\n{part.source}')
        obj = source.with_suffix(".o")
        command = [find_gcc(), *WARNINGS, *SIZE_FLAGS, f"-I{player_dir}", "-c", str(source)]
        result = subprocess.run([*command, "-o", str(obj)], capture_output=True, text=True)
        if result.returncode != 0:
            raise SandboxError(explain_compiler_error(result.stderr))
        return object_data(obj)


def size_table(
    parts: Sequence[DataPart],
    elf: Path,
    packed: Packed,
    limit: int = LIMIT,
    player_dir: Path = PLAYER_DIR,
    target: str = "linux",
) -> SizeTable:
    """Measure the release whose stripped executable is `elf` and packed file is `packed`."""
    data_rows = []
    for part in parts:
        raw = part_bytes(part, player_dir)
        data_rows.append(SizeRow(part.name, len(raw), len(smallest_stream(raw)[0]) if raw else 0))
    elf_size = elf.stat().st_size
    code = SizeRow(
        f"code + {EXECUTABLE[target]}",
        elf_size - sum(r.raw for r in data_rows),
        packed.payload - sum(r.packed for r in data_rows),
    )
    return SizeTable(
        (code, *data_rows), elf_size, packed.payload, packed.dropper, packed.options, limit, target
    )


def format_table(table: SizeTable) -> str:
    """The table as text: rows, payload, dropper, total against the limit and a verdict."""
    width = 22
    rule = "-" * (width + 24)
    executable = EXECUTABLE[table.target]
    lines = [f"{'part':<{width}} {'in ' + executable:>10} {'packed':>10}", rule]
    for row in table.rows:
        lines.append(f"{row.name:<{width}} {row.raw:>10,} {row.packed:>10,}")
    lines += [
        rule,
        f"{'payload (one stream)':<{width}} {table.elf:>10,} {table.payload:>10,}",
        f"{LOADER[table.target]:<{width}} {'':>10} {table.dropper:>10,}",
        f"{f'total ({OUTPUT[table.target]})':<{width}} {'':>10} {table.total:>10,}"
        f"  of {table.limit:,}",
    ]
    verdict = "OVER THE LIMIT by" if table.over_limit else "headroom"
    lines.append(f"{verdict} {abs(table.headroom):,} bytes ({table.fraction:.1%} used)")
    lines.append(
        f"packed: {table.options}; a data part's figure is it packed alone, "
        f"code + {executable}'s is the rest of the stream"
    )
    return "\n".join(lines)
