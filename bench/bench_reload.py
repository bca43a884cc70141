"""Save-to-frame latency: a shader file written → the first frame drawn with the new program.

Headless (EGL), on a copy of the bundled project: each save rewrites a bake pass — by default
`shaders/textures/earth.glsl` (60 lines, two includes: lib/noise.glsl and lib/shape.glsl, four
fBm calls) and `sun.glsl` (40 lines, two includes, no noise) — with a changed constant; a loop
polls the watcher like the window's frame loop (every 2 ms), routes the change through the
engine, re-bakes, draws a frame and waits for the GPU (`ctx.finish()`). The latency includes
the watcher's report, the compile, the bake of the Earth texture and the frame; each part is
reported, with the cost of the same frame when nothing changed as the baseline.

The floor, measured in the same run right after each save: bare moderngl builds one program
from the same expanded source (with its own new stamp, so no cache serves it), sets the same
uniforms, draws it once into a target of the pass's size and format, and waits (`finish`). The
ratio is save → new frame over (floor + baseline frame), medians.

    python bench/bench_reload.py [--saves 50] [--shader earth] [--resolution 256] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import moderngl
from benchlib import parse_size, percentile

from sandbox.core.project import new_project
from sandbox.engine.engine import Engine
from sandbox.files.watch import ChangeWatcher
from sandbox.gl.context import headless_context, release_framebuffer, renderer_name
from sandbox.gl.offscreen import Offscreen
from sandbox.gl.source import expand
from sandbox.gl.textures import FORMATS, fullscreen_quad
from sandbox.render.bake import VERTEX_SHADER


def measure(
    saves: int, resolution: int, size: tuple[int, int], name: str = "earth", at: float = 45.0
) -> dict:
    """Latencies (ms) of `saves` saves of bake pass `name` at texture width `resolution`,
    split into parts, and the cost of the same frame (intro time `at`) with nothing changed."""
    with tempfile.TemporaryDirectory() as temp:
        project = new_project(Path(temp) / "intro")
        ctx = headless_context()
        engine = Engine(ctx, project, overrides=[f"{name}.resolution={resolution}"])
        engine.load()
        target = Offscreen(ctx, size, samples=1)
        target.use()
        engine.render(at, size)
        shader = project.shaders / "textures" / f"{name}.glsl"
        original = shader.read_text()
        marker = "void main"
        keys = ("total", "detect", "route", "draw", "floor")
        parts: dict[str, list[float]] = {k: [] for k in keys}
        floor = BareBuild(ctx, engine, name)
        baseline: list[float] = []
        with ChangeWatcher(project.watched_folders()) as watcher:
            for index in range(saves + 2):  # the first two warm up
                # A text never compiled before (the nanosecond stamp), so no driver shader
                # cache can serve it: every save pays the full compile, as a real edit does.
                stamp = f"const float BENCH_SAVE = {index}.0; // {time.time_ns()}"
                text = original.replace(marker, f"{stamp}\n{marker}")
                started = time.perf_counter()
                shader.write_text(text)
                while not (changed := watcher.poll()):
                    time.sleep(0.002)  # a frame loop polls once a frame; 2 ms is a fast one
                detected = time.perf_counter()
                engine.files_changed(changed)
                routed = time.perf_counter()
                target.use()
                stats = engine.render(at, size)
                ctx.finish()
                drawn = time.perf_counter()
                if name not in stats.bakes:
                    raise RuntimeError(f"save {index} did not re-bake {name}: {stats.bakes}")
                # The same frame again, nothing changed: what any frame costs here.
                engine.render(at, size)
                ctx.finish()
                plain = time.perf_counter()
                floor_ms = floor.build_and_draw(stamp, f"{stamp} {time.time_ns()}") * 1000
                if index >= 2:
                    parts["floor"].append(floor_ms)
                    parts["total"].append((drawn - started) * 1000)
                    parts["detect"].append((detected - started) * 1000)
                    parts["route"].append((routed - detected) * 1000)
                    parts["draw"].append((drawn - routed) * 1000)
                    baseline.append((plain - drawn) * 1000)
                time.sleep(0.05)  # a person does not save twice within a frame
        floor.release()
        renderer = renderer_name(ctx)
    result = {"renderer": renderer, "pass": name, "resolution": resolution, "size": size}
    result["ratio"] = statistics.median(parts["total"]) / (
        statistics.median(parts["floor"]) + statistics.median(baseline)
    )
    for name, values in {**parts, "plain frame": baseline}.items():
        result[name] = {
            "median_ms": statistics.median(values),
            "p95_ms": percentile(values, 0.95),
            "min_ms": min(values),
            "max_ms": max(values),
        }
    return result


class BareBuild:
    """The driver's floor for a save of bake pass `name`: bare moderngl, one program, one draw
    with the pass's uniform values into a target of its size and format, finish."""

    def __init__(self, ctx: moderngl.Context, engine: Engine, name: str):
        self.ctx = ctx
        project = engine.project
        self.vertex = expand(project.shaders / VERTEX_SHADER, project.root).text
        self.path = project.shaders / "textures" / f"{name}.glsl"
        self.root = project.root
        size = engine.bakes.size_of(name)
        dtype = FORMATS[engine.bakes.info(name).format]
        self.target = ctx.framebuffer([ctx.texture(size, 4, dtype=dtype)])
        self.quad = fullscreen_quad(ctx)
        self.uniforms: dict[str, object] = {"u_resolution": size}
        for spec in engine.registry:
            if spec.group == name and spec.uniform:
                self.uniforms[spec.uniform] = engine.registry.values[spec.id]
        self.uniforms.update({level: 0.5 for level in engine.bakes.info(name).levels})

    def build_and_draw(self, stamp: str, new_stamp: str) -> float:
        """Seconds to build the pass file as saved, its `stamp` line made `new_stamp` (a text
        never compiled before), and draw it once."""
        fragment = expand(self.path, self.root).text.replace(stamp, new_stamp)
        started = time.perf_counter()
        program = self.ctx.program(vertex_shader=self.vertex, fragment_shader=fragment)
        for uniform, value in self.uniforms.items():
            member = program.get(uniform, None)
            if isinstance(member, moderngl.Uniform):
                member.value = value
        vao = self.ctx.vertex_array(program, [(self.quad, "2f", "in_position")])
        self.target.use()
        vao.render(moderngl.TRIANGLE_STRIP)
        self.ctx.finish()
        seconds = time.perf_counter() - started
        vao.release()
        program.release()
        return seconds

    def release(self) -> None:
        release_framebuffer(self.ctx, self.target)
        self.quad.release()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--saves", type=int, default=50)
    parser.add_argument("--resolution", type=int, default=256, help="texture width (256)")
    parser.add_argument(
        "--shader", action="append", help="bake pass to save (repeatable; earth and sun)"
    )
    parser.add_argument("--size", default="320x180", help="frame size WxH (320x180)")
    parser.add_argument(
        "--time", type=float, default=45.0, help="intro time drawn (45: deep space)"
    )
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    frame = parse_size(args.size)
    names = args.shader or ["earth", "sun"]
    results = [measure(args.saves, args.resolution, frame, name, args.time) for name in names]
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    print(
        f"renderer: {results[0]['renderer']}; frame {frame[0]}×{frame[1]} at t = {args.time:g} s,"
        f" {args.saves} saves"
    )
    print()
    print("| saved pass | part | median | p95 | min | max |")
    print("|---|---|---:|---:|---:|---:|")
    labels = {
        "total": "**save → new frame**",
        "detect": "write → watcher reports",
        "route": "route to what reads the file",
        "draw": "compile + bake + frame + finish",
        "plain frame": "baseline: same frame, no change",
        "floor": "floor: bare moderngl, one program, one draw, finish",
    }
    for r in results:
        texture = f"{r['pass']}.glsl at {r['resolution']} wide"
        for key, label in labels.items():
            m = r[key]
            print(
                f"| {texture} | {label} | {m['median_ms']:.1f} ms | {m['p95_ms']:.1f} ms"
                f" | {m['min_ms']:.1f} ms | {m['max_ms']:.1f} ms |"
            )
    print()
    for r in results:
        print(f"{r['pass']}.glsl: save → new frame / (floor + baseline) = {r['ratio']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
