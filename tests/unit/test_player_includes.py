"""The C player is layered as the Python package is (docs/architecture.md): its folders in an
order, each file including only its own folder's headers and those of lower folders, no
include circle, and every header's functions defined in the C file of the same name — a header
declaring what a higher file defines (the loading bar's counters in app/play.c, once) is an
arrow up the layers that no include line shows."""

from __future__ import annotations

import re
from pathlib import Path

from sandbox.release.player_tree import PLAYER_DIR, player_files
from sandbox.release.profile import definitions

# Lowest first; folders on one row do not include each other.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("data",),
    ("core",),
    ("procgen",),
    ("audio", "timeline"),
    ("gl",),
    ("platform", "render"),
    ("app",),
)
RANK = {folder: rank for rank, folders in enumerate(LAYERS) for folder in folders}
# Headers whose functions live elsewhere by design: the platform's in one file per system,
# the generated data's tables in the release's data files.
IMPLEMENTED_ELSEWHERE = {"platform/platform.h"}

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)
# A prototype at the top of a header: `type name(args);` (no body), possibly over lines.
_PROTOTYPE = re.compile(r"^[A-Za-z_][\w \t\*]*?\b([a-z]\w*)\s*\([^;{}]*\)\s*;", re.M)


def includes(root: Path = PLAYER_DIR) -> dict[str, set[str]]:
    """Each player file (relative path) → the player headers it includes."""
    graph = {}
    for path in player_files(root, "*.[ch]"):
        name = path.relative_to(root).as_posix()
        graph[name] = {inc for inc in _INCLUDE.findall(path.read_text()) if "/" in inc}
    return graph


def allowed(name: str, header: str) -> bool:
    """Whether `name` may include `header`: its own folder or a lower one. The generated
    tables' declarations (data/, the lowest) are the one exception: data/PART.h is written
    in the types of the layer PART that reads it (data/timeline.h in timeline/state.h's)."""
    mine, theirs = name.split("/")[0], header.split("/")[0]
    if mine == "data" and Path(name).stem == theirs:
        return True
    return mine == theirs or RANK[theirs] < RANK[mine]


def upward_includes(graph: dict[str, set[str]]) -> list[str]:
    arrows = []
    for name, headers in sorted(graph.items()):
        for header in sorted(headers):
            if not allowed(name, header):
                arrows.append(f"{name} -> {header}")
    return arrows


def test_every_player_file_is_in_a_layer_folder():
    loose = [n for n in includes() if "/" not in n or n.split("/")[0] not in RANK]
    assert loose == []


# Headers generated at build time (sandbox/release/gl_functions.py, linux_imports.py).
GENERATED = ("gl_functions.h", "linux_imports.h")  # (linux_libc.h: by -include)


def test_includes_are_written_from_the_player_root_and_exist():
    missing = [
        f"{name}: {header}"
        for name, headers in includes().items()
        for header in headers
        if not (PLAYER_DIR / header).is_file()
    ]
    bare = [
        f"{path.relative_to(PLAYER_DIR)}: {inc}"
        for path in player_files(PLAYER_DIR, "*.[ch]")
        for inc in _INCLUDE.findall(path.read_text())
        if "/" not in inc and inc not in GENERATED
    ]
    assert missing == [] and bare == []


def test_the_include_checker_sees_an_upward_include():
    assert upward_includes({"gl/textures.c": {"app/play.h", "core/loading.h"}}) == [
        "gl/textures.c -> app/play.h"
    ]
    assert upward_includes({"render/post.c": {"platform/platform.h"}}) == [
        "render/post.c -> platform/platform.h"
    ]
    assert upward_includes({"data/timeline.h": {"timeline/state.h"}}) == []
    assert upward_includes({"data/audio.h": {"timeline/state.h"}}) == [
        "data/audio.h -> timeline/state.h"
    ]


def test_no_player_file_includes_a_higher_layer():
    assert upward_includes(includes()) == []


def declared(header: Path) -> set[str]:
    return set(_PROTOTYPE.findall(_COMMENT.sub(" ", header.read_text())))


def test_each_header_s_functions_are_defined_beside_it():
    defined = definitions(PLAYER_DIR)
    wrong = []
    for header in player_files(PLAYER_DIR, "*.h"):
        name = header.relative_to(PLAYER_DIR).as_posix()
        if name in IMPLEMENTED_ELSEWHERE or name.startswith("data/"):
            continue
        source = name[:-2] + ".c"
        for function in sorted(declared(header)):
            if source not in defined.get(function, "").split("|"):
                wrong.append(f"{name}: {function} defined in {defined.get(function) or 'nothing'}")
    assert wrong == []


def test_the_header_check_reads_prototypes():
    header = PLAYER_DIR / "core" / "loading.h"
    assert {"loading_begin", "loading_step", "loading_active"} <= declared(header)
