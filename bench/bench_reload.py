"""Save-to-frame latency: a shader file written → the first frame drawn with the new program.

Headless (EGL), on a copy of the bundled project: each save rewrites `shaders/textures/earth.glsl`
(60 lines, two includes: lib/noise.glsl and lib/shape.glsl) with a changed constant; a loop
polls the watcher like the window's frame loop (every 2 ms), routes the change through the
engine, re-bakes, draws a 640×360 frame and waits for the GPU (`ctx.finish()`). The latency
includes the watcher's debounce, the compile, the bake of the Earth texture and the frame.

    python bench/bench_reload.py [--saves 50] [--resolution 256] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from sandbox.engine import Engine
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen
from sandbox.project import new_project
from sandbox.watch import ChangeWatcher

SIZE = (640, 360)


def measure(saves: int, resolution: int) -> dict:
    """Latencies (ms) of `saves` saves at Earth texture width `resolution`."""
    with tempfile.TemporaryDirectory() as temp:
        project = new_project(Path(temp) / "intro")
        ctx = headless_context()
        engine = Engine(ctx, project, overrides=[f"earth.resolution={resolution}"])
        engine.load()
        target = Offscreen(ctx, SIZE, samples=1)
        target.use()
        engine.render(30.0, SIZE)
        shader = project.shaders / "textures" / "earth.glsl"
        original = shader.read_text()
        marker = "void main"
        assert marker in original
        latencies: list[float] = []
        with ChangeWatcher(project.watched_folders()) as watcher:
            for index in range(saves + 2):  # the first two warm up
                text = original.replace(marker, f"const float BENCH_SAVE = {index}.0;\n{marker}")
                started = time.perf_counter()
                shader.write_text(text)
                while not (changed := watcher.poll()):
                    time.sleep(0.002)
                engine.files_changed(changed)
                target.use()
                stats = engine.render(30.0, SIZE)
                ctx.finish()
                elapsed = (time.perf_counter() - started) * 1000
                if "earth" not in stats.bakes:
                    raise RuntimeError(f"save {index} did not re-bake earth: {stats.bakes}")
                if index >= 2:
                    latencies.append(elapsed)
                time.sleep(0.05)  # a person does not save twice within a frame
        renderer = renderer_name(ctx)
    latencies.sort()
    return {
        "renderer": renderer,
        "resolution": resolution,
        "saves": saves,
        "median_ms": statistics.median(latencies),
        "p95_ms": latencies[max(0, round(0.95 * len(latencies)) - 1)],
        "min_ms": latencies[0],
        "max_ms": latencies[-1],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--saves", type=int, default=50)
    parser.add_argument("--resolution", type=int, action="append")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    results = [measure(args.saves, r) for r in (args.resolution or [256, 1024])]
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    print(f"renderer: {results[0]['renderer']}")
    print("| earth texture | saves | median | p95 | min | max |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in results:
        print(
            f"| {r['resolution']}×{r['resolution'] // 2} | {r['saves']} | {r['median_ms']:.1f} ms"
            f" | {r['p95_ms']:.1f} ms | {r['min_ms']:.1f} ms | {r['max_ms']:.1f} ms |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
