"""Short names for the release, chosen once for the project and applied on both sides of every
name the C player and the shaders share, so neither carries the long spelling:

- the shaders' interface (uniforms, attributes, varyings, outputs), renamed in the minified
  shaders (sandbox/release/glsl/minify.py, `interface`) and, in the player's C sources and the
  generated data alike, wherever a string literal spells one of them exactly (but a
  scene's name or an object's id, which only spells it by chance; `rewrite_c`:
  `uniform_1f(p, "u_opacity", v)` in any C file, old or new, is covered with no edit). A name
  the player may build at run time (matched by the format of an `snprintf` or `sprintf` in
  its sources, such as `"u_%s"`) keeps its spelling, so nothing it looks up goes missing;
- the shaders' own identifiers (sandbox/release/glsl/rename.py's shared names);
- in the size build, each call of `param("id")` or `param_values("id")` with a literal id
  becomes a call by the id's hash (data_params.py), so that no id string is left.

The rewritten C files are copies in the build folder, each starting with a `#line` naming its
original, so that gcc's messages point at the file a person edits.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.release.data_params import id_hash
from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.glsl import units as glsl_units
from sandbox.release.glsl.minify import SHADER_SUFFIXES, strip_comments, tokens
from sandbox.release.glsl.names import is_reserved
from sandbox.release.player_tree import player_files

_STRING = re.compile(r'"((?:\\.|[^"\\\n])*)"')
_FORMAT = re.compile(r"%[-+ #0]*\d*(?:\.\d+)?[hlLqjzt]*[diouxXeEfgGcsp]")
_PARAM_CALL = re.compile(r'\b(param|param_values)\s*\(\s*"([^"\\\n]*)"\s*\)')
_C_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)
_BUILDS_STRING = re.compile(r'\bs(?:n)?printf\s*\([^;"]*"((?:\\.|[^"\\\n])*)"')
# A scene's name or an object's id in the generated data (data/timeline.h's FACE_NAME): what a
# person typed, which may happen to spell a uniform's name, and must reach --state as typed.
_FACE_NAME = re.compile(r"FACE_NAME\(\s*(?:\.id\s*=\s*)?$")


@dataclass(frozen=True)
class ReleaseNames:
    """The release's renamings: shader interface names (both sides) and shader identifiers."""

    interface: dict[str, str] = field(default_factory=dict)
    preferred: dict[str, str] = field(default_factory=dict)


def string_formats(player_dir: Path) -> list[str]:
    """The format literal of every `snprintf`/`sprintf` in the player's C sources (comments
    aside): how it builds strings at run time."""
    found: list[str] = []
    for path in player_files(player_dir, "*.[ch]"):
        found += _BUILDS_STRING.findall(_C_COMMENT.sub(" ", path.read_text()))
    return found


def runtime_patterns(formats: list[str]) -> list[re.Pattern[str]]:
    """What the player may build names from: each format as a pattern (`u_%s` → `u_.*`) of the
    strings it can make."""
    patterns = []
    for text in formats:
        if _FORMAT.search(text):
            parts = [re.escape(p) for p in _FORMAT.split(text)]
            patterns.append(re.compile(".*".join(parts)))
    return patterns


def release_names(project_root: Path, player_dir: Path) -> ReleaseNames:
    """The renamings for the project's shaders and the player in `player_dir`."""
    shaders = []
    for path in sorted((project_root / "shaders").rglob("*")):
        if path.suffix in SHADER_SUFFIXES and path.is_file():
            shaders.append(
                glsl_units.parse(strip_comments(path.read_text(errors="replace")), tokens)
            )
    interface: set[str] = set()
    for units in shaders:
        interface |= glsl_rename.interface_names(units)
    patterns = runtime_patterns(string_formats(player_dir))
    renamable = frozenset(
        n for n in interface if not is_reserved(n) and not any(p.fullmatch(n) for p in patterns)
    )
    names = glsl_rename.shared_names(shaders, renamable)  # one ranking: the most used shortest
    return ReleaseNames(
        {old: new for old, new in names.items() if old in renamable},
        {old: new for old, new in names.items() if old not in renamable},
    )


def rewrite_c(
    text: str, path: Path, interface: Mapping[str, str], param_salt: int | None = None
) -> str:
    """C source `text` (from `path`) with every string literal that spells an interface name
    replaced by its new name (a scene name or object id written through FACE_NAME aside) and,
    with `param_salt`, every literal `param("id")` call by its call by hash; led by a `#line`
    for `path`."""

    def call(match: re.Match[str]) -> str:
        kind, parameter = match.groups()
        return f"{kind}_hashed({id_hash(parameter, param_salt)}u)"

    def literal(match: re.Match[str]) -> str:
        new = interface.get(match.group(1))
        if new is None or _FACE_NAME.search(text, max(0, match.start() - 32), match.start()):
            return match.group()
        return f'"{new}"'

    if param_salt is not None:
        text = _PARAM_CALL.sub(call, text)
    return f'#line 1 "{path}"\n' + _STRING.sub(literal, text)


def literal_param_ids(player_dir: Path) -> list[tuple[Path, int, str]]:
    """(file, line, id) of every `param("id")` or `param_values("id")` call with a literal id."""
    found = []
    for path in player_files(player_dir, "*.c"):
        text = path.read_text()
        for match in _PARAM_CALL.finditer(text):
            found.append((path, text.count("\n", 0, match.start()) + 1, match.group(2)))
    return found


def check_param_ids(player_dir: Path, ids: set[str]) -> None:
    """SandboxError at the first literal parameter id the project does not have."""
    for path, line, parameter in literal_param_ids(player_dir):
        if parameter not in ids:
            raise SandboxError(f"parameter {parameter} is not in this project", path, line)
