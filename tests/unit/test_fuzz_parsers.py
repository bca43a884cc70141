"""Fuzzing every parser a person's files reach, with generated and mutated input.

Each one may accept its input or raise the project's own error (a SandboxError subclass) whose
`str()` starts with the file's path and whose `.line` is 0 or a line of that file; anything else
escaping — a TypeError, an OverflowError, a RecursionError — fails, and so does a hang (the
deadline). Mutations start from the project's real shaders, scenes, presets and theme.mid.
"""

from __future__ import annotations

import copy
import shutil
import struct
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sandbox.audio.midi import load_midi, parse_midi
from sandbox.core.errors import (
    MidiError,
    ParamError,
    PresetError,
    Problem,
    SandboxError,
    SceneError,
    ShaderSourceError,
)
from sandbox.core.params import ParamSpec, Registry
from sandbox.core.tomlfile import KeyLines, read_toml
from sandbox.files.presets import load_preset, preset_text, preset_values, save_preset
from sandbox.files.scenes import (
    OBJECT_FIELDS,
    load_scene,
    load_scenes,
    parse_scene,
    validate_scenes,
)
from sandbox.gl.annotations import GLSL_TYPES, parse_annotations
from sandbox.gl.source import expand
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.easing import EASINGS

REPO = Path(__file__).resolve().parents[2]
SHADER_FILES = sorted(p for p in (REPO / "shaders").rglob("*") if p.is_file())
SCENE_FILES = sorted((REPO / "scenes").glob("*.toml"))
PRESET_FILES = sorted((REPO / "presets").glob("*.toml"))
THEME = REPO / "music/theme.mid"
BAR_BEAT = load_midi(THEME).tempo_map.bar_beat_to_seconds if THEME.exists() else None

FUZZ = settings(
    max_examples=120,
    deadline=2000,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# Fragments that mean something to one of the parsers (or to a decoder) and so make good edits.
TOKENS = [
    b"#include ",
    b'"',
    b"'",
    b"/*",
    b"*/",
    b"//",
    b"#version 330\n",
    b'#include "lib/noise.glsl"\n',
    b'#include "../../../etc/passwd"\n',
    b"\n",
    b"\r",
    b"\r\n",
    b"\x00",
    b"\xff",
    b"\xef\xbb\xbf",
    b"\xe2\x80\xa8",  # U+2028: splitlines() breaks there, editors and tomllib do not
    b"\x0c",
    b"[",
    b"]",
    b"[[",
    b"]]",
    b"{",
    b"}",
    b"=",
    b",",
    b".",
    b"..",
    b'"""',
    b"'''",
    b"#",
    b"1e999",
    b"-1e308",
    b"nan",
    b"inf",
    b"9" * 40,
    b"0",
    b"-1",
    b"1979-05-27T07:32:00Z",
    b"true",
    b"@param ",
    b"uniform ",
    b"color",
    b"bake",
    b"step=0",
    b"0:1",
    b"99999999:1",
    b"type = [1]\n",
    b"easing = {a = 1}\n",
    b"a.b.c.d.e.f.g.h = 1\n",
]


@st.composite
def mutated(draw: st.DrawFn, original: bytes) -> bytes:
    """`original` after a few byte, token and line edits."""
    data = bytearray(original)
    for _ in range(draw(st.integers(1, 5))):
        op = draw(st.sampled_from(["byte", "insert", "delete", "token", "line", "truncate"]))
        pos = draw(st.integers(0, len(data)))
        if op == "byte" and data:
            data[min(pos, len(data) - 1)] = draw(st.integers(0, 255))
        elif op == "insert":
            data[pos:pos] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete":
            del data[pos : pos + draw(st.integers(1, 16))]
        elif op == "token":
            width = draw(st.integers(0, 4))
            data[pos : pos + width] = draw(st.sampled_from(TOKENS))
        elif op == "line":
            lines = bytes(data).split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            kind = draw(st.sampled_from(["drop", "duplicate", "swap", "move"]))
            if kind == "drop":
                del lines[i]
            elif kind == "duplicate":
                lines.insert(j, lines[i])
            elif kind == "swap":
                lines[i], lines[j] = lines[j], lines[i]
            else:
                lines.insert(j, lines.pop(i))
            data = bytearray(b"\n".join(lines))
        elif op == "truncate":
            del data[pos:]
    return bytes(data)


def line_count(path: Path) -> int:
    """Lines of a file as the parsers count them (CRLF and lone CR are one line break)."""
    try:
        data = path.read_bytes()
    except OSError:
        return 0
    return data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").count(b"\n") + 1


def check_located(error: SandboxError | Problem, allowed: Callable[[Path], bool]) -> None:
    """An error or problem names an allowed file, starts its message with it, has a sane line."""
    assert error.path, f"no file named: {error}"
    assert str(error).startswith(error.path), str(error)
    assert allowed(Path(error.path)), f"unexpected file in {error}"
    assert 0 <= error.line <= line_count(Path(error.path)), str(error)


# -- the include expander -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def project(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the project's shaders/ (every example edits one file and restores it)."""
    root = tmp_path_factory.mktemp("fuzz_project")
    shutil.copytree(REPO / "shaders", root / "shaders")
    return root


def roots_of(project: Path) -> list[Path]:
    return sorted(
        p
        for p in (project / "shaders").rglob("*")
        if p.is_file() and p.read_bytes().lstrip().startswith(b"#version")
    )


def expand_all(project: Path, roots: list[Path]) -> None:
    root_dir = project.resolve()
    for root in roots:
        try:
            expand(root, project, defines={"FUZZ": "1"})
        except ShaderSourceError as exc:
            check_located(exc, lambda p: p.resolve().is_relative_to(root_dir))


@pytest.mark.skipif(not SHADER_FILES, reason="the project has no shaders")
@FUZZ
@given(data=st.data())
def test_include_expander_on_mutated_shaders(project: Path, data: st.DataObject) -> None:
    relative = data.draw(st.sampled_from([p.relative_to(REPO) for p in SHADER_FILES]))
    original = (REPO / relative).read_bytes()
    target = project / relative
    target.write_bytes(data.draw(mutated(original)))
    try:
        expand_all(project, roots_of(project))
    finally:
        target.write_bytes(original)


SHADER_LINES = st.sampled_from(
    [
        "#version 330 core",
        "float x;",
        '#include "a.glsl"',
        '#include "b.glsl"',
        '#include "lib/c.glsl"',
        '#include "../a.glsl"',
        '#include "../../outside.glsl"',
        '#include "/etc/hostname"',
        '#include "sub"',
        '#include "missing.glsl"',
        "#include a.glsl",
        '#include "a.glsl" "b.glsl"',
        "/* open",
        "close */",
        '/* #include "a.glsl" */',
        '// #include "b.glsl"',
        "#version 450",
        "",
    ]
) | st.text(max_size=20)


@FUZZ
@given(files=st.lists(st.lists(SHADER_LINES, max_size=8), min_size=4, max_size=4))
def test_include_expander_on_generated_projects(
    tmp_path_factory: pytest.TempPathFactory, files: list[list[str]]
) -> None:
    project = tmp_path_factory.mktemp("gen")
    (project / "shaders/lib").mkdir(parents=True)
    (project / "shaders/sub").mkdir()
    names = ["root.frag", "a.glsl", "b.glsl", "lib/c.glsl"]
    for name, lines in zip(names, files, strict=True):
        (project / "shaders" / name).write_text("\n".join(lines), encoding="utf-8")
    expand_all(project, [project / "shaders/root.frag"])


# -- scenes ---------------------------------------------------------------------------------------


def check_scene_file(path: Path) -> None:
    """parse_scene, load_scene agree; everything is located in `path`."""
    scene, problems = parse_scene(path, BAR_BEAT)
    assert (scene is None) == bool(problems)
    for problem in problems:
        check_located(problem, lambda p: p == path)
    try:
        load_scene(path, BAR_BEAT)
    except SceneError as exc:
        assert problems, "load_scene raised where parse_scene found nothing"
        check_located(exc, lambda p: p == path)
    else:
        assert not problems


@pytest.mark.skipif(not SCENE_FILES, reason="the project has no scenes")
@FUZZ
@given(data=st.data())
def test_scene_loader_on_mutated_scenes(
    tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    folder = tmp_path_factory.mktemp("scenes")
    for real in SCENE_FILES:
        shutil.copy(real, folder / real.name)
    victim = folder / data.draw(st.sampled_from([p.name for p in SCENE_FILES]))
    victim.write_bytes(data.draw(mutated(victim.read_bytes())))
    check_scene_file(victim)
    problems = validate_scenes(folder, BAR_BEAT)
    for problem in problems:
        check_located(problem, lambda p: p.parent == folder)
    try:
        load_scenes(folder, BAR_BEAT)
    except SceneError as exc:
        assert problems
        check_located(exc, lambda p: p.parent == folder)
    else:
        assert not problems


KEYS = st.sampled_from(
    sorted(
        {"id", "type", "start", "end", "target", "action", "params", "easing", "name", "x"}
        | {key for fields in OBJECT_FIELDS.values() for key in fields}
    )
)
SCALARS = st.one_of(
    st.integers(-(2**70), 2**70),
    st.sampled_from([0, 1, -1, 2**31, 2**63 - 1, 10**300, -(10**400)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e-200, 1e200, -0.0, 5e-324]),
    st.booleans(),
    st.text(max_size=10),
    st.sampled_from(
        [
            *("0:1", "1:1", "5:2.5", "99999999:1", "1:0", ":", "mars", "sun", "camera", "fleet"),
            *sorted(OBJECT_FIELDS),
            *sorted(ACTIONS),
            *EASINGS,
        ]
    ),
    st.datetimes(),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(KEYS, inner, max_size=3),
    max_leaves=8,
)
TABLES = st.dictionaries(KEYS, VALUES, max_size=6)


@st.composite
def edited(draw: st.DrawFn, document: dict[str, Any]) -> dict[str, Any]:
    """A copy of a parsed TOML document with a few values replaced, removed or added, each
    somewhere down a random walk from the top: structured, but wrong in one place."""
    doc = copy.deepcopy(document)
    for _ in range(draw(st.integers(1, 4))):
        node: Any = doc
        while True:
            children = list(node.items() if isinstance(node, dict) else enumerate(node))
            if not children:
                break
            key, child = draw(st.sampled_from(children))
            if isinstance(child, (dict, list)) and draw(st.integers(0, 3)):
                node = child
                continue
            action = draw(st.sampled_from(["set", "delete", "add"]))
            if action == "set":  # mostly a wrong scalar: a deep value is wrong too early
                node[key] = draw(st.one_of(SCALARS, SCALARS, SCALARS, VALUES))
            elif action == "delete":
                del node[key]
            elif isinstance(node, dict):
                node[draw(KEYS)] = draw(VALUES)
            else:
                node.append(draw(VALUES | TABLES))
            break
    return doc


@pytest.mark.skipif(not SCENE_FILES, reason="the project has no scenes")
@FUZZ
@given(data=st.data())
def test_scene_loader_on_edited_real_scenes(
    tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    real = data.draw(st.sampled_from(SCENE_FILES))
    document = data.draw(edited(tomllib.loads(real.read_text(encoding="utf-8"))))
    path = tmp_path_factory.mktemp("scene") / real.name
    path.write_text(tomli_w.dumps(document), encoding="utf-8")
    check_scene_file(path)


@FUZZ
@given(
    header=st.one_of(TABLES, VALUES),
    objects=st.one_of(st.lists(TABLES, max_size=4), VALUES),
    events=st.one_of(st.lists(TABLES, max_size=4), VALUES),
    extra=st.dictionaries(st.sampled_from(["scene", "objects", "events", "other"]), VALUES),
)
def test_scene_loader_on_structured_but_wrong_toml(
    tmp_path_factory: pytest.TempPathFactory,
    header: object,
    objects: object,
    events: object,
    extra: dict[str, object],
) -> None:
    path = tmp_path_factory.mktemp("scene") / "01_fuzz.toml"
    document = {"scene": header, "objects": objects, "events": events, **extra}
    path.write_text(tomli_w.dumps(document), encoding="utf-8")
    check_scene_file(path)


# -- presets --------------------------------------------------------------------------------------


def project_registry() -> Registry:
    """Every parameter the project's shaders declare (as bake.py and the renderer read them)."""
    registry = Registry()
    for path in SHADER_FILES:
        kind = "bake" if path.parent.name == "textures" else "uniform"
        text = path.read_text(encoding="utf-8")
        registry.declare_all(parse_annotations(text, path, path.stem, kind))
    return registry


REGISTRY = project_registry()


def preset_sources() -> list[bytes]:
    defaults = preset_text(dict(REGISTRY.values)).encode()
    return [defaults, *(p.read_bytes() for p in PRESET_FILES)]


def same_values(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Equal ids and values, in any order (by repr, so that nan equals nan)."""
    return sorted(map(repr, a.items())) == sorted(map(repr, b.items()))


def check_preset(path: Path, tmp: Path) -> None:
    """Loads or raises PresetError in `path`; what loads survives a save and a reload."""
    try:
        preset = load_preset(path, REGISTRY)
    except PresetError as exc:
        check_located(exc, lambda p: p == path)
        return
    for warning in preset.warnings:
        check_located(warning, lambda p: p == path)
    registry = Registry()
    registry.declare_all(REGISTRY)
    registry.values.update(preset.values)
    again_path = tmp / "again.toml"
    save_preset(again_path, registry, preset.unknown)
    again = load_preset(again_path, REGISTRY)
    assert again.values == {**REGISTRY.values, **preset.values}
    kept = preset_values(registry.values, preset.unknown)
    expected = {k: v for k, v in kept.items() if k in preset.unknown}
    assert same_values(again.unknown, expected)


@pytest.mark.skipif(not REGISTRY.specs, reason="the project's shaders declare no parameters")
@FUZZ
@given(data=st.data())
def test_preset_loader_on_mutated_presets(
    tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    tmp = tmp_path_factory.mktemp("preset")
    path = tmp / "p.toml"
    path.write_bytes(data.draw(mutated(data.draw(st.sampled_from(preset_sources())))))
    check_preset(path, tmp)


PRESET_KEYS = st.sampled_from(sorted({s.group for s in REGISTRY} | {"x", "schema"}))
NAMES = st.sampled_from(sorted({s.name for s in REGISTRY} | {"x", "schema"}))


@pytest.mark.skipif(not REGISTRY.specs, reason="the project's shaders declare no parameters")
@FUZZ
@given(data=st.data())
def test_preset_loader_on_edited_presets(
    tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    source = data.draw(st.sampled_from(preset_sources())).decode("utf-8")
    document = data.draw(edited(tomllib.loads(source)))
    tmp = tmp_path_factory.mktemp("preset")
    path = tmp / "p.toml"
    path.write_text(tomli_w.dumps(document), encoding="utf-8")
    check_preset(path, tmp)


@FUZZ
@given(
    schema=st.one_of(st.just(1), SCALARS),
    tables=st.dictionaries(
        PRESET_KEYS, st.dictionaries(NAMES, VALUES, max_size=4) | VALUES, max_size=5
    ),
)
def test_preset_loader_on_structured_but_wrong_toml(
    tmp_path_factory: pytest.TempPathFactory, schema: object, tables: dict[str, object]
) -> None:
    tmp = tmp_path_factory.mktemp("preset")
    path = tmp / "p.toml"
    path.write_text(tomli_w.dumps({"schema": schema, **tables}), encoding="utf-8")
    check_preset(path, tmp)


# -- parameter annotations ------------------------------------------------------------------------


def check_annotations(text: str, path: Path) -> None:
    lines = text.replace("\r\n", "\n").replace("\r", "\n").count("\n") + 1
    try:
        specs = parse_annotations(text, path, "fuzz", "bake")
    except ParamError as exc:
        assert exc.path == str(path) and str(exc).startswith(str(path))
        assert 1 <= exc.line <= lines
    else:
        assert len({s.id for s in specs}) == len(specs)


ANNOTATED = [p for p in SHADER_FILES if b"@param" in p.read_bytes()]


@pytest.mark.skipif(not ANNOTATED, reason="the project has no annotated shaders")
@FUZZ
@given(data=st.data())
def test_annotation_parser_on_mutated_shaders(data: st.DataObject) -> None:
    path = data.draw(st.sampled_from(ANNOTATED))
    text = data.draw(mutated(path.read_bytes())).decode("utf-8", errors="replace")
    check_annotations(text, path)


ANNOTATION_PARTS = st.sampled_from(
    ["0..1", "-1..1", "1..0", "1e999..2", "0..1e400", "= 0.5", "= 1e400", "= (1, 2, 3)", "= (1,",
     "= ()", "= true", "color", "bake", "uniform", "step=0.01", "step=1e999", '"Label"', '"',
     "earth.fraction", "Earth.Fraction", "a.b.c", "..", "=", "@param"]
)  # fmt: skip


@FUZZ
@given(
    glsl_type=st.sampled_from([*GLSL_TYPES, "mat4", "sampler2D", "float[2]"]),
    name=st.sampled_from(["u_x", "x", "u_", "U_Big", "u_x2"])
    | st.from_regex(r"\w{1,6}", fullmatch=True),
    parts=st.lists(ANNOTATION_PARTS | st.text(max_size=6), max_size=6),
    before=st.lists(st.text(max_size=12), max_size=3),
)
def test_annotation_parser_on_generated_lines(
    glsl_type: str, name: str, parts: list[str], before: list[str]
) -> None:
    line = f"uniform {glsl_type} {name}; // @param {' '.join(parts)}"
    check_annotations("\n".join([*before, line, line]), Path("shaders/textures/fuzz.glsl"))


# -- the TOML helper ------------------------------------------------------------------------------


@FUZZ
@given(
    text=st.text(max_size=200)
    | st.lists(st.sampled_from(TOKENS), max_size=30).map(
        lambda parts: b"".join(parts).decode("utf-8", errors="replace")
    ),
    keys=st.lists(st.text(max_size=4) | st.integers(0, 3), max_size=4),
)
def test_key_lines_never_raise_and_stay_in_the_text(text: str, keys: list[str | int]) -> None:
    line = KeyLines(text).line(*keys)
    assert 0 <= line <= text.count("\n") + 1


@FUZZ
@given(data=st.binary(max_size=300) | st.sampled_from(TOKENS).map(lambda t: t * 200))
def test_read_toml_raises_only_sandbox_errors(
    tmp_path_factory: pytest.TempPathFactory, data: bytes
) -> None:
    path = tmp_path_factory.mktemp("toml") / "f.toml"
    path.write_bytes(data)
    try:
        read_toml(path, PresetError)
    except PresetError as exc:
        check_located(exc, lambda p: p == path)


# -- MIDI -----------------------------------------------------------------------------------------


def check_midi(data: bytes) -> None:
    try:
        song = parse_midi(data, "fuzz.mid")
    except MidiError as exc:
        assert exc.path == "fuzz.mid" and str(exc).startswith("fuzz.mid")
    else:
        assert np.isfinite(song.duration)
        assert np.isfinite(song.notes["start_s"]).all() and np.isfinite(song.notes["end_s"]).all()


@pytest.mark.skipif(not THEME.exists(), reason="the project has no music/theme.mid")
@FUZZ
@given(data=st.data())
def test_midi_loader_on_mutated_theme(data: st.DataObject) -> None:
    # test_midi.py overwrites single bytes; here bytes are also inserted, deleted and cut.
    check_midi(data.draw(mutated(THEME.read_bytes())))


def chunk(kind: bytes, body: bytes) -> bytes:
    return kind + struct.pack(">I", len(body)) + body


def varlen(value: int) -> bytes:
    out = [value & 0x7F]
    value >>= 7
    while value:
        out.append(0x80 | (value & 0x7F))
        value >>= 7
    return bytes(reversed(out))


EVENTS = st.one_of(
    st.tuples(st.integers(0x80, 0xEF), st.binary(min_size=0, max_size=3)).map(
        lambda e: bytes([e[0]]) + e[1]
    ),
    st.tuples(st.integers(0, 127), st.binary(max_size=8)).map(  # meta: set_tempo, time sig, ...
        lambda e: bytes([0xFF, e[0]]) + varlen(len(e[1])) + e[1]
    ),
    st.sampled_from(
        [b"\xff\x51\x03\x00\x00\x00", b"\xff\x58\x04\x00\xff\x00\x00", b"\xff\x2f\x00"]
    ),
    st.binary(min_size=1, max_size=4),  # running status or junk
)


@FUZZ
@given(
    header=st.tuples(st.integers(0, 3), st.integers(0, 4), st.integers(0, 0xFFFF)),
    tracks=st.lists(
        st.lists(st.tuples(st.integers(0, 2**28 - 1), EVENTS), max_size=12), max_size=3
    ),
    lie=st.integers(-8, 8),
)
def test_midi_loader_on_generated_files(
    header: tuple[int, int, int], tracks: list[list[tuple[int, bytes]]], lie: int
) -> None:
    body = b"".join(
        chunk(b"MTrk", b"".join(varlen(delta) + event for delta, event in track))
        for track in tracks
    )
    data = chunk(b"MThd", struct.pack(">HHH", *header)) + body
    if lie and len(data) > 22:  # a chunk length that does not match its body
        data = data[:18] + struct.pack(">I", max(0, len(data) - 22 + lie)) + data[22:]
    check_midi(data)


# -- inputs that once escaped as bare exceptions (each fixed; kept so they stay fixed) ----------

SCENE_HEAD = '[scene]\nname = "s"\nstart = 0\nend = 10\n'
MARS = '[[objects]]\ntype = "planet"\nid = "mars"\n'
FADE = '[[events]]\ntarget = "mars"\naction = "fade"\nparams = [1]\n'
DEEP = ".".join(["a"] * 3000)


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        (SCENE_HEAD + '[[objects]]\ntype = [1]\nid = "x"\n', 6, "unknown object type"),  # TypeError
        (SCENE_HEAD + MARS + FADE + "start = 0\neasing = [1]\n", 13, "unknown easing"),
        (SCENE_HEAD + MARS + FADE + 'start = "0:1"\n', 12, "cannot place"),  # bare SandboxError
        ('[scene]\nname = "s"\nstart = 0\nend = ' + "9" * 400 + "\n", 4, "finite"),  # Overflow
        (SCENE_HEAD + "x = " + "9" * 5000 + "\n", 0, "TOML value"),  # ValueError from tomllib
        (SCENE_HEAD.replace('name = "s"', f"name.{DEEP} = 1"), 0, "expected a non-empty"),
        (
            SCENE_HEAD + '[[objects]]\ntype = "fleet"\nid = "f"\ncount = 1\nseeds = [4294967296]\n',
            9,
            "outside",
        ),
        ("# \u2028\n" + SCENE_HEAD.replace("end = 10", "end = -1"), 5, "not after"),  # line drift
    ],
    ids=["type-list", "easing-list", "bar-0", "huge-int", "5000-digits", "deep", "seed", "u2028"],
)
def test_scene_regressions(tmp_path: Path, text: str, line: int, fragment: str) -> None:
    path = tmp_path / "01_s.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneError, match=fragment) as info:
        load_scene(path, BAR_BEAT)
    check_located(info.value, lambda p: p == path)
    if line:
        assert info.value.line == line


def test_sun_direction_that_underflows_still_places_the_sun(tmp_path: Path) -> None:
    path = tmp_path / "01_s.toml"
    path.write_text(SCENE_HEAD + '[[objects]]\ntype = "sun"\ndirection = [1e-200, 0, 0]\n')
    (sun,) = load_scene(path).objects  # was a ZeroDivisionError
    assert sun.initial["position"] == pytest.approx((100.0, 0.0, 0.0))


@pytest.mark.skipif(not REGISTRY.specs, reason="the project's shaders declare no parameters")
@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        ("{group}.{name} = " + "9" * 400, "too large"),  # OverflowError in float()
        (f"{DEEP} = 1", "nested deeper"),  # RecursionError in flatten()
    ],
    ids=["huge-int", "deep"],
)
def test_preset_regressions(tmp_path: Path, body: str, fragment: str) -> None:
    spec = next(s for s in REGISTRY if s.type == "float")
    path = tmp_path / "p.toml"
    path.write_text("schema = 1\n" + body.format(group=spec.group, name=spec.name) + "\n")
    with pytest.raises(PresetError, match=fragment) as info:
        load_preset(path, REGISTRY)
    check_located(info.value, lambda p: p == path)


@pytest.mark.skipif(not REGISTRY.specs, reason="the project's shaders declare no parameters")
def test_unknown_id_in_the_way_of_a_table_does_not_break_saving(tmp_path: Path) -> None:
    group = next(iter(REGISTRY)).group
    path = tmp_path / "p.toml"
    path.write_text(f"schema = 1\n{group} = 1\nother.kept = 2\n")
    preset = load_preset(path, REGISTRY)
    assert preset.unknown == {group: 1, "other.kept": 2}
    save_preset(path, REGISTRY, preset.unknown)  # was a TypeError: the group is now a table
    again = load_preset(path, REGISTRY)
    assert again.values == REGISTRY.values
    assert again.unknown == {"other.kept": 2}


@pytest.mark.parametrize(
    "body",
    ['[x]\n"café" = 1', r'x.y = "\u007f\\\""', 'x.y = "\u0085😀"', '"x²".y = 1',
     'x.y = [{"a.b" = 1, "é" = 1979-05-27T07:32:00Z}]', "x.y = nan\nx.z = -inf"],
    ids=["unicode-key", "del", "emoji", "superscript", "inline-table-key", "nan"],
)  # fmt: skip
def test_unknown_values_survive_a_save(tmp_path: Path, body: str) -> None:
    path = tmp_path / "p.toml"
    path.write_text(f"schema = 1\n{body}\n", encoding="utf-8")
    preset = load_preset(path, Registry())
    save_preset(path, Registry(), preset.unknown)  # was written unreadable (bare é, raw DEL)
    assert same_values(load_preset(path, Registry()).unknown, preset.unknown)


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        ("uniform int u_x; // @param 1e999..1e999\n", 1, "not finite"),  # OverflowError
        ("// a\x0cb \u2028 c\nuniform float u_x; // @param what?\n", 2, "cannot read"),
    ],
    ids=["infinite-range", "form-feed"],
)
def test_annotation_regressions(text: str, line: int, fragment: str) -> None:
    with pytest.raises(ParamError, match=fragment) as info:
        parse_annotations(text, "f.glsl", "ns")
    assert (info.value.path, info.value.line) == ("f.glsl", line)


def test_int_parameters_stay_within_32_bits() -> None:
    spec = ParamSpec("a.count", "int", 0)
    assert spec.coerce(2**31 - 1) == 2**31 - 1
    for value in (2**31, -(2**31) - 1, 10**400):
        with pytest.raises(ParamError, match="32-bit"):
            spec.coerce(value)
