"""Frame times over the whole intro, headless, and the hitches at scene changes and music start.

Plays the bundled intro frame by frame at a fixed step (as `sandbox render` does, without the
encoder), timing each frame from `engine.render` to `ctx.finish()`. Reports the median, p99 and
max and each scene's median, then the worst frame within ±0.5 s of every scene change and of
the music's first note, as a ratio to the intro's median and to the median of the frame's own
scene — the second tells a hitch from a scene that simply costs more to draw (the thesis's
intro dipped at those moments; the target is below 2).

    python bench/bench_intro.py [--size 1280x720] [--fps 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from benchlib import parse_size, percentile

from sandbox.core.project import open_project
from sandbox.engine.engine import Engine
from sandbox.engine.offline import frame_numbers
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen

WINDOW_S = 0.5


def measure(size: tuple[int, int], fps: int) -> dict:
    ctx = headless_context()
    engine = Engine(ctx, open_project())
    engine.load()
    engine.prewarm()  # as the window does
    target = Offscreen(ctx, size, samples=1)
    target.use()
    engine.render(0.0, size)  # bakes happen here, once, before the clock starts
    ctx.finish()
    times = [n / fps for n in frame_numbers(fps, 0.0, engine.duration)]
    costs = []
    for t in times:
        started = time.perf_counter()
        engine.render(t, size)
        ctx.finish()
        costs.append((time.perf_counter() - started) * 1000)
    median = statistics.median(costs)
    timeline = engine.timeline
    scene_of = [timeline.scene_index(t) for t in times]
    scene_median = {
        k: statistics.median(c for c, i in zip(costs, scene_of, strict=True) if i == k)
        for k in set(scene_of)
    }
    marks = {f"scene {s.name} @ {s.start:.1f} s": s.start for s in timeline.scenes[1:]}
    if engine.song is not None:
        marks[f"music starts @ {engine.song.first_note_s:.1f} s"] = engine.song.first_note_s
    hitches = {}
    for label, at in marks.items():
        near = [(c, k) for t, c, k in zip(times, costs, scene_of, strict=True)
                if abs(t - at) <= WINDOW_S]  # fmt: skip
        hitches[label] = {
            "vs_intro_median": max(c for c, _ in near) / median,
            "vs_scene_median": max(c / scene_median[k] for c, k in near),
        }
    return {
        "renderer": renderer_name(ctx),
        "size": f"{size[0]}x{size[1]}",
        "frames": len(costs),
        "median_ms": median,
        "p99_ms": percentile(costs, 0.99),
        "max_ms": max(costs),
        "scene_median_ms": {timeline.scenes[k].name: v for k, v in sorted(scene_median.items())},
        "hitch_ratio": hitches,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--fps", type=int, default=10)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    result = measure(parse_size(args.size), args.fps)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"renderer: {result['renderer']}, {result['frames']} frames at {result['size']}")
    print("| median | p99 | max |")
    print("|---:|---:|---:|")
    print(
        f"| {result['median_ms']:.1f} ms | {result['p99_ms']:.1f} ms | {result['max_ms']:.1f} ms |"
    )
    print()
    print("| scene | median frame |")
    print("|---|---:|")
    for name, value in result["scene_median_ms"].items():
        print(f"| {name} | {value:.1f} ms |")
    print()
    print("| moment | worst frame within ±0.5 s / intro median | / its scene's median |")
    print("|---|---:|---:|")
    for label, ratio in result["hitch_ratio"].items():
        print(f"| {label} | {ratio['vs_intro_median']:.2f} | {ratio['vs_scene_median']:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
