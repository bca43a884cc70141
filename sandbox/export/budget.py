"""The 64 KiB budget: how big the release payload is once packed.

Parts: the minified shaders (one concatenated text per folder of `shaders/`: lib, textures,
objects), the calendar data (packed event records, extra params and ship seeds, see
`sandbox.export.pack_events`), the MIDI bytes and the packed parameter values. Each part and the
whole payload (all parts in one stream, as a packer sees one executable) are compressed with
LZMA2 at preset 9 + extreme in raw format (no container header to subtract), the dictionary sized
to the data. LZMA stands in for
an exe packer (the thesis used MEW11, itself LZMA-based; UPX --lzma came within 3 kB of it).

Player allowance: the compiled C++ player after packing. The thesis's 84.0 kB executable packed
to 29.1 kB *including* its shaders and MIDI; its code alone was therefore under 29 kB packed.
We reserve 24 KiB for it, which leaves 40 KiB for everything this sandbox measures.
"""

from __future__ import annotations

import lzma
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sandbox.errors import ShaderSourceError
from sandbox.export import ExportData, ExportEvent, build_export, pack_events, pack_params
from sandbox.export.minify import minify
from sandbox.params import Registry
from sandbox.project import Project

LIMIT = 65_536
PLAYER_ALLOWANCE = 24 * 1024
SHADER_SUFFIXES = (".glsl", ".vert", ".frag", ".geom")
SHADER_GROUPS = ("lib", "textures", "objects")
MIDI_SUFFIXES = (".mid", ".midi")
MIN_DICT_SIZE = 64 * 1024


@dataclass(frozen=True)
class BudgetPart:
    """One part of the payload: raw and compressed bytes, and the files it was made from."""

    name: str
    raw: int
    compressed: int
    files: tuple[str, ...] = ()


@dataclass(frozen=True)
class Budget:
    """The payload's parts and total against the limit, with the player allowance counted."""

    parts: tuple[BudgetPart, ...]
    total_raw: int
    total_compressed: int
    allowance: int = PLAYER_ALLOWANCE
    limit: int = LIMIT

    @property
    def used(self) -> int:
        """Compressed payload plus the player allowance."""
        return self.total_compressed + self.allowance

    @property
    def headroom(self) -> int:
        """Bytes left under the limit (negative when over)."""
        return self.limit - self.used

    @property
    def over_budget(self) -> bool:
        return self.headroom < 0

    @property
    def fraction(self) -> float:
        """Share of the limit in use, for a meter (above 1.0 when over budget)."""
        return self.used / self.limit


def compressed_size(data: bytes) -> int:
    """Bytes of `data` after raw LZMA2, preset 9 extreme (0 for no data)."""
    if not data:
        return 0
    # A dictionary larger than the data finds no more matches, but preset 9's 64 MiB costs
    # ~40 ms per call to set up; sizing it to the data keeps a save-time recompute cheap.
    dict_size = max(MIN_DICT_SIZE, 1 << (len(data) - 1).bit_length())
    lzma2 = {"id": lzma.FILTER_LZMA2, "preset": 9 | lzma.PRESET_EXTREME, "dict_size": dict_size}
    return len(lzma.compress(data, format=lzma.FORMAT_RAW, filters=[lzma2]))


def _read_shader(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ShaderSourceError("not UTF-8 text", path) from None
    except OSError as exc:
        raise ShaderSourceError(f"cannot read: {exc.strerror}", path) from None


def shader_parts(project: Project) -> list[tuple[str, bytes, tuple[str, ...]]]:
    """(part name, minified text, files) per shader folder. Each file is minified on its own,
    its `#include` lines kept, so shared library code is counted once, as a player that
    resolves includes at load time would ship it."""
    groups: dict[str, list[Path]] = {}
    if project.shaders.is_dir():
        for path in sorted(project.shaders.rglob("*")):
            if path.suffix in SHADER_SUFFIXES and path.is_file():
                folder = path.relative_to(project.shaders).parts[0]
                groups.setdefault(folder if folder in SHADER_GROUPS else "other", []).append(path)
    out = []
    for name in (*SHADER_GROUPS, "other"):
        files = groups.get(name, [])
        text = "".join(minify(_read_shader(p)) for p in files)
        out.append((f"shaders/{name}", text.encode(), tuple(project.relative(p) for p in files)))
    return out


def midi_files(project: Project) -> list[Path]:
    """The MIDI files of the project's music folder, sorted."""
    if not project.music.is_dir():
        return []
    return sorted(p for p in project.music.iterdir() if p.suffix.lower() in MIDI_SUFFIXES)


def payload_parts(
    project: Project, data: ExportData, midi: Sequence[Path] | None = None
) -> list[tuple[str, bytes, tuple[str, ...]]]:
    """Every part of the release payload as (name, bytes, files); `midi` defaults to all MIDI
    files in `music/`."""
    midi_paths = midi_files(project) if midi is None else list(midi)
    midi_bytes = b"".join(p.read_bytes() for p in midi_paths)
    return [
        *shader_parts(project),
        ("calendar + seeds", pack_events(data), ()),
        ("music (MIDI)", midi_bytes, tuple(project.relative(p) for p in midi_paths)),
        ("parameters", pack_params(data), ()),
    ]


def compute_budget(
    project: Project,
    registry: Registry,
    events: Sequence[ExportEvent],
    seeds: Sequence[int] = (),
    midi: Sequence[Path] | None = None,
    allowance: int = PLAYER_ALLOWANCE,
) -> Budget:
    """Measure the release payload of `project` with the registry's current values."""
    parts = payload_parts(project, build_export(registry, events, seeds), midi)
    measured = tuple(
        BudgetPart(name, len(raw), compressed_size(raw), files) for name, raw, files in parts
    )
    whole = b"".join(raw for _, raw, _ in parts)
    return Budget(measured, len(whole), compressed_size(whole), allowance)


def format_budget(budget: Budget) -> str:
    """The budget as a plain-text table: parts, total, allowance, headroom and a verdict."""
    width = max(24, *(len(p.name) for p in budget.parts))
    rule = "-" * (width + 26)
    lines = [f"{'part':<{width}} {'raw':>10} {'packed':>10}  ratio", rule]
    for part in budget.parts:
        ratio = f"{part.compressed / part.raw:6.1%}" if part.raw else "     -"
        lines.append(f"{part.name:<{width}} {part.raw:>10,} {part.compressed:>10,} {ratio}")
    lines += [
        rule,
        f"{'payload (one stream)':<{width}} {budget.total_raw:>10,} {budget.total_compressed:>10,}",
        f"{'player code allowance':<{width}} {'':>10} {budget.allowance:>10,}",
        f"{'total':<{width}} {'':>10} {budget.used:>10,}  of {budget.limit:,}",
    ]
    verdict = "OVER BUDGET by" if budget.over_budget else "headroom"
    lines.append(f"{verdict} {abs(budget.headroom):,} bytes ({budget.fraction:.1%} used)")
    lines.append("packed = LZMA2 raw, preset 9e (stands in for an exe packer)")
    return "\n".join(lines)
