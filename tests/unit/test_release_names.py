"""The release's names: the shaders' interface renamed on both sides (the C literals that spell
a name, in any file), except what the player builds at run time; literal parameter ids called by
hash in the size build; an unknown literal id refused at its file and line."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.core.errors import SandboxError
from sandbox.release.data_params import id_hash
from sandbox.release.names import check_param_ids, release_names, rewrite_c, runtime_patterns

SHADER = """#version 330 core
uniform float u_opacity;  // a comment naming u_opacity
uniform vec3 u_color_birth;
uniform vec3 u_tint;
in vec2 v_uv;
out vec4 f_color;
void main() { f_color = vec4(u_tint * u_color_birth, u_opacity) + v_uv.xyxy; }
"""
PLAYER = """#include <stdio.h>
static void set(const char *name) { (void)name; }
void draw(const char *kind) {
    char uniform[32];
    snprintf(uniform, sizeof uniform, "u_color_%s", kind); /* built at run time */
    set(uniform);
    set("u_opacity");
    set("u_tint");
    set("u_opacity_not_a_name");
    double glare = param("flare.glare"), *tint = param_values( "flare.tint" );
    (void)glare, (void)tint;
}
"""


@pytest.fixture
def project(tmp_path) -> tuple[Path, Path]:
    (tmp_path / "shaders").mkdir()
    (tmp_path / "shaders" / "thing.frag").write_text(SHADER)
    player = tmp_path / "player"
    player.mkdir()
    (player / "draw.c").write_text(PLAYER)
    return tmp_path, player


def test_interface_names_are_renamed_but_what_the_player_builds(project):
    root, player = project
    names = release_names(root, player)
    assert set(names.interface) == {"u_opacity", "u_tint", "v_uv", "f_color"}
    assert "u_color_birth" not in names.interface  # "u_color_%s" may build it
    assert all(len(new) <= 2 for new in names.interface.values())
    assert len(set(names.interface.values()) | set(names.preferred.values())) == len(
        names.interface
    ) + len(names.preferred)  # one new name for one old one


def test_c_literals_spelling_a_name_are_rewritten_and_led_by_a_line(project):
    root, player = project
    names = release_names(root, player)
    out = rewrite_c(PLAYER, player / "draw.c", names.interface)
    assert out.startswith(f'#line 1 "{player / "draw.c"}"\n')
    assert f'set("{names.interface["u_opacity"]}");' in out
    assert f'set("{names.interface["u_tint"]}");' in out
    assert 'set("u_opacity_not_a_name");' in out and '"u_color_%s"' in out
    assert out.count("\n") == PLAYER.count("\n") + 1  # lines where they were
    assert 'param("flare.glare")' in out  # no salt: the checked build's calls stay


def test_literal_parameter_calls_go_by_hash_in_the_size_build(project):
    _, player = project
    out = rewrite_c(PLAYER, player / "draw.c", {}, param_salt=5)
    assert f"param_hashed({id_hash('flare.glare', 5)}u)" in out
    assert f"param_values_hashed({id_hash('flare.tint', 5)}u)" in out
    assert '"flare.' not in out


def test_an_unknown_literal_parameter_is_refused_where_it_is(project):
    _, player = project
    check_param_ids(player, {"flare.glare", "flare.tint"})
    with pytest.raises(SandboxError) as caught:
        check_param_ids(player, {"flare.glare"})
    assert caught.value.path.endswith("draw.c") and caught.value.line == 10
    assert "flare.tint" in caught.value.message


def test_runtime_patterns_are_what_a_format_can_make():
    (pattern,) = runtime_patterns(["u_%s"])
    assert pattern.fullmatch("u_anything") and not pattern.fullmatch("v_uv")
    (pattern,) = runtime_patterns(["%s.resolution"])
    assert pattern.fullmatch("earth.resolution") and not pattern.fullmatch("u_resolution")
    assert runtime_patterns(["plain"]) == []


def test_scene_names_and_object_ids_keep_their_spelling(project):
    """A name a person typed (written through FACE_NAME) may spell a uniform: --state must
    show it as typed, while the uniform's own literals are renamed."""
    root, player = project
    names = release_names(root, player)
    data = (
        'const TimelineScene s[] = {{0, 1, 0, 1 FACE_NAME("u_opacity")}};\n'
        'const TimelineObject o[] = {{.type = 0 FACE_NAME(.id = "u_tint")}};\n'
        'const char *uniform = "u_opacity";\n'
    )
    out = rewrite_c(data, player / "data.c", names.interface)
    assert 'FACE_NAME("u_opacity")' in out and 'FACE_NAME(.id = "u_tint")' in out
    assert f'uniform = "{names.interface["u_opacity"]}";' in out
