"""Budget: parts measured from the real payload, LZMA sizes, headroom and the over-budget flag."""

import lzma
import os

from sandbox.export import ExportEvent, build_export, pack_events, pack_params
from sandbox.export.budget import (
    LIMIT,
    PLAYER_ALLOWANCE,
    compressed_size,
    compute_budget,
    format_budget,
)
from sandbox.export.minify import minify
from sandbox.params import ParamSpec, Registry
from sandbox.project import Project, bundled_project_dir

LIB = "// noise\nfloat hash(float x) { return fract(sin(x) * 43758.5453); }\n" * 20
FRAG = (
    '#version 330\n#include "lib/noise.glsl"\nout vec4 c;\nvoid main() { c = vec4(hash(1.0)); }\n'
)
EVENTS = [
    ExportEvent(float(i), float(i) + 2.0, "camera", "move", (1.0, 2.0, 3.0)) for i in range(40)
]


def project(tmp_path) -> Project:
    for folder in ("lib", "objects", "textures"):
        (tmp_path / "shaders" / folder).mkdir(parents=True)
    (tmp_path / "shaders" / "lib" / "noise.glsl").write_text(LIB)
    (tmp_path / "shaders" / "objects" / "planet.frag").write_text(FRAG)
    (tmp_path / "shaders" / "textures" / "earth.glsl").write_text(FRAG.replace("c =", "c = 0.5 *"))
    (tmp_path / "music").mkdir()
    (tmp_path / "music" / "theme.mid").write_bytes(b"MThd" + os.urandom(300))
    return Project(tmp_path)


def registry() -> Registry:
    reg = Registry()
    reg.declare_all(
        [
            ParamSpec("earth.fraction", "float", 0.45),
            ParamSpec("earth.sea", "color", (0.1, 0.2, 0.3)),
        ]
    )
    return reg


def test_parts_are_the_real_payload(tmp_path):
    proj = project(tmp_path)
    budget = compute_budget(proj, registry(), EVENTS, [1, 2, 3])
    parts = {p.name: p for p in budget.parts}
    assert parts["shaders/lib"].raw == len(minify(LIB).encode())
    assert parts["shaders/lib"].files == ("shaders/lib/noise.glsl",)
    assert parts["shaders/objects"].raw == len(minify(FRAG).encode())
    data = build_export(registry(), EVENTS, [1, 2, 3])
    assert parts["calendar + seeds"].raw == len(pack_events(data))
    assert parts["parameters"].raw == len(pack_params(data)) == 16
    assert parts["music (MIDI)"].raw == 304
    assert parts["shaders/other"].raw == 0 and parts["shaders/other"].compressed == 0
    # Repetitive text and records pack well; random MIDI bytes do not.
    assert parts["shaders/lib"].compressed < parts["shaders/lib"].raw / 5
    assert parts["calendar + seeds"].compressed < parts["calendar + seeds"].raw / 3
    assert parts["music (MIDI)"].compressed >= 300
    assert budget.total_raw == sum(p.raw for p in budget.parts)
    # One stream shares matches across parts: never worse than a few bytes over the sum.
    assert budget.total_compressed <= sum(p.compressed for p in budget.parts) + 8


def test_headroom_and_flag(tmp_path):
    proj = project(tmp_path)
    budget = compute_budget(proj, registry(), EVENTS)
    assert budget.limit == LIMIT == 65536 and budget.allowance == PLAYER_ALLOWANCE
    assert budget.headroom == LIMIT - PLAYER_ALLOWANCE - budget.total_compressed
    assert not budget.over_budget
    text = format_budget(budget)
    assert "headroom" in text and f"{budget.headroom:,}" in text
    tight = compute_budget(proj, registry(), EVENTS, allowance=LIMIT - 10)
    assert tight.over_budget and tight.headroom < 0 and tight.fraction > 1.0
    assert "OVER BUDGET" in format_budget(tight)


def test_editing_a_shader_changes_the_budget(tmp_path):
    proj = project(tmp_path)
    before = compute_budget(proj, registry(), [])
    noisy = "".join(
        f"float f{i}(float x) {{ return x * {i * 7919 % 1000}.{i}; }}\n" for i in range(200)
    )
    (tmp_path / "shaders" / "lib" / "extra.glsl").write_text(noisy)
    after = compute_budget(proj, registry(), [])
    assert after.total_compressed > before.total_compressed + 500


def test_compressed_size_is_raw_lzma():
    data = b"abc" * 1000
    lzma2 = {"id": lzma.FILTER_LZMA2, "preset": 9 | lzma.PRESET_EXTREME}
    raw = lzma.compress(data, format=lzma.FORMAT_RAW, filters=[lzma2])
    assert compressed_size(data) == len(raw) < 60
    assert compressed_size(b"") == 0


def test_bundled_project_budget():
    budget = compute_budget(Project(bundled_project_dir()), Registry(), [])
    assert sum(p.raw for p in budget.parts if p.name.startswith("shaders/")) > 0
