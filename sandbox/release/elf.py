"""Reading 64-bit little-endian ELF files (what gcc makes on x86-64): section headers and the
symbol table, enough for the packer (the machine code's range, the stub's layout) and the size
profile. No third-party ELF library: the format's few fixed structs are read with `struct`."""

from __future__ import annotations

import struct
from dataclasses import dataclass

SHF_ALLOC = 0x2
SHT_SYMTAB, SHT_NOBITS = 2, 8


@dataclass(frozen=True)
class Section:
    name: str
    kind: int  # SHT_*
    flags: int  # SHF_*
    address: int
    offset: int  # in the file
    size: int
    link: int  # index of a related section (a symbol table's strings)


@dataclass(frozen=True)
class Symbol:
    name: str
    value: int
    size: int
    kind: int  # STT_*: 0 none, 1 object, 2 function, 3 section, 4 file


def _check(blob: bytes) -> None:
    if blob[:4] != b"\x7fELF" or blob[4] != 2 or blob[5] != 1:
        raise ValueError("not a 64-bit little-endian ELF file")


def _string(blob: bytes, offset: int) -> str:
    return blob[offset : blob.index(b"\0", offset)].decode("utf-8", "replace")


def sections(blob: bytes) -> list[Section]:
    """Every section header in table order, index 0 (the null section) included."""
    _check(blob)
    table = struct.unpack_from("<Q", blob, 0x28)[0]
    entry_size, count, names_index = struct.unpack_from("<HHH", blob, 0x3A)
    if not table or not count:
        return []
    headers = [table + i * entry_size for i in range(count)]
    names = struct.unpack_from("<Q", blob, headers[names_index] + 0x18)[0]
    out = []
    for header in headers:
        name, kind, flags, address, offset, size, link = struct.unpack_from(
            "<IIQQQQI", blob, header
        )
        title = _string(blob, names + name)
        out.append(Section(title, kind, flags, address, offset, size, link))
    return out


def section(blob: bytes, name: str) -> Section:
    """The section `name`; KeyError when the file has none."""
    for candidate in sections(blob):
        if candidate.name == name:
            return candidate
    raise KeyError(name)


def symbols(blob: bytes) -> list[Symbol]:
    """The static symbol table (empty for a stripped file)."""
    found = sections(blob)
    out: list[Symbol] = []
    for table in (s for s in found if s.kind == SHT_SYMTAB):
        strings = found[table.link]
        for at in range(table.offset, table.offset + table.size, 24):
            name, info, _other, _index, value, size = struct.unpack_from("<IBBHQQ", blob, at)
            out.append(Symbol(_string(blob, strings.offset + name), value, size, info & 0xF))
    return out


def segments_end(blob: bytes) -> int:
    """Where the bytes of the last program segment end in the file."""
    _check(blob)
    table = struct.unpack_from("<Q", blob, 0x20)[0]
    entry_size, count = struct.unpack_from("<HH", blob, 0x36)
    end = table + entry_size * count
    for i in range(count):
        offset, _vaddr, _paddr, filesz = struct.unpack_from(
            "<QQQQ", blob, table + i * entry_size + 8
        )
        end = max(end, offset + filesz)
    return end


def drop_sections(blob: bytes) -> bytes:
    """The executable without its section headers and whatever only they point to (what
    `sstrip` does): cut after the last segment's bytes, the header's section fields zeroed."""
    end = segments_end(blob)
    out = bytearray(blob[:end])
    struct.pack_into("<Q", out, 0x28, 0)  # e_shoff
    struct.pack_into("<HH", out, 0x3C, 0, 0)  # e_shnum, e_shstrndx
    return bytes(out)
