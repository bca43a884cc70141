"""What the lens flare and the shadows cost: frame time with each on and off, side by side.

Frames of the bundled intro where they show (the sunrise, ships rising past the sun, Mars with
its fleets, deep space towards the sun, Earth), drawn by the engine with both effects on, with
the flare off (`flare.glare` and `flare.ghost_strength` 0: not drawn, no depth copy), with the
shadows off (`shadows.strength` 0: no shadow pass), with both off, and with the shadow map at
half and double its resolution; each frame waits for the GPU (`ctx.finish()`). The
configurations take turns frame by frame (medians), so a busy machine slows all alike. The
last column is the GPU time of the passes themselves (the renderer's timer sections "shadows"
and "flare", where the driver has timer queries).

    python bench/bench_effects_lighting.py [--frames 10] [--size 1280x720] [--json]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable

from benchlib import interleaved, parse_size

from sandbox.core.project import open_project
from sandbox.engine.engine import Engine
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen

MOMENTS = (
    (5.0, "sunrise: flare, ship shadows on Mars"),
    (12.0, "ships rising past the sun"),
    (30.0, "Mars and its fleets"),
    (44.0, "deep space towards the sun"),
    (62.0, "Earth and the ring of ships"),
)
FLARE_OFF = {"flare.glare": 0.0, "flare.ghost_strength": 0.0}
SHADOWS_OFF = {"shadows.strength": 0.0}


def bench(frames: int, size: tuple[int, int]) -> tuple[list[dict], str]:
    ctx = headless_context()
    engine = Engine(ctx, open_project(None))
    engine.load()
    target = Offscreen(ctx, size)
    registry = engine.registry
    defaults = {key: registry.values[key] for key in (*FLARE_OFF, *SHADOWS_OFF)}
    resolution = int(registry.values["shadows.resolution"])
    configs_of = {
        "both on": {},
        "flare off": FLARE_OFF,
        "shadows off": SHADOWS_OFF,
        "both off": {**FLARE_OFF, **SHADOWS_OFF},
        f"map {resolution // 2}": {"shadows.resolution": resolution // 2},
        f"map {resolution * 2}": {"shadows.resolution": resolution * 2},
    }
    defaults["shadows.resolution"] = resolution
    rows = []
    for t, label in MOMENTS:

        def frame(values: dict, t: float = t) -> Callable[[], None]:
            def draw() -> None:
                for key, value in {**defaults, **values}.items():
                    registry.set(key, value)
                target.use()
                engine.render(t, size)
                ctx.finish()

            return draw

        configs = {name: frame(values) for name, values in configs_of.items()}
        row: dict = {"time": t, "shows": label, **interleaved(configs, frames)}
        configs["both on"]()
        for _ in range(4):  # timer results arrive a few frames late
            configs["both on"]()
        latest = engine.renderer.timer.latest
        sections = {s.name: s.gpu_ms for s in latest.sections} if latest else {}
        row["gpu shadows"] = sections.get("shadows")
        row["gpu flare"] = sections.get("flare")
        rows.append(row)
    gpu = renderer_name(ctx)
    target.release()
    engine.release()
    ctx.release()
    return rows, gpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    size = parse_size(args.size)
    rows, gpu = bench(args.frames, size)
    if args.json:
        print(json.dumps({"gpu": gpu, "rows": rows}, indent=2))
        return
    print(f"GPU: {gpu}, {size[0]}x{size[1]}, median of {args.frames} frames (ms, GPU waited for)")
    print()
    names = [k for k in rows[0] if k not in ("time", "shows", "gpu shadows", "gpu flare")]
    print("| t (s) | shows | " + " | ".join(names) + " | GPU ms: shadows, flare |")
    print("|---:|---|" + "---:|" * len(names) + "---|")
    for row in rows:
        gpu_ms = ", ".join("n/a" if row[k] is None else f"{row[k]:.2f}"
                           for k in ("gpu shadows", "gpu flare"))  # fmt: skip
        cells = " | ".join(f"{row[n]:.1f}" for n in names)
        print(f"| {row['time']:g} | {row['shows']} | {cells} | {gpu_ms} |")


if __name__ == "__main__":
    main()
