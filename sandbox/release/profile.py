"""Where the bytes of a release go: every byte of the stripped executable is given an owner (a
C function, a datum of the player's code, an item of a data part, or a piece of the ELF's own
structure), and each owner's packed share is the bits the coder spent on its bytes
(sandbox/release/cm.py) -- an exact split of the payload, not an estimate from packing each
piece alone.

Owners come from the link map (sandbox/release/linkmap.py: each function and datum is an input
section of its own) mapped onto the stripped file through its section headers (stripping keeps
every address), and from the data parts' own items (a shader's text inside the part's
literals), found by their bytes.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from sandbox.release import elf as elffile
from sandbox.release.cm import Coded
from sandbox.release.linkmap import InputSection
from sandbox.release.part import DataPart
from sandbox.release.player_tree import player_files

CODE = "code"
ELF = "ELF"
# Names gcc gives copies of a function (link-time privatised, split, specialised).
_CLONE_SUFFIX = re.compile(r"(\.(lto_priv|part|constprop|isra|cold|localalias)(\.\d+)?)+$")
_DEFINITION = re.compile(
    r"^(?:__attribute__\(\([^)]*\)\)\s*)?[A-Za-z_][\w \t\*]*?\b([A-Za-z_]\w*)\s*(\(|\[|=)",
    re.MULTILINE,
)
# Sections the linker makes (dynamic linking, notes), booked to the first object in the map.
_LINKER_MADE = (".interp", ".gnu", ".dyn", ".rela", ".got", ".note", ".hash", ".plt")
# gcc's placement prefixes of a function's section (`.text.startup.main`).
_PLACEMENT = re.compile(r"^(startup|unlikely|hot|exit)\.")
_LITERALS = {
    "str": "string literals",
    "cst": "floating-point and vector constants",
}


@dataclass(frozen=True)
class Item:
    """One owner of bytes: its group (`code`, `ELF` or a data part's name), name, where it is
    defined, its bytes in the executable and the bits the coder spent on them."""

    group: str
    name: str
    where: str
    raw: int
    bits: float

    @property
    def packed(self) -> float:
        return self.bits / 8


@dataclass(frozen=True)
class Profile:
    items: tuple[Item, ...]  # sorted by packed share, largest first

    def group_totals(self) -> dict[str, tuple[int, float]]:
        """(raw, packed) of each group."""
        out: dict[str, tuple[int, float]] = {}
        for item in self.items:
            raw, packed = out.get(item.group, (0, 0.0))
            out[item.group] = (raw + item.raw, packed + item.packed)
        return out


def profile(
    stripped: bytes,
    layout: Sequence[elffile.Section],
    sections: Sequence[InputSection],
    parts: Sequence[DataPart],
    coded: Coded,
    player_dir: Path,
) -> Profile:
    """The owners of `stripped`'s bytes (the link map's `sections`, the data `parts`) and the
    packed share of each (`coded`: `stripped` as the coder coded it). `layout` is the section
    headers of the executable before stripping (which keeps every loaded section where it was,
    and then drops the headers)."""
    owner = np.zeros(len(stripped), dtype=np.int32)
    keys: list[tuple[str, str, str]] = [(ELF, "headers, padding and the rest", "")]
    index: dict[tuple[str, str, str], int] = {keys[0]: 0}

    def own(start: int, end: int, key: tuple[str, str, str]) -> None:
        if key not in index:
            index[key] = len(keys)
            keys.append(key)
        owner[start:end] = index[key]

    placed = [s for s in layout if s.flags & elffile.SHF_ALLOC and s.size]
    for s in placed:
        if s.kind != elffile.SHT_NOBITS:
            own(s.offset, s.offset + s.size, (ELF, _structure(s.name), "the linker"))
    part_of = {f"data_{p.name}.o": p for p in parts}
    where = definitions(player_dir)
    filled: set[str] = set()
    for piece in sections:
        home = next((s for s in placed if s.address <= piece.address < s.address + s.size), None)
        if home is None or home.kind == elffile.SHT_NOBITS:
            continue  # not loaded (notes, comments) or zero-filled (.bss)
        start = home.offset + piece.address - home.address
        end = start + piece.size
        part = part_of.get(Path(piece.file).name)
        if part is None and piece.name.startswith(_LINKER_MADE):
            continue
        filled.add(home.name)
        if part is not None:
            name = _datum(piece.name, "literals")
            name = "literals" if re.fullmatch(r"(str|cst)\d+(\.\d+)?", name) else name
            own(start, end, (part.name, name, "generated data"))
            literals = index[(part.name, name, "generated data")]
            for label, text in part.items:  # a part's literals split up by what they are
                at = stripped.find(text + b"\0", start, end)
                while at >= 0 and owner[at] != literals:  # that copy is another item's
                    at = stripped.find(text + b"\0", at + 1, end)
                if at >= 0:
                    own(at, at + len(text) + 1, (part.name, label, "generated data"))
        elif "player-code" in Path(piece.file).name:
            own(start, end, _code_owner(piece.name, where))
        else:
            own(start, end, (CODE, "C run-time start-up", Path(piece.file).name))
    for i, (group, name, by) in enumerate(keys):  # what is left of a section the pieces filled
        if group == ELF and by == "the linker" and name in filled:  # `.text` and the like
            keys[i] = (ELF, f"{name}: alignment padding", by)
    bits = np.bincount(owner, weights=coded.costs.astype(np.float64), minlength=len(keys))
    raw = np.bincount(owner, minlength=len(keys))
    items = [Item(*key, int(raw[i]), float(bits[i])) for i, key in enumerate(keys) if raw[i]]
    return Profile(tuple(sorted(items, key=lambda item: -item.bits)))


def _structure(section: str) -> str:
    """What a section the linker makes is for."""
    if section in (".text", ".rodata", ".data", ".init", ".fini"):
        return section
    if section.startswith((".dyn", ".gnu", ".rela", ".got", ".interp", ".hash")):
        return f"dynamic linking: {section}"
    return section


def _datum(section: str, anonymous: str) -> str:
    """A datum's name from its section (`.rodata.intro_params` → `intro_params`)."""
    for prefix in (".rodata.", ".data.rel.ro.", ".data.", ".bss."):
        if section.startswith(prefix):
            return section[len(prefix) :]
    return anonymous


def _code_owner(section: str, where: dict[str, str]) -> tuple[str, str, str]:
    if section.startswith(".text."):
        name = _CLONE_SUFFIX.sub("", _PLACEMENT.sub("", section[len(".text.") :]))
        return CODE, f"{name}()", where.get(name, "")
    words = _datum(section, "").split(".")
    for prefix, label in _LITERALS.items():
        if words[0].startswith(prefix):  # `.rodata.str1.1`, `.rodata.cst8`: the code's pools
            return CODE, label, "player/*.c"
        if len(words) > 1 and words[1].startswith(prefix):  # `.rodata.main.str1.1`
            function = _CLONE_SUFFIX.sub("", words[0])
            return CODE, f"{label} of {function}()", where.get(function, "")
    name = _CLONE_SUFFIX.sub("", ".".join(words)) or "constants"
    return CODE, name, where.get(name.split(".")[0], "")


@cache
def _definitions_in(text: str, file: str) -> tuple[tuple[str, str], ...]:
    found = []
    for match in _DEFINITION.finditer(text):
        rest = re.search(r"[;{]", text[match.end() :])
        prototype = match.group(2) == "(" and rest is not None and rest.group() == ";"
        if not prototype:
            found.append((match.group(1), file))
    return tuple(found)


def definitions(player_dir: Path) -> dict[str, str]:
    """Function and top-level data names → the C file(s) defining them (static names that
    several files define are joined with `|`)."""
    out: dict[str, set[str]] = {}
    for path in player_files(player_dir, "*.c"):
        relative = path.relative_to(player_dir).as_posix()
        for name, file in _definitions_in(path.read_text(), relative):
            out.setdefault(name, set()).add(file)
    return {name: "|".join(sorted(files)) for name, files in out.items()}
