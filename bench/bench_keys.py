"""What keys cost: a frame of the bundled intro with 50 animated parameters against the same
intro with none, in the sandbox (`Engine.render`) and in the C player (`calendar_evaluate`,
which applies the keys, + `scene_renderer_draw`, the frame driver of bench_player_frames.py);
the keys' evaluation alone; and one step of a drag on an animated slider (the key at the
playhead rewritten in its scene file and the timeline rebuilt).

The 50 parameters are the first 50 uniform float, vector and colour parameters by id, each
with two keys in every scene (eight in all) holding its tuned value, so both projects draw
the same pictures. The two sides of each pair take turns, so a busy machine slows them alike.

    python bench/bench_keys.py [--repeats 5] [--size 480x270]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

from bench_player_frames import TIMES, build_driver, player_seconds
from bench_timeline_edit import TimelineOnly
from benchlib import median_seconds, parse_size

from sandbox.core.project import new_project, open_project
from sandbox.engine.engine import Engine
from sandbox.files.key_edit import NewKey, remove_keys, set_key
from sandbox.files.scenes import scene_files
from sandbox.gl.context import headless_context
from sandbox.gl.offscreen import Offscreen
from sandbox.live.clock import Clock
from sandbox.live.key_editor import components
from sandbox.live.timeline_editor import EventKey
from sandbox.live.workbench import Workbench
from sandbox.release.compile import CODE_FLAGS, PLAYER_DIR, WARNINGS, find_gcc
from sandbox.release.inputs import load_inputs

ANIMATED = 50
BUNDLED_KEYS = ("grade.exposure", "nebula.density", "bloom.intensity")


def projects(folder: Path) -> tuple[Path, Path, list]:
    """(the intro without keys, the same with 50 animated parameters, their specs)."""
    plain = new_project(folder / "plain")
    keyed = new_project(folder / "keyed")
    ctx = headless_context()
    engine = Engine(ctx, plain)
    engine.load()
    tempo = engine.song.tempo_map
    specs = [
        s
        for s in engine.registry
        if s.kind == "uniform" and s.type in ("float", "vec2", "vec3", "vec4", "color")
    ][:ANIMATED]
    values = {s.id: engine.registry.get(s.id) for s in specs}
    engine.release()
    ctx.release()
    for project in (plain, keyed):
        for path in scene_files(project.scenes):
            text = path.read_text()
            for param_id in BUNDLED_KEYS:
                text = remove_keys(text, path, param_id, None, tempo).text
            path.write_text(text)
    for path in scene_files(keyed.scenes):
        text = path.read_text()
        header = tomllib.loads(text)["scene"]
        start, end = float(header["start"]), float(header["end"])
        for spec in specs:
            for t in (start + 0.25 * (end - start), start + 0.75 * (end - start)):
                key = NewKey(t, components(spec, values[spec.id]), "smooth")
                text = set_key(text, path, spec.id, key, tempo).text
        path.write_text(text)
    return plain.root, keyed.root, specs


def sandbox_frames(roots: dict[str, Path], size: tuple[int, int], repeats: int) -> dict:
    """Median ms of a frame (the four TIMES) per project, the projects taking turns."""
    ctx = headless_context()
    engines = {}
    for name, root in roots.items():
        engine = Engine(ctx, open_project(root))
        engine.load()
        assert not engine.problems(), engine.problems()
        engines[name] = engine
    target = Offscreen(ctx, size)
    target.use()
    times: dict[str, list[float]] = {name: [] for name in roots}
    for engine in engines.values():
        for t in TIMES:  # first draws: llvmpipe compiles shader variants
            engine.render(t, size)
            ctx.finish()
    for _ in range(repeats):
        for name, engine in engines.items():
            for t in TIMES:
                start = time.perf_counter()
                engine.render(t, size)
                ctx.finish()
                times[name].append(time.perf_counter() - start)
    keyed = engines["keyed"]
    evaluation = median_seconds(lambda: keyed.animated_values(30.0), 2000, True)
    animated = len(keyed.animated)
    target.release()
    for engine in engines.values():
        engine.release()
    ctx.release()
    medians = {name: statistics.median(v) * 1e3 for name, v in times.items()}
    return {"frames": medians, "evaluation_ms": evaluation * 1e3, "animated": animated}


def player_frames(roots: dict[str, Path], size: tuple[int, int], repeats: int, folder: Path):
    drivers = {}
    for name, root in roots.items():
        build = folder / f"driver_{name}"
        build.mkdir()
        drivers[name] = build_driver(build, load_inputs(str(root)))
    times: dict[str, list[float]] = {name: [] for name in roots}
    for _ in range(repeats):
        for name, driver in drivers.items():
            times[name] += list(player_seconds(driver, size).values())
    return {name: statistics.median(v) * 1e3 for name, v in times.items()}


KEYS_DRIVER = r"""
#include <stdio.h>
#include <time.h>
#include "data/data.h"
#include "timeline/keys.h"
ParamValue intro_params[%(params)d];
const TimelineKey timeline_keys[] = {%(rows)s};
const int timeline_key_count = %(count)d;
const double timeline_params[] = {%(values)s};
int main(void) {  /* ns per keys_apply over the intro's 75 s, and a sum that keeps it live */
    enum { CALLS = 200000 };
    struct timespec a, b;
    double sink = 0.0;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (int i = 0; i < CALLS; ++i) {
        keys_apply(75.0 * i / CALLS);
        sink += intro_params[i %% %(params)d].v[0];
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%%.1f %%g\n", ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / CALLS, sink);
    return 0;
}
"""


def player_keys_ns(folder: Path) -> float:
    """ns per `keys_apply` with 50 parameters of 3 numbers, 8 smooth keys each, built with the
    release's code flags (timeline/keys.c and timeline/easing.c alone)."""
    rows, values = [], []
    for param in range(ANIMATED):
        for k in range(8):
            rows.append(f"{{{k * 9.0 + 1.0}, {param}, EASING_SMOOTHSTEP, {len(values)}, 3}}")
            values += [0.1 * k, 0.2 * k, 0.3 * k]
    source = folder / "keys_driver.c"
    fields = {"params": ANIMATED, "rows": ",".join(rows), "count": len(rows),
              "values": ",".join(map(str, values))}  # fmt: skip
    source.write_text(KEYS_DRIVER % fields)
    exe = folder / "keys_driver"
    keys_c = [PLAYER_DIR / "timeline" / "keys.c", PLAYER_DIR / "timeline" / "easing.c"]
    subprocess.run([find_gcc(), *WARNINGS, *CODE_FLAGS, "-I", str(PLAYER_DIR), str(source),
                    *map(str, keys_c), "-o", str(exe), "-lm"], check=True)  # fmt: skip
    runs = [float(subprocess.run([str(exe)], capture_output=True, text=True, check=True)
                  .stdout.split()[0]) for _ in range(5)]  # fmt: skip
    return statistics.median(runs)


def drag_step(root: Path, spec, repeats: int) -> tuple[float, float]:
    """Median ms of one step of a drag on an animated slider at 12 s (the window's path)."""
    engine = TimelineOnly(open_project(root))
    engine.registry.declare(spec)
    wb = Workbench(engine, Clock(engine.duration))
    wb.seek(12.0)
    value = wb.registry.get(spec.id)
    flip = iter(range(10**9))
    wb.keys.begin_drag(spec)

    def step() -> None:
        wb.keys.drag_to(spec, value if next(flip) % 2 else _nudged(value))

    seconds = median_seconds(step, repeats, True)
    wb.keys.end_drag()
    # The reference: a step of a drag of an event bar in the same file (the sun's move_to).
    path = open_project(root).scenes / "01_sunrise.toml"
    wb.events.begin_drag(EventKey(path, 0), "move", 5.0)

    def bar_step() -> None:
        wb.events.drag_to(5.5 + 0.5 * (next(flip) % 2), 12.0, free=True)

    bar = median_seconds(bar_step, repeats, True)
    wb.events.end_drag()
    return seconds * 1e3, bar * 1e3


def _nudged(value):
    return tuple(v * 0.9 for v in value) if isinstance(value, tuple) else value * 0.9


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--size", type=parse_size, default=(480, 270))
    args = parser.parse_args(argv)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        plain, keyed, specs = projects(folder)
        roots = {"none": plain, "keyed": keyed}
        sandbox = sandbox_frames(roots, args.size, args.repeats)
        player = player_frames(roots, args.size, args.repeats, folder)
        drag, bar = drag_step(keyed, specs[0], 30)
        keys_ns = player_keys_ns(folder)
    load = os.getloadavg()[0]
    w, h = args.size
    print(f"{w}x{h}, the four frames of bench_player_frames ({', '.join(map(str, TIMES))} s), "
          f"median over {args.repeats} rounds; load average {load:.1f}\n")  # fmt: skip
    print("| frame | no keys | 50 animated parameters | ratio |")
    print("|---|---:|---:|---:|")
    for side, values in (("sandbox (Engine.render)", sandbox["frames"]), ("player", player)):
        none, with_keys = values["none"], values["keyed"]
        print(f"| {side} | {none:.2f} ms | {with_keys:.2f} ms | {with_keys / none:.3f} |")
    print(f"\nThe keys' evaluation alone, in the player (`keys_apply`, 50 parameters of 3 "
          f"numbers, 400 keys, the release's code flags): {keys_ns / 1e3:.2f} µs a frame; in "
          f"the sandbox (`Engine.animated_values`, "
          f"{sandbox['animated']} parameters, 400 keys): {sandbox['evaluation_ms'] * 1e3:.1f} µs "
          f"a frame. One drag step of an animated slider ({specs[0].id} at 12 s: the key's "
          f"value rewritten in the scene file, validated, the timeline rebuilt): {drag:.2f} ms, "
          f"{drag / bar:.2f}× a step of an event bar's drag in the same file ({bar:.2f} ms; "
          f"the file holds 100 key tables here). "
          f"{time.perf_counter() - started:.0f} s in all.")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
