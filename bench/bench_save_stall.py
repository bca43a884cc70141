"""The stall of a save: the longest frame while a saved shader is rebuilt, against the longest
frame with no save, in one run.

Headless (EGL), on a copy of the bundled project, a frame loop at intro time `--at` (the Earth
scene: the planet, its clouds and their shadow casters are drawn; at 62 s, the default before,
the planet is off screen). The rebuild modes, in turns in each round: `background` (the
engine's: built and drawn once on a worker first, swapped one a frame; the worker at its nice
value and at 0), `one a frame` (the GL thread's own path, the fallback) and `all at once`
(before issue 27). Each round draws `--frames`
frames with nothing changed, then saves shaders/objects/planet.frag with a constant of the
planet's code changed to a value never compiled before, routes it through the engine at the top
of the next frame as the window does, and goes on drawing until every program reading the file
has swapped to the new text, and a few frames more. Every frame is timed to `ctx.finish()`.

Reported: the longest quiet frame and the longest frame of each save (medians over the rounds)
and their ratio; the save frames' cost over the median quiet frame; the frames a save took to
reach every program and the time from the save to the last swap; where the GL thread's cost of
a new program lies (its `ctx.program`, or the first frame drawing with it: llvmpipe compiles
the shader variant for the draw's state then); and whether the driver links in the background
(GL_KHR_parallel_shader_compile: is GL_COMPLETION_STATUS_KHR still false when glLinkProgram
returns, and how long that call took).

    python bench/bench_save_stall.py [--rounds 5] [--frames 30] [--size 640x360] [--json]
"""

from __future__ import annotations

import argparse
import ctypes
import json
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import moderngl
from benchlib import parse_size

from sandbox.core.project import Project, new_project
from sandbox.engine.engine import Engine
from sandbox.gl import background
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen
from sandbox.gl.raw import context_loader, gl_function
from sandbox.gl.source import expand

PLANET = Path("shaders/objects/planet.frag")
EDITED = "1.0 + 0.25 * detail"  # the ground detail's weight: a person tuning planet.frag
EDITED_VALUE = 0.25
TAIL_FRAMES = 3  # drawn after the swap: the first frames with the new program


# The engine's way (built and drawn once on a worker first, swapped one a frame) with the
# worker at its nice value and at 0, the GL thread's own path (one a frame, the fallback), and
# every reader built in the save's frame (before issue 27).
MODES = (
    f"background (nice {background.WORKER_NICE})", "background (nice 0)",
    "one a frame", "all at once",
)  # fmt: skip
NICE = {MODES[0]: background.WORKER_NICE, MODES[1]: 0}


def measure(rounds: int, frames: int, size: tuple[int, int], at: float) -> dict:
    """Frame times (ms) of `rounds` quiet stretches and saves of planet.frag in each mode."""
    with tempfile.TemporaryDirectory() as temp:
        project = new_project(Path(temp) / "intro")
        ctx = headless_context()
        engine = Engine(ctx, project)
        engine.load()
        target = Offscreen(ctx, size, samples=1)
        target.use()
        programs = engine.renderer.programs
        shader = project.root / PLANET
        original = shader.read_text()
        if EDITED not in original:
            raise RuntimeError(f"{PLANET} has no `{EDITED}` to edit")
        readers = [n for n, s in programs.slots.items() if s.uses(shader)]

        def frame() -> float:
            started = time.perf_counter()
            engine.render(at, size)
            ctx.finish()
            return (time.perf_counter() - started) * 1000

        def save(mode: str) -> list[float]:
            # A value never compiled before, in code the planet runs: no driver cache (Mesa's
            # on-disk one keys on the optimised shader, so a comment or an unused constant hits)
            # serves it, and the next first draw compiles the new code, as a real edit does.
            value = EDITED_VALUE + (time.time_ns() % 999_983) * 1e-10
            shader.write_text(original.replace(EDITED, EDITED.replace("0.25", f"{value:.10f}")))
            before = {n: programs.slots[n].generation for n in readers}
            programs.background_builds = mode in NICE
            background.WORKER_NICE = NICE.get(mode, 0)
            started = time.perf_counter()
            engine.files_changed({shader})
            while mode == "all at once" and programs.build_next():
                pass
            engine.render(at, size)
            ctx.finish()
            times = [(time.perf_counter() - started) * 1000]  # routing and builds included
            while any(programs.slots[n].generation == before[n] for n in readers):
                if programs.problems():
                    raise RuntimeError(f"a save of {PLANET} failed: {programs.problems()}")
                times.append(frame())
            return times + [frame() for _ in range(TAIL_FRAMES)]

        for _ in range(5):  # warm-up: first-draw compiles of every pass
            frame()
        result: dict = {"renderer": renderer_name(ctx), "readers": readers, "size": size}
        result |= {"at": at, "rounds": rounds, "probe": link_probe(ctx, project)}
        for mode in MODES:
            result[mode] = {"quiet": [], "saves": []}
        for _ in range(rounds):  # the modes in turns, so that the machine's load hits both
            for mode in MODES:
                result[mode]["quiet"].append([frame() for _ in range(frames)])
                result[mode]["saves"].append(save(mode))
        result["first draw"] = first_draw(engine, shader, original, frame)
        engine.release()
    for mode in MODES:
        figures = result[mode]
        quiet_max = statistics.median(max(q) for q in figures["quiet"])
        save_max = statistics.median(max(s) for s in figures["saves"])
        quiet_median = statistics.median(t for q in figures["quiet"] for t in q)
        figures["quiet_max_ms"], figures["save_max_ms"] = quiet_max, save_max
        figures["ratio"] = save_max / quiet_max
        figures["save_over_median_ms"] = save_max - quiet_median
        figures["frames_to_swap"] = statistics.median(
            len(s) - TAIL_FRAMES for s in figures["saves"]
        )
        figures["seconds_to_swap"] = statistics.median(
            sum(s[:-TAIL_FRAMES]) / 1000 for s in figures["saves"]
        )
    return result


def first_draw(engine: Engine, shader: Path, original: str, frame: Callable[[], float]) -> dict:
    """Where the GL thread's cost of a new planet program lies: its `ctx.program` (compile and
    link), or the first draw with it (llvmpipe's JIT of the shader variant); medians of 3."""
    builds, firsts, afters = [], [], []
    for _ in range(3):
        value = EDITED_VALUE + (time.time_ns() % 999_983) * 1e-10
        shader.write_text(original.replace(EDITED, EDITED.replace("0.25", f"{value:.10f}")))
        started = time.perf_counter()
        engine.renderer.programs.reload("planet")
        builds.append((time.perf_counter() - started) * 1000)
        firsts.append(frame())
        afters.append(statistics.median(frame() for _ in range(3)))
    shader.write_text(original)
    engine.renderer.programs.reload("planet")
    return {
        "build_ms": statistics.median(builds),
        "first_frame_ms": statistics.median(firsts),
        "later_frame_ms": statistics.median(afters),
    }


def link_probe(ctx: moderngl.Context, project: Project) -> dict:
    """Does the driver link in the background? planet.frag compiled and linked by raw GL calls
    (a value never compiled before), GL_COMPLETION_STATUS_KHR read as glLinkProgram returns."""
    if "GL_KHR_parallel_shader_compile" not in ctx.extensions:
        return {"extension": False}
    load = context_loader(ctx)
    if load is None:
        return {"extension": True, "probed": False}
    u, i, pointer = ctypes.c_uint, ctypes.c_int, ctypes.POINTER
    create_shader = gl_function(load, "glCreateShader", u, u)
    source = gl_function(load, "glShaderSource", None, u, i, pointer(ctypes.c_char_p), pointer(i))
    compile_shader = gl_function(load, "glCompileShader", None, u)
    create_program = gl_function(load, "glCreateProgram", u)
    attach = gl_function(load, "glAttachShader", None, u, u)
    link = gl_function(load, "glLinkProgram", None, u)
    get = gl_function(load, "glGetProgramiv", None, u, u, pointer(i))
    delete_shader = gl_function(load, "glDeleteShader", None, u)
    delete_program = gl_function(load, "glDeleteProgram", None, u)
    gl_function(load, "glMaxShaderCompilerThreadsKHR", None, u)(0xFFFFFFFF)  # driver's choice
    folder = project.shaders / "objects"
    value = EDITED_VALUE + (time.time_ns() % 999_983) * 1e-10
    texts = {
        0x8B31: expand(folder / "planet.vert", project.root).text,  # GL_VERTEX_SHADER
        0x8B30: expand(folder / "planet.frag", project.root).text.replace(  # GL_FRAGMENT_SHADER
            EDITED, EDITED.replace("0.25", f"{value:.10f}")
        ),
    }
    program, shaders = create_program(), []
    for kind, text in texts.items():
        shader = create_shader(kind)
        buffer = ctypes.c_char_p(text.encode())
        source(shader, 1, ctypes.byref(buffer), None)
        compile_shader(shader)
        attach(program, shader)
        shaders.append(shader)
    started = time.perf_counter()
    link(program)
    returned = time.perf_counter()
    status = ctypes.c_int()
    get(program, 0x91B1, ctypes.byref(status))  # GL_COMPLETION_STATUS_KHR
    done_at_return = bool(status.value)
    while not status.value:
        time.sleep(0.001)
        get(program, 0x91B1, ctypes.byref(status))
    finished = time.perf_counter()
    for shader in shaders:
        delete_shader(shader)
    delete_program(program)
    return {
        "extension": True,
        "probed": True,
        "link_call_ms": (returned - started) * 1000,
        "complete_when_it_returned": done_at_return,
        "link_to_complete_ms": (finished - started) * 1000,
    }


def print_table(result: dict) -> None:
    width, height = result["size"]
    print(
        f"renderer: {result['renderer']}; frame {width}×{height} at t = {result['at']} s; "
        f"{result['rounds']} rounds; programs reading planet.frag: {', '.join(result['readers'])}"
        "\n"
    )
    print("| rebuild | longest frame, no save | longest frame, a save | ratio "
          "| save over the median frame | frames to the last swap "
          "| save to the last swap |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|---:|")
    for mode in MODES:
        f = result[mode]
        print(
            f"| {mode} | {f['quiet_max_ms']:.1f} ms | {f['save_max_ms']:.1f} ms "
            f"| {f['ratio']:.2f}× | {f['save_over_median_ms']:+.1f} ms "
            f"| {f['frames_to_swap']:.0f} | {f['seconds_to_swap']:.1f} s |"
        )
    first = result["first draw"]
    print(
        f"\nA new planet program on the GL thread: ctx.program {first['build_ms']:.0f} ms; "
        f"the first frame drawing with it {first['first_frame_ms']:.0f} ms, the frames after "
        f"{first['later_frame_ms']:.0f} ms"
    )
    probe = result["probe"]
    if not probe.get("extension"):
        print("\nGL_KHR_parallel_shader_compile: not offered by this driver")
    elif probe.get("probed"):
        background = "no" if probe["complete_when_it_returned"] else "yes"
        print(
            f"\nGL_KHR_parallel_shader_compile offered; links in the background: {background} "
            f"(glLinkProgram of planet's program returned after {probe['link_call_ms']:.0f} ms, "
            f"complete after {probe['link_to_complete_ms']:.0f} ms)"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--size", type=parse_size, default=(640, 360))
    parser.add_argument("--at", type=float, default=58.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    result = measure(args.rounds, args.frames, args.size, args.at)
    if args.json:
        json.dump(result, sys.stdout, indent=2)
        print()
    else:
        print_table(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
