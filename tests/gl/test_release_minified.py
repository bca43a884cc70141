"""The release's minified programs mean what the person wrote (issue 29): a post shader that
pastes tokens (`##`) and has a function `h` keeps working once its interface is renamed, and a
renaming that cannot keep its meaning is a build error naming the shader, never an intro that
fails at start; and a fault that compiles is caught by a frame of each scene compared with the
sandbox's."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from sandbox.core.errors import SandboxError
from sandbox.core.project import new_project
from sandbox.release import data_render, frame_check
from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.inputs import load_inputs
from sandbox.release.names import ReleaseNames

pytestmark = pytest.mark.gl

PASTE = """#version 330 core
#define CAT(a, b) a##b
in vec2 v_uv;
out vec4 f_color;
float h(float x) { return x * 0.5; }
void main() { float CAT(my, Var) = 0.1; vec4 h2 = vec4(h(v_uv.x), v_uv.y, myVar, 1.0);
              f_color = h2; }
"""
POST = '\n[[objects]]\nid = "paste"\ntype = "shader"\nlayer = "post"\nprogram = "post/paste"\n'


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    root = tmp_path_factory.mktemp("paste") / "project"
    new_project(root)
    (root / "shaders" / "post" / "paste.frag").write_text(PASTE)
    scene = root / "scenes" / "01_sunrise.toml"
    text = scene.read_text()
    at = text.index("\n[[events]]") + 1
    scene.write_text(text[:at] + POST.lstrip() + "\n" + text[at:])
    return load_inputs(root)


def _draw(ctx, vertex: str, fragment: str) -> np.ndarray:
    program = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
    quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
    buffer = ctx.buffer(quad.tobytes())
    attribute = next(name for name in program if name not in ("u_scene",))
    vao = ctx.vertex_array(program, [(buffer, "2f", attribute)])
    target = ctx.simple_framebuffer((64, 32), components=4, dtype="f4")
    target.use()
    target.clear()
    vao.render(mode=ctx.TRIANGLE_STRIP)
    pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype="f4").copy()
    for item in (vao, buffer, program, target):
        item.release()
    return pixels


def test_a_pasting_post_shader_draws_the_same_once_minified(inputs):
    part = data_render.part(inputs)
    texts = {label: text.decode() for label, text in part.items}
    fragment = next(t for label, t in texts.items() if label.startswith("shaders/post/paste.frag"))
    vertex_label = next(label for label in texts if label.startswith("shaders/lib/fullscreen.vert"))
    ctx = inputs.engine.ctx
    root = inputs.engine.project.root
    original_vertex = (root / "shaders" / "lib" / "fullscreen.vert").read_text()
    before = _draw(ctx, original_vertex, PASTE)
    after = _draw(ctx, texts[vertex_label], fragment)
    assert np.array_equal(before, after)
    assert before.reshape(-1, 4)[:, 1].max() > 0.5  # the picture has the gradient it should


def test_a_renaming_that_breaks_a_shader_is_a_build_error_naming_it(inputs, monkeypatch):
    names = data_render.release_names(inputs.engine.project.root, data_render.PLAYER_DIR)
    broken = ReleaseNames({**names.interface, "f_color": "h"}, names.preferred)
    monkeypatch.setattr(data_render, "release_names", lambda *_args: broken)
    with pytest.raises(SandboxError, match=r"post/paste\.frag.*f_color.*\bh\b"):
        data_render.part(inputs)


@pytest.mark.slow
def test_the_frames_of_the_minified_programs_match(inputs):
    programs, bakes, interface = data_render.minified_programs(inputs)
    assert any("paste" in f.label for _, _, f in programs) and bakes
    frame_check.compare_frames(inputs.engine, programs, bakes, interface)


@pytest.mark.slow
def test_a_minifier_fault_that_compiles_is_caught_by_the_frames(inputs, monkeypatch):
    """The issue's `vec4 h = ...; f_color = h;` minified to `h=h;` with the minifier's own
    checks off: the program compiles and links, and only the frame tells."""
    names = data_render.release_names(inputs.engine.project.root, data_render.PLAYER_DIR)
    broken = ReleaseNames({**names.interface, "f_color": "h2"}, names.preferred)
    monkeypatch.setattr(data_render, "release_names", lambda *_args: broken)
    monkeypatch.setattr(glsl_rename, "_refuse_clashes", lambda *_args: None)
    monkeypatch.setattr(glsl_rename, "check_same_program", lambda *_args: None)
    programs, bakes, interface = data_render.minified_programs(inputs)
    paste = next(f for _, _, f in programs if "paste" in f.label)
    assert "h2=h2;" in paste.minified  # the fault: an assignment to itself
    with pytest.raises(SandboxError, match="draw scene sunrise"):
        frame_check.compare_frames(inputs.engine, programs, bakes, interface)


@pytest.mark.slow
def test_a_bake_pass_that_bakes_differently_is_named(inputs):
    programs, bakes, interface = data_render.minified_programs(inputs)
    name, _, fragment = next(b for b in bakes if b[0] == "mars")
    wrong = re.sub(r"(?<![\w.])(\d*\.\d+)", r"\g<1>7", fragment.minified, count=3)
    assert wrong != fragment.minified
    bakes = [(n, v, dataclasses.replace(f, minified=wrong) if n == name else f)
             for n, v, f in bakes]  # fmt: skip
    with pytest.raises(SandboxError, match="bake pass mars"):
        frame_check.compare_frames(inputs.engine, programs, bakes, interface)
