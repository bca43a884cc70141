"""Panel benchmark: frame time of the live window with the ImGui panel shown against hidden.

Runs the real WindowConfig in moderngl-window's `headless` window (EGL, no display needed) on
the bundled intro, paused at --time so every frame draws the same picture, and times each frame
(render + panel + glFinish), in wall time and in the process's CPU time (llvmpipe's threads
included: steadier than wall time on a busy machine). Shown: the docked panels around the view
(the intro rendered at the view's size, 930x524 in a 1280x720 window); hidden (F1): the view
alone, the whole window. Shown and hidden runs alternate in blocks so that machine noise hits
both alike. The default layout is used (a fresh config folder), not the person's. Prints
markdown table rows (median and interquartile range), or JSON with --json.
Run: python bench/bench_panel.py [--frames 120] [--size 1280x720] [--time 40] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time

from benchlib import parse_size

from sandbox.core.project import open_project
from sandbox.live.app import create_window

BLOCKS = 4  # alternating shown/hidden blocks per mode


def measure(frames: int, size: tuple[int, int], at: float) -> dict[str, dict[str, float]]:
    """Frame times in ms per mode ("panel shown", "panel hidden")."""
    os.environ["SANDBOX_AUDIO"] = "0"
    os.environ["SANDBOX_TIME"] = str(at)
    os.environ["XDG_CONFIG_HOME"] = tempfile.mkdtemp(prefix="bench-panel-")
    options = argparse.Namespace(preset=None, set=[], size=size)
    app = create_window(open_project(None), options, panel=True, window="headless")
    times: dict[str, list[float]] = {"panel shown": [], "panel hidden": []}
    cpu: dict[str, list[float]] = {mode: [] for mode in times}
    parts: dict[str, dict[str, list[float]]] = {m: {"build": [], "draw": []} for m in times}
    sizes: dict[str, tuple[int, int]] = {}
    last_parts = _time_panel_parts(app)
    draw = 0.0
    for _ in range(10):  # warm-up: bakes, shader compiles, ImGui's first layouts
        draw = _frame(app, draw)
    per_block = max(1, frames // BLOCKS)
    for _ in range(BLOCKS):
        for mode, visible in (("panel shown", True), ("panel hidden", False)):
            app.wb.panel_visible = visible
            _frame(app, draw)  # the first frame after a switch lays out again
            for _ in range(per_block):
                start, start_cpu = time.perf_counter(), time.process_time()
                draw = _frame(app, draw)
                times[mode].append((time.perf_counter() - start) * 1e3)
                cpu[mode].append((time.process_time() - start_cpu) * 1e3)
                for part, ms in last_parts.items():
                    parts[mode][part].append(ms)
            view = app.ui.view  # points; the headless window has one pixel per point
            sizes[mode] = (round(view.width), round(view.height))
    app.on_close()
    app.wnd.destroy()
    return {
        mode: {
            **_summary(values),
            "cpu_ms": statistics.median(cpu[mode]),
            **{f"{part}_ms": statistics.median(ms) for part, ms in parts[mode].items()},
            "view": sizes[mode],
        }
        for mode, values in times.items()
    }


def _time_panel_parts(app) -> dict[str, float]:
    """Wrap the panel's two steps: `build` (ImGui's frame, every panel) and `draw` (ImGui's
    draw data into the window, the intro's view included, up to glFinish; the intro's own GPU
    work is finished first, so it is not counted). Returns the dict the last frame fills."""
    ui, last = app.ui, {}
    begin, finish = ui.begin, ui.finish

    def timed_begin(*args, **kwargs):
        start = time.perf_counter()
        rect = begin(*args, **kwargs)
        last["build"] = (time.perf_counter() - start) * 1e3
        return rect

    def timed_finish(view) -> None:
        app.ctx.finish()
        start = time.perf_counter()
        finish(view)
        app.ctx.finish()
        last["draw"] = (time.perf_counter() - start) * 1e3

    ui.begin, ui.finish = timed_begin, timed_finish
    return last


def _frame(app, last: float) -> float:
    now = time.perf_counter()
    app.wnd.use()
    app.on_render(now, now - last if last else 1 / 60)
    app.ctx.finish()
    return now


def _summary(values: list[float]) -> dict[str, float]:
    q1, median, q3 = statistics.quantiles(values, n=4)
    return {"median_ms": median, "iqr_ms": q3 - q1, "min_ms": min(values), "frames": len(values)}


def main(argv: list[str] | None = None) -> int:
    """Parse arguments, measure, print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120, help="timed frames per mode")
    parser.add_argument("--size", default="1280x720", help="window size WxH")
    parser.add_argument("--time", type=float, default=40.0, help="intro time to hold")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    results = measure(args.frames, parse_size(args.size), args.time)
    if args.json:
        print(json.dumps({"window": "headless (EGL)", "size": args.size, **results}, indent=1))
        return 0
    head = f"| mode ({args.size}, headless EGL, t={args.time:g} s) | intro drawn at"
    columns = ("median_ms", "iqr_ms", "min_ms", "cpu_ms", "build_ms", "draw_ms")
    print(f"{head} | median ms | IQR ms | min ms | CPU ms | panel build ms | panel draw ms |")
    print("|---|---|---|---|---|---|---|---|")
    for mode, row in results.items():
        view = "x".join(map(str, row["view"]))
        numbers = " | ".join(f"{row[k]:.2f}" for k in columns)
        print(f"| {mode} | {view} | {numbers} |")
    shown, hidden = results["panel shown"], results["panel hidden"]
    difference = [f"{shown[k] - hidden[k]:+.2f}" if k != "iqr_ms" else "" for k in columns]
    print(f"| shown - hidden | | {' | '.join(difference)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
