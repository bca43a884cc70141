"""What the particle effects cost: frame time with each kind on and off, side by side in one run.

1. Frames of the bundled intro where each effect shows (lift-off dust, exhaust trails, the
   missiles, the explosion), drawn by the engine with every particle kind on, with only the
   kind in question off (its intensity 0: not drawn at all), and with all kinds off; each
   frame waits for the GPU (`ctx.finish()`).
2. Cost per ship: a 10,000-ship fleet (bench_fleet.py's grid, ship meshes at their smallest
   so that the particles' share shows) with no particles, with exhaust, and with exhaust plus
   missiles; the extra time divided by the ship count.
The configurations take turns frame by frame (medians), so a busy machine slows all alike.

    python bench/bench_effects.py [--frames 10] [--size 1280x720] [--ships 10000] [--json]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import replace

from bench_fleet import fleet_world
from benchlib import interleaved, parse_size

from sandbox.core.params import Registry
from sandbox.core.project import open_project
from sandbox.engine.engine import Engine
from sandbox.gl.context import headless_context, release_framebuffer, renderer_name
from sandbox.gl.offscreen import Offscreen
from sandbox.render.particles import KINDS
from sandbox.render.scene import SceneRenderer
from sandbox.timeline.state import LaunchState

# (time, what shows, the kinds that make it)
MOMENTS = (
    (11.5, "lift-off dust + exhaust", ("dust", "exhaust")),
    (30.0, "exhaust trails, 120 ships", ("exhaust",)),
    (58.6, "missiles + exhaust, 160 ships", ("missiles", "exhaust")),
    (60.5, "explosion: debris, shockwave, flash", ("debris", "shockwave", "flash")),
)


def set_kinds(registry: Registry, defaults: dict[str, float], on: set[str]) -> None:
    for kind in KINDS:
        key = f"{kind.name}.intensity"
        registry.set(key, defaults[key] if kind.name in on else 0.0)


def bench_intro(frames: int, size: tuple[int, int]) -> tuple[list[dict], str]:
    ctx = headless_context()
    engine = Engine(ctx, open_project(None))
    engine.load()
    target = Offscreen(ctx, size)
    registry = engine.registry
    defaults = {f"{k.name}.intensity": float(registry.values[f"{k.name}.intensity"]) for k in KINDS}
    every = {k.name for k in KINDS}
    rows = []
    for t, label, kinds in MOMENTS:

        def frame(on: set[str], t: float = t) -> Callable[[], None]:
            def draw() -> None:
                set_kinds(registry, defaults, on)
                target.use()
                engine.render(t, size)
                ctx.finish()

            return draw

        configs = {"all on": frame(every), "all off": frame(set())}
        configs.update({f"{k} off": frame(every - {k}) for k in kinds})
        row: dict = {"time": t, "shows": label, **interleaved(configs, frames)}
        set_kinds(registry, defaults, every)
        engine.render(t, size)
        row["particles"] = engine.renderer.particles.particles
        rows.append(row)
    gpu = renderer_name(ctx)
    target.release()
    engine.release()
    ctx.release()
    return rows, gpu


def bench_ships(count: int, frames: int, size: tuple[int, int]) -> dict[str, float]:
    ctx = headless_context()
    fbo = ctx.framebuffer([ctx.renderbuffer(size)], ctx.depth_renderbuffer(size))
    fbo.use()
    renderer = SceneRenderer(ctx, open_project(), Registry(), {})
    registry = renderer.registry
    registry.set("ships.sides", 1)  # small ship meshes: the particles' share shows
    registry.set("ships.rings", 1)
    renderer.reload_all()
    flying = fleet_world(count)
    fleet = flying.objects["fleet"]
    launching = replace(
        flying, objects={"fleet": replace(fleet, launch=LaunchState(0.6, (0, 0, 0), 0.3))}
    )
    exhaust = float(registry.values["exhaust.intensity"])
    calls = {}

    def frame(name: str, world, exhaust_on: bool) -> Callable[[], None]:
        def draw() -> None:
            registry.set("exhaust.intensity", exhaust if exhaust_on else 0.0)
            renderer.render(world, size)
            ctx.finish()
            calls[f"{name} calls"] = renderer.draw_calls

        return draw

    configs = {
        "ships only": frame("ships only", flying, False),
        "+ exhaust": frame("+ exhaust", flying, True),
        "+ exhaust + missiles": frame("+ exhaust + missiles", launching, True),
    }
    timings = {**interleaved(configs, frames), **calls}
    renderer.release()
    release_framebuffer(ctx, fbo)
    ctx.release()
    return timings


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--ships", type=int, default=10_000)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    size = parse_size(args.size)
    rows, gpu = bench_intro(args.frames, size)
    ships = bench_ships(args.ships, args.frames, size)
    if args.json:
        print(json.dumps({"gpu": gpu, "intro": rows, "ships": ships}, indent=2))
        return
    print(f"GPU: {gpu}, {size[0]}x{size[1]}, median of {args.frames} frames (ms, GPU waited for)")
    print()
    print("| t (s) | shows | particles | all on | all off | each kind off |")
    print("|---:|---|---:|---:|---:|---|")
    for row in rows:
        each = ", ".join(
            f"{k} {v:.1f}" for k, v in row.items() if k.endswith(" off") and k != "all off"
        )
        print(f"| {row['time']:g} | {row['shows']} | {row['particles']:,} | {row['all on']:.1f} | "
              f"{row['all off']:.1f} | {each} |")  # fmt: skip
    print()
    base = ships["ships only"]
    print(f"{args.ships:,} ships (four seeds):")
    print("| frame | draw calls | ms | extra per ship (µs) |")
    print("|---|---:|---:|---:|")
    for name in ("ships only", "+ exhaust", "+ exhaust + missiles"):
        extra = (ships[name] - base) * 1e3 / args.ships
        print(f"| {name} | {ships[name + ' calls']} | {ships[name]:.1f} | {extra:.2f} |")


if __name__ == "__main__":
    main()
