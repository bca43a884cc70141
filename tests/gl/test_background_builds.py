"""Background builds (sandbox.gl.background, render/frame.py Programs): a save's program is
compiled on a worker in its own GL context, the last good program drawing until the GL thread
swaps; without a worker context, one console line and the GL thread's own path."""

from __future__ import annotations

import threading
from pathlib import Path

import moderngl
import pytest

from sandbox.gl.background import BackgroundBuilder
from sandbox.gl.context import release_framebuffer
from sandbox.render import frame
from sandbox.render.frame import Programs
from tests.gl.test_programs import FRAG, LIB_GOOD, VERT, draw
from tests.gl.test_render import PLANET_FRAG, H, W, copy_project, make, planet, world

pytestmark = pytest.mark.gl

GREEN, RED, BLUE = (0, 255, 0), (255, 0, 0), (0, 0, 255)


def colour_lib(rgb: tuple[int, int, int]) -> str:
    r, g, b = (v / 255 for v in rgb)
    return f"vec3 colour() {{ return vec3({r:.1f}, {g:.1f}, {b:.1f}); }}\n"


@pytest.fixture
def quad(ctx: moderngl.Context, tmp_path: Path):
    """Programs with one slot `quad` over shaders/quad.{vert,frag}, built; its library file."""
    (tmp_path / "shaders" / "lib").mkdir(parents=True)
    (tmp_path / "shaders" / "quad.vert").write_text(VERT)
    (tmp_path / "shaders" / "quad.frag").write_text(FRAG)
    lib = tmp_path / "shaders" / "lib" / "colour.glsl"
    lib.write_text(LIB_GOOD)
    programs = Programs(ctx, tmp_path)
    shaders = tmp_path / "shaders"
    programs.add_files("quad", shaders / "quad.vert", shaders / "quad.frag")
    programs.reload_all()
    yield programs, lib
    programs.release()


def centre(ctx: moderngl.Context, programs: Programs) -> tuple[int, ...]:
    return tuple(int(v) for v in draw(ctx, programs.use("quad")[0])[4, 4])


def background_threads() -> int:
    return sum(t.name == "background-gl" for t in threading.enumerate())


def test_the_last_good_program_draws_until_the_worker_is_through(ctx, quad):
    programs, lib = quad
    assert centre(ctx, programs) == GREEN
    generation = programs.slots["quad"].generation
    lib.write_text(colour_lib(RED))
    assert programs.files_changed({lib})
    assert programs.queued == ["quad"]  # on the worker: nothing built on this thread yet
    assert programs.slots["quad"].generation == generation
    assert centre(ctx, programs) == GREEN
    while programs.queued:
        programs.start_frame()  # a frame: swaps once the worker is through
    assert programs.slots["quad"].generation > generation
    assert centre(ctx, programs) == RED and programs.problems() == []


def test_saves_in_a_row_build_only_the_last_text_on_the_gl_thread(ctx, quad):
    programs, lib = quad
    compiles = programs.slots["quad"].compiles
    for rgb in (RED, BLUE, RED, BLUE):
        lib.write_text(colour_lib(rgb))
        assert programs.files_changed({lib})
    assert programs.queued == ["quad"]
    assert programs.build_next() == "quad" and programs.build_next() is None
    assert programs.slots["quad"].compiles == compiles + 1
    assert centre(ctx, programs) == BLUE


def test_a_broken_save_keeps_the_last_good_program_and_says_where(ctx, quad):
    programs, lib = quad
    lib.write_text("vec3 colour() { return vec3(1.0, 0.0, 0.0) }\n")  # no semicolon
    assert programs.files_changed({lib})
    while programs.queued:
        programs.start_frame()
    problems = programs.problems()
    assert problems and problems[0].path.endswith("lib/colour.glsl") and problems[0].line == 1
    assert centre(ctx, programs) == GREEN
    lib.write_text(colour_lib(BLUE))
    programs.files_changed({lib})
    while programs.build_next():
        pass
    assert programs.problems() == [] and centre(ctx, programs) == BLUE


def test_the_worker_builds_on_its_own_context_and_sees_a_broken_text(ctx):
    builder = BackgroundBuilder(ctx.info["GL_RENDERER"])
    try:
        good = builder.submit({"vertex_shader": VERT, "fragment_shader": FRAG.replace(
            '#include "lib/colour.glsl"', LIB_GOOD)})  # fmt: skip
        broken = builder.submit({"vertex_shader": VERT, "fragment_shader": "#version 330\nx"})
        good.give_states(())  # after its link the worker waits for the view's draw states
        assert good.done.wait(60) and broken.done.wait(60)
        assert builder.failure is None
        assert good.linked and good.seconds > 0 and not broken.linked
    finally:
        builder.close()
    assert ctx.error == "GL_NO_ERROR"  # the view's context never saw the worker's calls


def test_a_worker_on_another_driver_than_the_view_builds_nothing(ctx):
    builder = BackgroundBuilder("no such renderer")
    try:
        job = builder.submit({"vertex_shader": VERT, "fragment_shader": FRAG})
        assert job.done.wait(60) and not job.linked
        assert builder.failure and "no such renderer" in builder.failure
        assert ctx.info["GL_RENDERER"] in builder.failure
        assert builder.submit({"vertex_shader": VERT}).done.is_set()  # refused at once after
    finally:
        builder.close()


def test_with_the_shader_cache_off_one_console_line_and_builds_on_the_frame(
    ctx, quad, monkeypatch, capsys
):
    programs, lib = quad
    monkeypatch.setenv("MESA_SHADER_CACHE_DISABLE", "true")
    for rgb in (RED, BLUE):
        generation = programs.slots["quad"].generation
        lib.write_text(colour_lib(rgb))
        assert programs.files_changed({lib})
        assert programs.slots["quad"].generation > generation  # built at once, on this thread
        assert centre(ctx, programs) == rgb
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and "MESA_SHADER_CACHE_DISABLE" in lines[0], lines
    assert "a save may stall the view" in lines[0]


def test_a_worker_that_cannot_start_says_so_at_the_first_swap(ctx, quad, monkeypatch, capsys):
    """The worker finds it has no usable context only on its thread: the first save is built
    on the frame, with the console line, and so are the next."""
    programs, lib = quad
    monkeypatch.setattr(frame, "BackgroundBuilder", lambda _: BackgroundBuilder("no such GL"))
    for rgb in (RED, BLUE):
        lib.write_text(colour_lib(rgb))
        assert programs.files_changed({lib})
        while programs.queued:
            programs.start_frame()
        assert centre(ctx, programs) == rgb
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and "no such GL" in lines[0], lines


def test_release_stops_the_worker(ctx, quad):
    programs, lib = quad
    before = background_threads()
    lib.write_text(colour_lib(RED))
    programs.files_changed({lib})
    assert background_threads() == before + 1
    programs.release()
    assert background_threads() == before


def test_a_planet_save_draws_the_new_programs_on_the_worker_with_the_views_states(ctx, tmp_path):
    """The frame after a save records the draws of the last good programs (the planet into
    a multisampled float target with a depth buffer, its caster into the shadow map); the
    worker draws the new programs with each of those states without a GL error, and the view's
    context is left without one."""
    root = copy_project(tmp_path)
    renderer = make(ctx, root=root)
    target = ctx.framebuffer(
        [ctx.renderbuffer((W, H), 4, samples=4, dtype="f2")],
        ctx.depth_renderbuffer((W, H), samples=4),
    )
    try:
        render_world(renderer, target, world(planet()))
        frag = root / PLANET_FRAG
        frag.write_text(frag.read_text().replace("0.25 * detail", "0.5 * detail"))
        assert renderer.files_changed({frag})
        while renderer.programs.queued:
            render_world(renderer, target, world(planet()))
        warmed = renderer.programs.warmed
        assert warmed["planet"] >= 1 and warmed["planet_caster"] >= 1, warmed
        assert renderer.problems() == []
    finally:
        renderer.release()
        release_framebuffer(ctx, target)


def render_world(renderer, target, state) -> None:
    target.use()
    target.clear()
    renderer.render(state, (W, H))
