"""Save-to-frame latency: a shader file written → the first frame drawn with the new program.

Headless (EGL), on a copy of the bundled project: each save rewrites a bake pass — by default
`shaders/textures/earth.glsl` (60 lines, two includes: lib/noise.glsl and lib/shape.glsl, four
fBm calls) and `sun.glsl` (40 lines, two includes, no noise) — with a changed constant; a loop
polls the watcher like the window's frame loop (every 2 ms), routes the change through the
engine, re-bakes, draws a frame and waits for the GPU (`ctx.finish()`). The latency includes
the watcher's debounce, the compile, the bake of the Earth texture and the frame; each part is
reported, with the cost of the same frame when nothing changed as the baseline.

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

from benchlib import parse_size, percentile

from sandbox.engine import Engine
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen
from sandbox.project import new_project
from sandbox.watch import ChangeWatcher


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
        parts: dict[str, list[float]] = {k: [] for k in ("total", "detect", "route", "draw")}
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
                if index >= 2:
                    parts["total"].append((drawn - started) * 1000)
                    parts["detect"].append((detected - started) * 1000)
                    parts["route"].append((routed - detected) * 1000)
                    parts["draw"].append((drawn - routed) * 1000)
                    baseline.append((plain - drawn) * 1000)
                time.sleep(0.05)  # a person does not save twice within a frame
        renderer = renderer_name(ctx)
    result = {"renderer": renderer, "pass": name, "resolution": resolution, "size": size}
    for name, values in {**parts, "plain frame": baseline}.items():
        result[name] = {
            "median_ms": statistics.median(values),
            "p95_ms": percentile(values, 0.95),
            "min_ms": min(values),
            "max_ms": max(values),
        }
    return result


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
        "route": "route + compile",
        "draw": "bake + frame + finish",
        "plain frame": "baseline: same frame, no change",
    }
    for r in results:
        texture = f"{r['pass']}.glsl at {r['resolution']} wide"
        for key, label in labels.items():
            m = r[key]
            print(
                f"| {texture} | {label} | {m['median_ms']:.1f} ms | {m['p95_ms']:.1f} ms"
                f" | {m['min_ms']:.1f} ms | {m['max_ms']:.1f} ms |"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
