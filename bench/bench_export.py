"""Offline render speed (720p and 1080p, headless) and export time.

Renders `--frames` frames of the bundled intro through `EngineFrames` at each size and reports
frames/s for drawing + readback alone, for the H.264 video writer, and for the PNG writer; then
times `sandbox export`'s writing (the player's data and the JSON, the project loaded once),
median of `--repeat` runs. (The budget is a
real release build now: bench_release.py times it.)

    python bench/bench_export.py [--frames 30] [--repeat 20] [--sizes 1280x720,1920x1080] [--json]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from benchlib import median_seconds, parse_size

from sandbox.core.project import open_project
from sandbox.engine.engine import Engine
from sandbox.engine.offline import EngineFrames, render_video, write_png_sequence
from sandbox.gl.context import headless_context, renderer_name
from sandbox.release.export import write_export
from sandbox.release.inputs import load_inputs

START = 20.0  # mid-intro: ships and planets on screen


def _fps(frames: int, seconds: float) -> float:
    return frames / seconds if seconds > 0 else float("inf")


def bench_render(engine: Engine, size: tuple[int, int], frames: int, fps: int) -> dict:
    source = EngineFrames(engine, size)
    source.render(START)  # bakes and first-use compiles are not what is measured
    end = START + frames / fps
    with tempfile.TemporaryDirectory() as temp:
        started = time.perf_counter()
        for i in range(frames):
            source.render(START + i / fps)
        draw = time.perf_counter() - started
        started = time.perf_counter()
        render_video(source, Path(temp) / "bench.mp4", fps, START, end, None, progress=False)
        video = time.perf_counter() - started
        started = time.perf_counter()
        write_png_sequence(source, Path(temp) / "png", fps, START, end, progress=False)
        png = time.perf_counter() - started
    source.release()
    return {
        "size": f"{size[0]}x{size[1]}",
        "draw_readback_fps": round(_fps(frames, draw), 1),
        "video_fps": round(_fps(frames, video), 1),
        "png_fps": round(_fps(frames, png), 1),
    }


def _median_ms(function, repeat: int) -> float:
    return round(median_seconds(function, repeat) * 1000, 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--fps", type=int, default=60)
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--sizes", default="1280x720,1920x1080")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    ctx = headless_context()
    project = open_project()
    engine = Engine(ctx, project)
    engine.load()
    sizes = [parse_size(s) for s in args.sizes.split(",")]
    results = {"renderer": renderer_name(ctx), "frames": args.frames, "render": []}
    for size in sizes:
        results["render"].append(bench_render(engine, size, args.frames, args.fps))

    inputs = load_inputs(None)
    with tempfile.TemporaryDirectory() as temp:
        results["export_ms"] = _median_ms(lambda: write_export(inputs, Path(temp)), args.repeat)
    results["events"], results["params"] = len(inputs.export.events), len(inputs.export.params)
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"renderer: {results['renderer']}, {args.frames} frames per size")
    for row in results["render"]:
        print(f"  {row['size']:>9}: draw+readback {row['draw_readback_fps']:7.1f} fps   "
              f"H.264 {row['video_fps']:6.1f} fps   PNG {row['png_fps']:6.1f} fps")  # fmt: skip
    print(f"export ({results['params']} params, {results['events']} events): "
          f"{results['export_ms']} ms")  # fmt: skip


if __name__ == "__main__":
    main()
