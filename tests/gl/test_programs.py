"""Program slots: last good program through good → broken → good, error pattern, mapping."""

import ctypes
from pathlib import Path

import moderngl
import numpy as np
import pytest

from sandbox.gl.context import release_framebuffer
from sandbox.gl.programs import ProgramSlot, error_program

pytestmark = pytest.mark.gl

VERT = """#version 330
in vec2 in_position;
void main() { gl_Position = vec4(in_position, 0.0, 1.0); }
"""
FRAG = """#version 330
#include "lib/colour.glsl"
uniform float u_unused;
out vec4 f_color;
void main() { f_color = vec4(colour(), 1.0); }
"""
LIB_GOOD = "vec3 colour() { return vec3(0.0, 1.0, 0.0); }\n"
LIB_RED = "vec3 colour() { return vec3(1.0, 0.0, 0.0); }\n"


def project(tmp_path: Path) -> Path:
    (tmp_path / "shaders" / "lib").mkdir(parents=True)
    (tmp_path / "shaders" / "quad.vert").write_text(VERT)
    (tmp_path / "shaders" / "quad.frag").write_text(FRAG)
    (tmp_path / "shaders" / "lib" / "colour.glsl").write_text(LIB_GOOD)
    return tmp_path


def draw(ctx, program) -> np.ndarray:
    fbo = ctx.simple_framebuffer((8, 8))
    fbo.use()
    fbo.clear()
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], dtype="f4"))
    vao = ctx.vertex_array(program, [(vbo, "2f", "in_position")])
    vao.render()
    pixels = np.frombuffer(fbo.read(components=3), dtype=np.uint8).reshape(8, 8, 3)
    vao.release()
    vbo.release()
    release_framebuffer(ctx, fbo)
    return pixels


def slot_for(ctx, root: Path) -> ProgramSlot:
    shaders = root / "shaders"
    stages = {"vertex_shader": shaders / "quad.vert", "fragment_shader": shaders / "quad.frag"}
    return ProgramSlot(ctx, "quad", stages, root)


def test_good_broken_good_keeps_last_good_program(ctx, tmp_path):
    root = project(tmp_path)
    slot = slot_for(ctx, root)
    assert slot.reload() and slot.error is None
    first, generation = slot.program, slot.generation
    assert (draw(ctx, slot.program)[0, 0] == [0, 255, 0]).all()

    lib = root / "shaders" / "lib" / "colour.glsl"
    lib.write_text("vec3 colour() {\n    return vec3(1.0, 0.0, 0.0)\n}\n")  # missing ';'
    assert not slot.reload()
    assert slot.program is first, "a failed build must keep the last good program"
    assert slot.generation == generation  # nothing swapped
    assert (draw(ctx, slot.program)[0, 0] == [0, 255, 0]).all()
    problem = slot.problems[0]
    assert Path(problem.path) == lib.resolve()
    assert problem.line in (2, 3)  # Mesa reports the token after the missing ';'
    assert problem.message

    lib.write_text(LIB_RED)
    assert slot.reload() and slot.error is None
    assert slot.generation > generation  # swapped: VAOs of the old program are not reused
    assert (draw(ctx, slot.program)[0, 0] == [255, 0, 0]).all()


def test_dependencies_include_the_included_file(ctx, tmp_path):
    root = project(tmp_path)
    slot = slot_for(ctx, root)
    slot.reload()
    assert slot.uses(root / "shaders" / "lib" / "colour.glsl")
    assert not slot.uses(root / "shaders" / "other.glsl")


def test_unchanged_text_compiles_nothing(ctx, tmp_path):
    slot = slot_for(ctx, project(tmp_path))
    slot.reload()
    assert not slot.reload()
    assert slot.compiles == 1


def test_missing_include_is_reported_and_watched(ctx, tmp_path):
    root = project(tmp_path)
    (root / "shaders" / "lib" / "colour.glsl").unlink()
    slot = slot_for(ctx, root)
    assert not slot.reload()
    assert slot.program is None
    assert Path(slot.error.path).name == "quad.frag" and slot.error.line == 2
    assert slot.uses(root / "shaders" / "lib" / "colour.glsl"), "fixing the include must rebuild"


def test_removed_uniforms_are_skipped(ctx, tmp_path):
    """A uniform the compiler removed, or one never declared, is skipped; the others are set."""
    root = project(tmp_path)
    (root / "shaders" / "quad.frag").write_text(
        FRAG.replace(
            "uniform float u_unused;", "uniform float u_unused;\nuniform vec3 u_tint;"
        ).replace("vec4(colour(), 1.0)", "vec4(colour() * u_tint, 1.0)")
    )
    slot = slot_for(ctx, root)
    assert slot.reload()
    assert slot.program.get("u_unused", None) is None, "the compiler keeps it: no test"
    slot.set_uniforms({"u_unused": 1.0, "u_never_declared": 2.0, "u_tint": (0.0, 0.5, 0.0)})
    assert ctx.error == "GL_NO_ERROR"
    assert np.all(draw(ctx, slot.program) == [0, 128, 0])  # the green of colour(), halved


def test_error_pattern_is_loud(ctx):
    program = error_program(ctx, 2)
    pixels = draw(ctx, program).reshape(-1, 3)
    magenta = np.all(pixels == [255, 0, 255], axis=1)
    assert 0.2 < magenta.mean() < 0.8
    program.release()


def live_names(ctx) -> tuple[int, int]:
    """(programs, shaders) alive in the context, by GL name (names are handed out in order)."""
    load = ctx.mglo._context.load_opengl_function
    u = ctypes.c_uint
    create = ctypes.CFUNCTYPE(u)(load("glCreateProgram"))
    delete = ctypes.CFUNCTYPE(None, u)(load("glDeleteProgram"))
    is_program = ctypes.CFUNCTYPE(ctypes.c_ubyte, u)(load("glIsProgram"))
    is_shader = ctypes.CFUNCTYPE(ctypes.c_ubyte, u)(load("glIsShader"))
    top = create()
    delete(top)
    names = range(1, top + 64)
    return sum(map(is_program, names)), sum(map(is_shader, names))


@pytest.mark.parametrize(
    ("stage", "broken"),
    [
        ("quad.frag", "#version 330\nout vec4 f_color;\nvoid main() { f_color = nope; }\n"),
        ("quad.vert", "#version 330\nvoid main() { gl_Position = nope; }\n"),
        ("quad.frag", "#version 330\nvoid helper();\nvoid main() { helper(); }\n"),  # link
    ],
)
def test_broken_builds_leak_no_gl_objects(ctx, tmp_path, stage, broken):
    root = project(tmp_path)
    slot = slot_for(ctx, root)
    assert slot.reload()
    before = live_names(ctx)
    path = root / "shaders" / stage
    good = path.read_text()
    for index in range(3):
        path.write_text(broken + f"// {index}\n")
        assert not slot.reload() and slot.problems
        path.write_text(good + f"// {index}\n")
        assert slot.reload()
    assert live_names(ctx) == before


def test_a_reload_builds_once_in_the_driver(ctx, tmp_path, monkeypatch):
    """No stage is compiled on the side to find errors first: one `ctx.program` per reload,
    good or broken (moderngl compiles every stage in it)."""
    builds: list[str] = []
    program = moderngl.Context.program

    def counted(self, *args, **kwargs):
        builds.append(kwargs["fragment_shader"])
        return program(self, *args, **kwargs)

    monkeypatch.setattr(moderngl.Context, "program", counted)
    root = project(tmp_path)
    slot = slot_for(ctx, root)
    assert slot.reload()
    lib = root / "shaders" / "lib" / "colour.glsl"
    lib.write_text("vec3 colour() { return nope; }\n")
    assert not slot.reload()
    lib.write_text(LIB_RED)
    assert slot.reload()
    assert len(builds) == 3 == slot.compiles


def test_a_slot_made_again_under_its_name_has_a_new_generation(ctx, tmp_path):
    """VAO caches key on (slot name, generation): a slot removed and made again with the same
    name (a shader object whose vertex shader was deleted) must not find the VAOs of the
    program it replaced, which is released (GL_INVALID_VALUE at the next draw)."""
    root = project(tmp_path)
    first = slot_for(ctx, root)
    assert first.reload()
    first.release()
    again = slot_for(ctx, root)
    assert again.reload() and again.generation != first.generation
    again.release()
