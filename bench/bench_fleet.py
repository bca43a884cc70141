"""Instanced fleet frame time: SceneRenderer against a bare moderngl loop, same buffers and shaders.

For 10, 1,000 and 10,000 ships (four ship seeds, so four draw calls) at 1280x720, both loops
clear, draw every ship and wait for the GPU (`ctx.finish()`); the renderer also turns the
WorldState into instance matrices, as it does in every frame. The bare loop reuses the
renderer's own programs, VAOs and instance data, uploads that data each frame and draws it.
The ratio renderer / bare is our overhead (target <= 1.1).

    python bench/bench_fleet.py [--frames 20] [--counts 10,1000,10000] [--size 1280x720] [--json]
"""

from __future__ import annotations

import argparse
import json

import moderngl
from benchlib import median_seconds, parse_size

from sandbox.core.params import Registry
from sandbox.core.project import open_project
from sandbox.gl.context import headless_context, release_framebuffer, renderer_name
from sandbox.render.fleets import INSTANCE_LAYOUT, group_by_seed
from sandbox.render.scene import SceneRenderer
from sandbox.timeline.state import (
    CameraState,
    FleetState,
    FormationState,
    LiftState,
    SceneRef,
    SunState,
    WorldState,
)

SEEDS = (11, 23, 37, 41)


def fleet_world(count: int) -> WorldState:
    """A grid fleet filling the view, ship size 0.3, no sun or sky (fleets only)."""
    spacing = 0.5
    side = count**0.5 * spacing
    fleet = FleetState(
        id="fleet", type="fleet", position=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0),
        scale=0.1, opacity=1.0, visible=True, seeds=SEEDS, count=count,
        formation=FormationState("grid", spacing), lift=LiftState(None), seed=1, jitter=0.0,
        tilt_jitter=0.0, wobble=0.0, time=0.0,
    )  # fmt: skip
    camera = CameraState((0.0, side * 0.6 + 1.0, side * 0.6 + 2.0), (0, 0, 0), (0, 1, 0), 60.0)
    return WorldState(
        time=0.0, scene=SceneRef(0, "bench", 0.0, 1.0), camera=camera,
        sun=SunState((0.3, 1.0, 0.4), 400.0, 20.0, 0.0), music_start=None,
        objects={"fleet": fleet},
    )  # fmt: skip


def bench(count: int, frames: int, size: tuple[int, int]) -> dict[str, float]:
    ctx = headless_context()
    fbo = ctx.framebuffer([ctx.renderbuffer(size)], ctx.depth_renderbuffer(size))
    fbo.use()
    renderer = SceneRenderer(ctx, open_project(), Registry(), {})
    renderer.reload_all()
    world = fleet_world(count)

    def ours() -> None:
        renderer.render(world, size)
        ctx.finish()

    ours_s = median_seconds(ours, frames, warmup=True)

    # The bare loop: the same program, VAOs, instance buffers and uniforms, no renderer code.
    fleets = renderer.fleets
    frame = renderer.frame(world, size, None)
    groups = group_by_seed([world.objects["fleet"]], world.objects)
    program, key, generation, _ = renderer.programs.use("ship")
    batches = [(fleets.batch(seed), data) for seed, data in groups.items()]
    vaos = [
        (b.mesh.vao(key, generation, program, [(b.instances.buffer, *INSTANCE_LAYOUT)]), b, d)
        for b, d in batches
    ]
    fleets.draw_groups(frame, groups)  # sets the uniforms once, as the renderer does

    def bare() -> None:
        ctx.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        for vao, batch, data in vaos:
            batch.instances.buffer.write(data)
            vao.render(instances=len(data))
        ctx.finish()

    bare_s = median_seconds(bare, frames, warmup=True)
    calls = renderer.draw_calls
    renderer.release()
    release_framebuffer(ctx, fbo)
    gpu = renderer_name(ctx)
    ctx.release()
    return {
        "ships": count,
        "draw_calls": calls,
        "renderer_ms": ours_s * 1e3,
        "bare_ms": bare_s * 1e3,
        "ratio": ours_s / bare_s,
        "gpu": gpu,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--counts", default="10,1000,10000")
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    rows = [bench(int(c), args.frames, (width, height)) for c in args.counts.split(",")]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"GPU: {rows[0]['gpu']}, {width}x{height}, median of {args.frames} frames")
    print("| ships | draw calls | renderer ms | bare moderngl ms | ratio |")
    print("|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['ships']} | {r['draw_calls']} | {r['renderer_ms']:.2f} | {r['bare_ms']:.2f} "
            f"| {r['ratio']:.3f} |"
        )


if __name__ == "__main__":
    main()
