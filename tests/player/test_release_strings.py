"""Generated strings through every string field of a project into a real release build.

Each example writes a copy of the bundled intro with many extra scenes whose name, planet id and
planet texture are generated text (trigraphs, quotes, backslashes, control characters, any
Unicode), and generated text inside `#if 0` blocks and comments of a bake pass and an object
shader. What `sandbox check` refuses must be refused at the file and line of the string, for a
reason a person can read (a control character, an id that is no name, a texture that is not
baked); everything it accepts must build with gcc (`-Werror`), and the player must hold exactly
the sandbox's bytes: `intro --state T` prints each scene's name, each object's id and texture,
(of the checked build: the shipped file has no test faces), and the shipped intro draws with the
shaders that carry the text (tests/player/capture.c). A few builds, many strings each.
"""

from __future__ import annotations

import os
import re
import subprocess
import unicodedata
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from sandbox.audio.midi import load_midi
from sandbox.core.project import new_project
from sandbox.files.scenes import MAX_SCENE_NAME, load_scenes, unknown_textures, validate_scenes
from sandbox.release.build import build_release
from sandbox.release.devbuild import build_unpacked
from tests.player.conftest import SANITIZER_ENV

pytestmark = [pytest.mark.gl, pytest.mark.slow]

EXTRA_SCENES = 40
SCENE_SPAN = 0.5
TEXTURES = ("clouds", "earth", "mars", "milkyway", "sky", "stars", "sun")
FAST = [f"{name}.resolution=128" for name in ("earth", "mars", "clouds", "sky", "sun")]
NASTY = ["??!", "??(", "??/", "??=", "??'", "???", "\\", '"', "'", "\r", "\n", "\t", "\x1b", "\0"]
NASTY += ["\x7f", "\x85", "\\x41", "\\0", "%s%n", "é", "\u2028", "\u202e", "\U0001f680", " "]
ANY_TEXT = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=24)
HOSTILE = ANY_TEXT | st.lists(st.sampled_from(NASTY), min_size=1, max_size=8).map("".join)
PRINTABLE = [n for n in NASTY if n.isprintable()]
# Mostly strings check accepts, so that many reach the build; hostile ones beside them.
LINE = st.text(st.characters(blacklist_categories=("Cs", "Cc")), min_size=1, max_size=40)
NAMES = st.one_of(
    LINE, st.lists(st.sampled_from(PRINTABLE) | LINE, min_size=1, max_size=8).map("".join), HOSTILE
)
IDS = st.one_of(st.from_regex(r"[A-Za-z][A-Za-z0-9_\-]{0,20}", fullmatch=True), HOSTILE)
TEXTURE_NAMES = st.one_of(st.sampled_from(TEXTURES), st.sampled_from(TEXTURES), HOSTILE)
# One line of text for a shader's `#if 0` block and comment: no control characters (a line
# break there is a new line of GLSL) and no comment markers (GLSL comments do not nest).
SHADER_TEXT = (
    st.lists(
        st.text(st.characters(blacklist_categories=("Cs", "Cc")), min_size=1, max_size=30)
        | st.sampled_from(PRINTABLE),
        min_size=1,
        max_size=12,
    )
    .map(" ".join)
    .filter(lambda t: "/*" not in t and "*/" not in t)
)
SCENES = st.lists(st.tuples(NAMES, IDS, TEXTURE_NAMES), min_size=EXTRA_SCENES,
                  max_size=EXTRA_SCENES)  # fmt: skip
BUILDS = settings(
    max_examples=4,  # the first is the simplest of all (one character each): 3 more
    deadline=None,
    phases=[Phase.explicit, Phase.generate],  # a build is ~15 s: no shrinking, the example prints
    derandomize=True,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.function_scoped_fixture,
        HealthCheck.data_too_large,
    ],
)


def scene_toml(name: str, object_id: str, texture: str, start: float) -> str:
    scene = {"name": name, "start": start, "end": start + SCENE_SPAN}
    planet = {"id": object_id, "type": "planet", "texture": texture, "radius": 3.0}
    return f"[scene]\n{tomli_w.dumps(scene)}\n[[objects]]\n{tomli_w.dumps(planet)}"


def write_scenes(folder: Path, rows: list[tuple[str, str, str]], start: float) -> list[Path]:
    paths = []
    for i, (name, object_id, texture) in enumerate(rows):
        path = folder / f"90_extra_{i:02}.toml"
        path.write_text(scene_toml(name, object_id, texture, start + i * SCENE_SPAN), "utf-8")
        paths.append(path)
    return paths


def line_of(path: Path, key: str) -> int:
    lines = path.read_text("utf-8").split("\n")
    return next(i for i, line in enumerate(lines, 1) if line.startswith(f"{key} ="))


def legit_refusal(message: str, name: str, object_id: str) -> bool:
    """Is this a reason check may refuse the scene for?"""
    if message.startswith("name:"):
        return len(name) > MAX_SCENE_NAME or any(unicodedata.category(c) == "Cc" for c in name)
    if message.startswith("id:"):
        return re.fullmatch(r"[A-Za-z][A-Za-z0-9_\-]*", object_id) is None
    return False


def put_in_shader(path: Path, text: str) -> None:
    lines = path.read_text().split("\n")
    lines[1:1] = ["#if 0", f"x {text}", "#endif", f"// {text}"]  # after #version
    path.write_text("\n".join(lines))


def state_bytes(player: Path, t: float) -> bytes:
    env = {**os.environ, **SANITIZER_ENV}
    result = subprocess.run(
        [str(player), "--state", repr(t)], capture_output=True, timeout=60, env=env
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


@given(rows=SCENES, shader_text=SHADER_TEXT)
@BUILDS
def test_generated_strings_are_refused_in_place_or_reach_the_player_exactly(
    tmp_path_factory, shipped, rows, shader_text
):
    root = new_project(tmp_path_factory.mktemp("strings") / "intro").root
    scenes = root / "scenes"
    bar_beat = load_midi(root / "music" / "theme.mid").tempo_map.bar_beat_to_seconds
    bundled_end = load_scenes(scenes, bar_beat).end
    paths = write_scenes(scenes, rows, bundled_end)

    # What check refuses, it refuses at the string's own line, for a reason; it refuses
    # every name and id that has such a reason. A refused string is then replaced by a plain
    # one, so that every other string of the example still goes into the build.
    rows = [list(row) for row in rows]
    refused: set[tuple[int, str]] = set()
    for problem in validate_scenes(scenes, bar_beat):
        index = paths.index(Path(problem.path))
        name, object_id, _ = rows[index]
        key = problem.message.split(":")[0]
        assert key in ("name", "id"), problem
        assert problem.line == line_of(paths[index], key), problem
        assert legit_refusal(problem.message, name, object_id), problem
        refused.add((index, key))
    for index, (name, object_id, _) in enumerate(rows):
        assert legit_refusal("name:", name, object_id) == ((index, "name") in refused), name
        assert legit_refusal("id:", name, object_id) == ((index, "id") in refused), object_id
        if (index, "name") in refused:
            rows[index][0] = f"refused {index}"
        if (index, "id") in refused:
            rows[index][1] = f"refused_{index}"
    paths = write_scenes(scenes, rows, bundled_end)
    unknown = unknown_textures(load_scenes(scenes, bar_beat), TEXTURES)
    assert [(p.path, p.line) for p in unknown] == [
        (str(path), line_of(path, "texture"))
        for path, (_, _, texture) in zip(paths, rows, strict=True)
        if texture not in TEXTURES
    ]
    for row in rows:
        row[2] = row[2] if row[2] in TEXTURES else "mars"
    write_scenes(scenes, rows, bundled_end)

    put_in_shader(root / "shaders" / "textures" / "stars.glsl", shader_text)
    put_in_shader(root / "shaders" / "objects" / "ship.frag", shader_text)
    out = root.parent / "dist"
    print(f"{len(refused)} names and ids refused, {len(unknown)} textures; {shader_text!r}")
    build_release(out, root, sets=FAST, progress=lambda line: None)
    player = build_unpacked(root.parent / "checked" / "intro", str(root), sets=FAST, checked=True)

    for i, (name, object_id, texture) in enumerate(rows):
        t = bundled_end + (i + 0.5) * SCENE_SPAN
        state = state_bytes(player, t)
        expected_scene = f"scene {4 + i} {name} ".encode()
        assert expected_scene in state, (name, state[:200])
        assert f"object.{object_id} planet\n".encode() in state, object_id
        assert f"{object_id}.texture {texture}\n".encode() in state, texture
    frame = shipped.frames(out / "intro.elf", [12.0], root.parent / "frames", (64, 36))[12.0]
    assert frame.std() > 1.0
