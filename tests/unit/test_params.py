"""Parameter specs, the registry, `--set` parsing and `@param` annotations."""

import pytest

from sandbox.core.errors import ParamError
from sandbox.core.params import ParamSpec, Registry, parse_assignment
from sandbox.gl.annotations import parse_annotations


def make_registry() -> Registry:
    registry = Registry()
    registry.declare(ParamSpec("earth.fraction", "float", 0.45, 0.0, 1.0, kind="bake"))
    registry.declare(ParamSpec("earth.octaves", "int", 5, 1, 10, kind="bake"))
    registry.declare(ParamSpec("earth.sea", "color", (0.1, 0.2, 0.5), 0.0, 1.0))
    registry.declare(ParamSpec("ships.mirror", "bool", True))
    return registry


def test_set_validates_and_bumps_revision_only_on_change():
    registry = make_registry()
    before = registry.revision("earth.fraction")
    assert registry.set("earth.fraction", 0.6) is True
    assert registry.revision("earth.fraction") > before
    after = registry.revision("earth.fraction")
    assert registry.set("earth.fraction", 0.6) is False
    assert registry.revision("earth.fraction") == after
    assert registry.revision("earth.octaves") < after


@pytest.mark.parametrize(
    ("param_id", "value", "fragment"),
    [
        ("earth.fraction", 1.5, "outside"),
        ("earth.octaves", 2.5, "whole number"),
        ("earth.octaves", "5", "number"),
        ("earth.sea", (1, 2), "3 numbers"),
        ("ships.mirror", 1, "true or false"),
        ("earth.fraction", float("nan"), "finite"),
        ("nope.nothing", 1, "unknown parameter"),
    ],
)
def test_bad_values_are_refused_never_clamped(param_id, value, fragment):
    registry = make_registry()
    with pytest.raises(ParamError, match=fragment):
        registry.set(param_id, value)


def test_redeclare_keeps_a_value_that_still_fits():
    registry = make_registry()
    registry.set("earth.octaves", 8)
    registry.declare(ParamSpec("earth.octaves", "int", 5, 1, 12, kind="bake"))
    assert registry.get("earth.octaves") == 8
    registry.declare(ParamSpec("earth.octaves", "int", 3, 1, 6, kind="bake"))
    assert registry.get("earth.octaves") == 3


def test_groups_and_short_names():
    registry = make_registry()
    assert registry.group("earth") == {"fraction": 0.45, "octaves": 5, "sea": (0.1, 0.2, 0.5)}
    assert list(registry.groups()) == ["earth", "ships"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("earth.fraction=0.3", 0.3),
        ("earth.octaves=7", 7),
        ("earth.sea=0.1,0.2,0.3", (0.1, 0.2, 0.3)),
        ("ships.mirror=off", False),
    ],
)
def test_parse_assignment(text, expected):
    assert parse_assignment(text, make_registry())[1] == expected


def test_parse_assignment_errors():
    with pytest.raises(ParamError, match="ID=VALUE"):
        parse_assignment("earth.fraction", make_registry())
    with pytest.raises(ParamError, match="outside"):
        parse_assignment("earth.fraction=7", make_registry())


def test_spec_rejects_bad_ids_and_defaults():
    with pytest.raises(ParamError, match="look like"):
        ParamSpec("Earth", "float", 0.0)
    with pytest.raises(ParamError, match="outside"):
        ParamSpec("earth.x", "float", 2.0, 0.0, 1.0)


ANNOTATED = """#version 330
uniform float u_fraction; // @param earth.fraction 0..1 = 0.45 "Land share"
uniform int   u_octaves;  // @param 1..10 = 5 "Octaves"
uniform vec3  u_sea;      // @param = (0.05, 0.15, 0.4) color "Sea colour"
uniform float u_speed;    // @param -2..2.5 step=0.1 uniform
uniform bool  u_caps;     // @param = true
uniform float u_plain;
"""


def test_annotations_give_ids_types_ranges_defaults_labels():
    specs = {s.id: s for s in parse_annotations(ANNOTATED, "textures/earth.glsl", "earth", "bake")}
    assert set(specs) == {
        "earth.fraction",
        "earth.octaves",
        "earth.sea",
        "earth.speed",
        "earth.caps",
    }
    fraction = specs["earth.fraction"]
    assert (fraction.type, fraction.min, fraction.max, fraction.default) == ("float", 0, 1, 0.45)
    assert fraction.label == "Land share" and fraction.kind == "bake"
    assert fraction.uniform == "u_fraction" and fraction.origin == "textures/earth.glsl:2"
    assert specs["earth.octaves"].type == "int" and specs["earth.octaves"].default == 5
    assert specs["earth.sea"].type == "color" and specs["earth.sea"].default == (0.05, 0.15, 0.4)
    assert specs["earth.speed"].kind == "uniform" and specs["earth.speed"].step == 0.1
    assert specs["earth.caps"].default is True


@pytest.mark.parametrize(
    ("line", "fragment"),
    [
        ("float x; // @param 0..1", "must follow a uniform"),
        ("uniform sampler2D u_t; // @param", "supported types"),
        ("uniform float u_x; // @param 0..1 = 3", "outside"),
        ("uniform float u_x; // @param zap!", "cannot read"),
        ("uniform float u_x; // @param color", "needs a vec3"),
    ],
)
def test_annotation_errors_name_file_and_line(line, fragment):
    with pytest.raises(ParamError, match=fragment) as info:
        parse_annotations("#version 330\n" + line, "shaders/x.glsl", "x")
    assert str(info.value).startswith("shaders/x.glsl:2:")


def test_duplicate_annotation_is_an_error():
    text = "uniform float u_a; // @param x.a\nuniform float u_b; // @param x.a\n"
    with pytest.raises(ParamError, match="declared twice"):
        parse_annotations(text, "x.glsl", "x")
