"""Panel benchmark: frame time of the live window with the ImGui panel shown against hidden.

Runs the real WindowConfig in moderngl-window's `headless` window (EGL, no display needed) on
the bundled intro, paused at --time so every frame draws the same picture, and times each frame
(render + panel + glFinish). Shown and hidden runs alternate in blocks so that machine noise hits
both alike. Prints markdown table rows (median and interquartile range), or JSON with --json.
Run: python bench/bench_panel.py [--frames 120] [--size 1280x720] [--time 40] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from benchlib import parse_size

from sandbox.app import create_window
from sandbox.project import open_project

BLOCKS = 4  # alternating shown/hidden blocks per mode


def measure(frames: int, size: tuple[int, int], at: float) -> dict[str, dict[str, float]]:
    """Frame times in ms per mode ("panel shown", "panel hidden")."""
    os.environ["SANDBOX_AUDIO"] = "0"
    os.environ["SANDBOX_TIME"] = str(at)
    options = argparse.Namespace(preset=None, set=[], size=size)
    app = create_window(open_project(None), options, panel=True, window="headless")
    times: dict[str, list[float]] = {"panel shown": [], "panel hidden": []}
    draw = 0.0
    for _ in range(10):  # warm-up: bakes, shader compiles, ImGui's first layouts
        draw = _frame(app, draw)
    per_block = max(1, frames // BLOCKS)
    for _ in range(BLOCKS):
        for mode, visible in (("panel shown", True), ("panel hidden", False)):
            app.wb.panel_visible = visible
            _frame(app, draw)  # the first frame after a switch lays out again
            for _ in range(per_block):
                start = time.perf_counter()
                draw = _frame(app, draw)
                times[mode].append((time.perf_counter() - start) * 1e3)
    app.on_close()
    app.wnd.destroy()
    return {mode: _summary(values) for mode, values in times.items()}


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
    print(f"| mode ({args.size}, headless EGL, t={args.time:g} s) | median ms | IQR ms | min ms |")
    print("|---|---|---|---|")
    for mode, row in results.items():
        print(f"| {mode} | {row['median_ms']:.2f} | {row['iqr_ms']:.2f} | {row['min_ms']:.2f} |")
    shown, hidden = results["panel shown"]["median_ms"], results["panel hidden"]["median_ms"]
    print(f"| panel cost | {shown - hidden:+.2f} | | |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
