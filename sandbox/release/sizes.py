"""The size table of a release: code, each data part, the stub and the packed total, against
the 64 KiB limit, and (with `detail`) the size profile of sandbox/release/profile.py.

What each figure means:
- a row's *in ELF* is the bytes it owns in the stripped executable (a data part: its
  definitions, as the link map places them; code + ELF: everything else, machine code, the
  code's constants, the ELF's headers and dynamic-linking tables, alignment padding);
- its *packed* is the bits the coder spent on those bytes, so the rows add up to the payload
  (code + ELF also carries the payload's 12-byte header and the coder's last bytes);
- *stub* is what runs first: our ELF header and the decoder, and the packed opcode tables its
  model reads; *total* is the size of DIR/intro.

The Windows table (`pe_size_table`) is packed by the same coder, but the PE build has no link
map to place the parts in the file: a data part's *packed* is its bytes coded alone (an upper
bound of its share), code + PE the rest of the payload, so its rows add up too; the stub
again carries the opcode tables' bits.
"""

from __future__ import annotations

import struct
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.release import cm, elf
from sandbox.release.compile import (
    PLAYER_DIR,
    SIZE_FLAGS,
    WARNINGS,
    explain_compiler_error,
    find_gcc,
)
from sandbox.release.linkmap import read_map
from sandbox.release.pack import Packed
from sandbox.release.pack_pe import PackedPe
from sandbox.release.part import DataPart
from sandbox.release.profile import ELF, Item, profile

LIMIT = 65_536
CODE_ROW = "code + ELF"
# What a target's table calls its executable, the part ahead of the payload and the file.
EXECUTABLE = {"linux": "ELF", "windows": "PE"}
LOADER = {"linux": "stub", "windows": "stub (decoder, loader)"}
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
    """A release's sizes; `total` is the packed file's size; `items` the size profile (empty
    unless asked for), largest packed share first."""

    rows: tuple[SizeRow, ...]  # code + ELF, then each data part
    elf: int
    payload: int
    stub: int
    options: str
    limit: int = LIMIT
    items: tuple[Item, ...] = field(default=())
    target: str = "linux"

    @property
    def total(self) -> int:
        return self.stub + self.payload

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
            "stub": self.stub,
            "options": self.options,
            "limit": self.limit,
            "items": [[i.group, i.name, i.where, i.raw, i.bits] for i in self.items],
            "target": self.target,
        }

    @classmethod
    def from_json(cls, data: dict) -> SizeTable:
        rows = tuple(SizeRow(name, raw, packed) for name, raw, packed in data["rows"])
        items = tuple(Item(*item) for item in data.get("items", ()))
        fields = ("elf", "payload", "stub", "options", "limit", "target")
        return cls(rows, **{k: data[k] for k in fields if k in data}, items=items)


def split_tables(coded: cm.Coded, stub: int) -> tuple[int, int]:
    """The payload's bytes less the decoder's packed opcode tables, and the stub's bytes with
    them: the tables are the decoder's, whatever it unpacks."""
    tables = round(coded.table_bits / 8)
    return len(coded.payload) - tables, stub + tables


def size_table(
    parts: Sequence[DataPart],
    unstripped: Path,
    stripped: Path,
    packed: Packed,
    limit: int = LIMIT,
    detail: bool = False,
    player_dir: Path = PLAYER_DIR,
) -> SizeTable:
    """Measure the release: `unstripped` is the linked player (its link map beside it, as
    compile_player writes it), `stripped` what was packed into `packed`."""
    blob = stripped.read_bytes()
    sections = read_map(Path(f"{unstripped}.map"))
    layout = elf.sections(unstripped.read_bytes())
    found = profile(blob, layout, sections, parts, packed.coded, player_dir)
    totals = found.group_totals()
    data_rows = []
    for part in parts:
        raw, share = totals.get(part.name, (0, 0.0))
        data_rows.append(SizeRow(part.name, raw, round(share)))
    payload, stub = split_tables(packed.coded, packed.stub)
    code = SizeRow(
        CODE_ROW,
        len(blob) - sum(r.raw for r in data_rows),
        payload - sum(r.packed for r in data_rows),
    )
    items = found.items if detail else ()
    return SizeTable((code, *data_rows), len(blob), payload, stub, packed.options, limit, items)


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
        source.write_text(f'#include "data/data.h"\n{part.source}')
        obj = source.with_suffix(".o")
        command = [find_gcc(), *WARNINGS, *SIZE_FLAGS, f"-I{player_dir}", "-c", str(source)]
        result = subprocess.run([*command, "-o", str(obj)], capture_output=True, text=True)
        if result.returncode != 0:
            raise SandboxError(explain_compiler_error(result.stderr))
        return object_data(obj)


def packed_alone(data: bytes) -> int:
    """The bytes the coder spends on `data` coded on its own (no code range)."""
    if not data:
        return 0
    with tempfile.TemporaryDirectory(prefix="intro-part-") as folder:
        return round(cm.encode(data, (0, 0), Path(folder)).bits(0, len(data)) / 8)


def pe_size_table(
    parts: Sequence[DataPart],
    exe: Path,
    packed: PackedPe,
    limit: int = LIMIT,
    player_dir: Path = PLAYER_DIR,
) -> SizeTable:
    """Measure the Windows release whose stripped executable `exe` was packed into `packed`."""
    data_rows = []
    for part in parts:
        raw = part_bytes(part, player_dir)
        data_rows.append(SizeRow(part.name, len(raw), packed_alone(raw)))
    size = exe.stat().st_size
    payload, stub = split_tables(packed.coded, packed.stub)
    code = SizeRow(
        f"code + {EXECUTABLE['windows']}",
        size - sum(r.raw for r in data_rows),
        payload - sum(r.packed for r in data_rows),
    )
    return SizeTable(
        (code, *data_rows), size, payload, stub, packed.options, limit, target="windows"
    )


def format_table(table: SizeTable) -> str:
    """The table as text: rows, payload, stub, total against the limit and a verdict."""
    width = 22
    rule = "-" * (width + 24)
    executable = EXECUTABLE[table.target]
    lines = [f"{'part':<{width}} {'in ' + executable:>10} {'packed':>10}", rule]
    for row in table.rows:
        lines.append(f"{row.name:<{width}} {row.raw:>10,} {row.packed:>10,}")
    lines += [
        rule,
        f"{'payload (one stream)':<{width}} {table.elf:>10,} {table.payload:>10,}",
        f"{LOADER[table.target]:<{width}} {'':>10} {table.stub:>10,}",
        f"{f'total ({OUTPUT[table.target]})':<{width}} {'':>10} {table.total:>10,}"
        f"  of {table.limit:,}",
    ]
    verdict = "OVER THE LIMIT by" if table.over_limit else "headroom"
    lines.append(f"{verdict} {abs(table.headroom):,} bytes ({table.fraction:.1%} used)")
    if table.target == "windows":
        lines.append(
            f"packed: {table.options}; a data part's figure is it coded alone, "
            f"code + {executable}'s is the rest of the stream"
        )
    else:
        lines.append(
            f"packed: {table.options}; a row's packed figure is the coder's bits for its bytes"
        )
    return "\n".join(lines)


def format_detail(table: SizeTable, top: int = 40) -> str:
    """The size profile as text: the `top` items by packed share (all with top=0), each with
    its group, where it is defined, raw bytes and share of the payload, then a line per group."""
    items = table.items[:top] if top else table.items
    lines = [
        f"{'packed':>8} {'share':>6} {'in ELF':>8}  {'part':<10} item (defined in)",
        "-" * 78,
    ]
    for item in items:
        share = item.packed / table.payload if table.payload else 0.0
        name = f"{item.name} ({item.where})" if item.where else item.name
        lines.append(f"{item.packed:>8,.0f} {share:>6.1%} {item.raw:>8,}  {item.group:<10} {name}")
    left = len(table.items) - len(items)
    if left > 0:
        rest = sum(item.packed for item in table.items[len(items) :])
        lines.append(f"{rest:>8,.0f}  ... {left} more items (--top 0 lists them all)")
    lines.append("-" * 78)
    groups: dict[str, float] = {}
    for item in table.items:
        key = "ELF structure" if item.group == ELF else item.group
        groups[key] = groups.get(key, 0.0) + item.packed
    lines.append(
        "by part: "
        + ", ".join(f"{k} {v:,.0f}" for k, v in sorted(groups.items(), key=lambda kv: -kv[1]))
    )
    return "\n".join(lines)
