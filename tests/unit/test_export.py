"""Export: C header compiled by gcc and read back, GLSL defines checked by glslang, JSON."""

import json
import math
import re
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sandbox.errors import SandboxError
from sandbox.export import (
    EVENT_STRUCT,
    ExportEvent,
    build_export,
    c_identifier,
    pack_events,
    pack_params,
)
from sandbox.export.c_header import c_float, c_header
from sandbox.export.glsl_defines import glsl_defines, glsl_float
from sandbox.export.json_export import FILE_NAMES, export_json, write_export
from sandbox.params import ParamSpec, Registry

GCC = shutil.which("gcc") or "gcc"  # CI installs it; missing means a failing test
GLSLANG = shutil.which("glslangValidator") or "glslangValidator"  # Debian glslang-tools


def registry() -> Registry:
    reg = Registry()
    reg.declare_all(
        [
            ParamSpec("earth.fraction", "float", 0.45, 0.0, 1.0, kind="bake", uniform="u_fraction"),
            ParamSpec("earth.octaves", "int", 5, 1, 10, kind="bake"),
            ParamSpec("earth.sea", "color", (0.05, 0.15, 0.4), kind="bake"),
            ParamSpec("earth.caps", "bool", True),
            ParamSpec("mars.offset", "vec2", (-1.5, 2.0)),
            ParamSpec("sun.tint", "vec4", (1.0, 0.9, 0.7, 0.5)),
            ParamSpec("sun.tiny", "float", 1.2345678e-7),
            ParamSpec("sun.huge", "float", -3.0e12),
            ParamSpec("ship.count", "int", -7),
            ParamSpec("camera.flag", "bool", False),
        ]
    )
    reg.set("earth.fraction", 0.3333333)
    return reg


EVENTS = [
    ExportEvent(8.0, 70.0, "music", "start"),
    ExportEvent(0.0, 8.5, "camera", "move", (1.0, -2.0, 3.25), "in_out_sine"),
    ExportEvent(2.0, 6.0, "fleet-1", "formation", (1.0, 2.0, 3.0, 4.0, 5.0), "linear"),
    ExportEvent(2.0, 9.0, "mars", "rotate", (0.0, 90.0), "smoothstep"),
    ExportEvent(3.0, 4.0, "camera", "fov", (7.0, 8.0, 9.0, 10.5)),
]
SEEDS = [1, 42, 2**31 - 1, -(2**31)]


def test_identifiers():
    assert c_identifier("earth.fraction") == "EARTH_FRACTION"
    assert c_identifier("fleet-1") == "FLEET_1"
    assert c_identifier("a..b__c") == "A_B_C"  # GLSL reserves names with "__"
    assert c_identifier("3d") == "N_3D"
    with pytest.raises(SandboxError):
        c_identifier("--")


def test_literals_keep_float32_precision():
    for value in (0.45, 1.0, -0.0, 1e-30, 3.0e12, 1 / 3):
        text = c_float(value)
        assert text.endswith("f") and ("." in text or "e" in text)
        f32 = np.float32(value)
        assert np.float32(float(text[:-1])) == f32
    assert glsl_float(2.0) == "2.0"
    assert glsl_float(1e10) == "1.0e+10"
    assert glsl_float(0.45) == "0.45"


def test_events_sorted_and_enumerated():
    data = build_export(registry(), EVENTS, SEEDS)
    assert [e.start for e in data.events] == sorted(e.start for e in EVENTS)
    # Equal starts keep calendar order.
    same = [e for e in data.events if e.start == 2.0]
    assert [e.target for e in same] == ["fleet-1", "mars"]
    assert data.targets == ("camera", "fleet-1", "mars", "music")
    pool, spans = data.extra_params()
    assert pool == (4.0, 5.0, 10.5)
    assert [s for s in spans if s[1]] == [(0, 2), (2, 1)]


def test_bad_inputs_are_sandbox_errors():
    reg = registry()
    with pytest.raises(SandboxError, match="before it starts"):
        build_export(reg, [ExportEvent(5.0, 4.0, "camera", "move")], [])
    with pytest.raises(SandboxError, match="finite"):
        build_export(reg, [ExportEvent(0.0, 1.0, "camera", "move", (math.nan,))], [])
    with pytest.raises(SandboxError, match="32-bit"):
        build_export(reg, [], [2**31])
    with pytest.raises(SandboxError, match="both export as CAMERA_MOVE"):
        build_export(reg, [ExportEvent(0, 1, "camera-move", "a"),
                           ExportEvent(0, 1, "camera.move", "a")], [])  # fmt: skip
    clash = Registry()
    clash.declare_all([ParamSpec("a.b_c", "float", 0.0), ParamSpec("a_b.c", "float", 1.0)])
    with pytest.raises(SandboxError, match="A_B_C"):
        build_export(clash, [], [])
    header_clash = Registry()
    header_clash.declare(ParamSpec("intro.event_count", "int", 1))
    with pytest.raises(SandboxError, match="INTRO_EVENT_COUNT"):
        c_header(build_export(header_clash, [], []))


def _c_program(data) -> str:
    """A C program that prints every exported value, one `name value...` line each."""
    body = []
    for p in data.params:
        if p.spec.type in ("vec2", "vec3", "vec4", "color"):
            size = len(p.value)
            fmt = " ".join(["%.9g"] * size)
            args = ", ".join(f"(double){p.name}[{i}]" for i in range(size))
            body.append(f'printf("{p.name} {fmt}\\n", {args});')
        elif p.spec.type == "float":
            body.append(f'printf("{p.name} %.9g\\n", (double){p.name});')
        else:
            body.append(f'printf("{p.name} %d\\n", (int){p.name});')
    body.append(
        "for (int i = 0; i < INTRO_EVENT_COUNT; ++i) { const IntroEvent *e = &INTRO_EVENTS[i];"
        ' printf("EVENT %.9g %.9g %d %d %d %.9g %.9g %.9g %d %d\\n", e->start, e->end, e->target,'
        " e->action, e->easing, e->v[0], e->v[1], e->v[2], e->extra_offset, e->extra_count); }"
    )
    body.append(
        'for (int i = 0; i < INTRO_EVENT_PARAM_COUNT; ++i) printf("POOL %.9g\\n",'
        " INTRO_EVENT_PARAMS[i]);"
    )
    body.append(
        'for (int i = 0; i < INTRO_SHIP_SEED_COUNT; ++i) printf("SEED %d\\n", INTRO_SHIP_SEEDS[i]);'
    )
    body.append('printf("COUNTS %d %d %d\\n", INTRO_TARGET_COUNT, INTRO_ACTION_COUNT, '
                "INTRO_EASING_COUNT);")  # fmt: skip
    return (
        '#include <stdio.h>\n#include "intro_params.h"\n#include "intro_params.h"\n'
        "int main(void) {\n" + "\n".join(body) + "\nreturn 0;\n}\n"
    )


def _compile_and_run(tmp_path: Path, header: str, program: str) -> list[str]:
    (tmp_path / "intro_params.h").write_text(header)
    (tmp_path / "main.c").write_text(program)
    exe = tmp_path / "main"
    subprocess.run(
        [GCC, "-std=c99", "-Wall", "-Werror", "-o", str(exe), str(tmp_path / "main.c")],
        check=True,
        capture_output=True,
        text=True,
    )
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split("\n")


def test_c_header_compiles_and_prints_the_values_back(tmp_path):
    reg = registry()
    data = build_export(reg, EVENTS, SEEDS)
    out = _compile_and_run(tmp_path, c_header(data, "presets/default.toml"), _c_program(data))
    values = {line.split()[0]: line.split()[1:] for line in out if line}
    for param in data.params:
        printed = values[param.name]
        expected = reg.values[param.spec.id]
        items = expected if isinstance(expected, tuple) else (expected,)
        assert len(printed) == len(items)
        for text, want in zip(printed, items, strict=True):
            if param.spec.type in ("int", "bool"):
                assert int(text) == int(want)
            else:  # the C float is the nearest float32 to the registry value
                assert np.float32(float(text)) == np.float32(want)
    events = [line.split()[1:] for line in out if line.startswith("EVENT")]
    assert len(events) == len(EVENTS)
    for record, event in zip(events, data.events, strict=True):
        assert np.float32(float(record[0])) == np.float32(event.start)
        assert np.float32(float(record[1])) == np.float32(event.end)
        assert data.targets[int(record[2])] == event.target
        assert data.actions[int(record[3])] == event.action
        assert data.easings[int(record[4])] == event.easing
        inline = [float(v) for v in record[5:8]]
        assert inline == [*event.params[:3], 0.0, 0.0, 0.0][:3]
        offset, count = int(record[8]), int(record[9])
        assert count == max(0, len(event.params) - 3)
        pool = [float(line.split()[1]) for line in out if line.startswith("POOL")]
        assert pool[offset : offset + count] == list(event.params[3:])
    assert [int(line.split()[1]) for line in out if line.startswith("SEED")] == SEEDS
    counts = next(line for line in out if line.startswith("COUNTS")).split()[1:]
    assert [int(c) for c in counts] == [len(data.targets), len(data.actions), len(data.easings)]


def test_empty_calendar_still_compiles(tmp_path):
    data = build_export(Registry(), [], [])
    out = _compile_and_run(tmp_path, c_header(data), _c_program(data))
    assert "COUNTS 0 0 0" in out
    assert not any(line.startswith(("EVENT", "SEED", "POOL")) for line in out)


def test_glsl_defines_validate(tmp_path):
    data = build_export(registry(), EVENTS, SEEDS)
    defines = glsl_defines(data, "presets/default.toml")
    uses = []
    for p in data.params:
        glsl_type = {"color": "vec3", "bool": "bool", "int": "int"}.get(p.spec.type, p.spec.type)
        uses.append(f"    {glsl_type} v_{p.name.lower()} = {p.name};")
        # A negative define next to a minus must not read as a decrement.
        if p.spec.type in ("float", "int"):
            uses.append(f"    {glsl_type} w_{p.name.lower()} = {glsl_type}(1) -{p.name};")
    shader = (
        "#version 330\n" + defines + defines + "out vec4 color;\nvoid main() {\n"
        + "\n".join(uses) + "\n    color = vec4(EARTH_SEA, EARTH_FRACTION);\n}\n"
    )  # fmt: skip
    path = tmp_path / "test.frag"
    path.write_text(shader)
    result = subprocess.run([GLSLANG, str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + shader
    for p in data.params:
        assert re.search(rf"^#define {p.name} ", defines, re.M)


def test_json_holds_everything():
    reg = registry()
    data = build_export(reg, EVENTS, SEEDS)
    doc = json.loads(export_json(data, "x.toml"))
    assert doc["format"] == "intro-sandbox-export" and doc["source"] == "x.toml"
    for spec in reg:
        entry = doc["params"][spec.id]
        value = reg.values[spec.id]
        assert entry["value"] == (list(value) if isinstance(value, tuple) else value)
        assert entry["type"] == spec.type and entry["kind"] == spec.kind
    assert doc["ship_seeds"] == SEEDS
    assert [e["start"] for e in doc["events"]] == [e.start for e in data.events]
    assert doc["events"][-1]["params"] == list(data.events[-1].params)


def test_write_export_writes_three_files(tmp_path):
    paths = write_export(build_export(registry(), EVENTS, SEEDS), tmp_path / "out", "p.toml")
    assert [p.name for p in paths] == list(FILE_NAMES)
    assert all(p.read_text().strip() for p in paths)


def test_packed_forms_round_trip():
    data = build_export(registry(), EVENTS, SEEDS)
    blob = pack_events(data)
    n_events, n_pool, n_seeds = struct.unpack_from("<3I", blob)
    assert (n_events, n_pool, n_seeds) == (5, 3, 4)
    first = EVENT_STRUCT.unpack_from(blob, 12)
    assert first[:2] == (0.0, 8.5) and data.targets[first[2]] == "camera"
    seeds = struct.unpack_from("<4i", blob, len(blob) - 16)
    assert list(seeds) == SEEDS
    # 2 bools of one byte; 5 numbers and 3 + 2 + 4 vector components of four bytes.
    assert len(pack_params(data)) == 2 * 1 + (5 + 3 + 2 + 4) * 4


def test_timeline_adapter():
    from sandbox.export import events_from_timeline, seeds_from_timeline
    from sandbox.timeline import Event, ObjectDecl, Scene, Timeline

    fleet = ObjectDecl("fleet1", "fleet", props={"seeds": [3, 7], "count": 4})
    scenes = [
        Scene("a", 0.0, 10.0, (fleet,), (Event(1.0, 2.0, "fleet1", "move_to", (1.0, 2.0, 3.0)),)),
        Scene("b", 10.0, 20.0, (), (Event(12.0, 15.0, "camera", "fov_to", (40.0,), "smoothstep"),)),
    ]
    timeline = Timeline(scenes)
    events = events_from_timeline(timeline)
    assert events == [
        ExportEvent(1.0, 2.0, "fleet1", "move_to", (1.0, 2.0, 3.0)),
        ExportEvent(12.0, 15.0, "camera", "fov_to", (40.0,), "smoothstep", scene=1),
    ]
    assert seeds_from_timeline(timeline) == [3, 7]


def test_scenes_and_options_travel_with_the_calendar():
    from sandbox.export import ExportScene, events_from_timeline, scenes_from_timeline
    from sandbox.export.json_export import export_dict
    from sandbox.timeline import Event, FormationState, ObjectDecl, Scene, Timeline

    fleet = ObjectDecl(
        "f", "fleet", {"formation": FormationState("ring", 2.0)}, {"seeds": [3], "count": 4}
    )
    camera = ObjectDecl("camera", "camera", {"fov": 40.0})
    shape = Event(1.0, 2.0, "f", "formation", (1.5,), options={"kind": "v"})
    timeline = Timeline([Scene("a", 0.0, 10.0, (camera, fleet), (shape,))])
    scenes = scenes_from_timeline(timeline)
    assert scenes == [
        ExportScene("a", 0.0, 10.0, (ObjectDecl("camera", "camera", {"fov": 40.0}),
                                     ObjectDecl("f", "fleet", fleet.initial, fleet.props)))
    ]  # fmt: skip
    data = build_export(Registry(), events_from_timeline(timeline), [3], scenes)
    assert data.events[0].options == (("kind", "v"),) and data.scenes == tuple(scenes)
    doc = export_dict(data)
    assert doc["events"][0]["options"] == {"kind": "v"}
    assert doc["scenes"][0]["objects"][1]["initial"]["formation"]["kind"] == "ring"
    with pytest.raises(SandboxError, match="has no object 'g'"):
        build_export(Registry(), [ExportEvent(1.0, 2.0, "g", "fade", (0.0,))], [], scenes)
    broken = ExportScene("a", 0.0, 10.0, (ObjectDecl("camera", "camera", {"fov": math.inf}),))
    with pytest.raises(SandboxError, match="object camera"):
        build_export(Registry(), [], [], [broken])
