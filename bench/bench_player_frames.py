"""Frame time of the C player against the sandbox, for the same frames of the bundled intro.

Both draw the same world (one time per scene) into the same kind of offscreen target
(multisampled colour + depth) and wait for the GPU (`glFinish` / `ctx.finish()`): the sandbox
with `Engine.render`, the player with `calendar_evaluate` + `scene_renderer_draw` in a small
driver built from the player's own sources with the release's size flags. Textures are baked
once beforehand on both sides and the first draw of each frame (llvmpipe compiles shader
variants then) is not timed. The two sides alternate, one draw of every frame per round, so a
busy machine slows both alike; medians over `--repeats` rounds.

Usage: python bench/bench_player_frames.py [--sizes 480x270 1280x720] [--repeats N] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import tempfile
from pathlib import Path

from benchlib import median_seconds, parse_size

from sandbox.gl.offscreen import Offscreen
from sandbox.release.build import player_names
from sandbox.release.compile import (
    LIBS,
    PLAYER_DIR,
    SIZE_FLAGS,
    WARNINGS,
    find_gcc,
    player_includes,
    rewritten_sources,
)
from sandbox.release.data import generate_parts, write_data
from sandbox.release.inputs import load_inputs

TIMES = (12.0, 30.0, 47.0, 65.0)  # one per scene: sunrise, departure, deep space, Earth

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "gl/gl.h"
#include "gl/offscreen.h"
#include "platform/platform.h"
#include "render/scene.h"
#include "timeline/calendar.h"
static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
int main(int argc, char **argv) {  /* W H REPEATS T... : one "T SECONDS" line per time */
    int width = atoi(argv[1]), height = atoi(argv[2]), repeats = atoi(argv[3]);
    static WorldState world;
    static double seconds[1000];
    Offscreen target;
    if (repeats < 1 || repeats > 1000 || platform_headless_gl()) return 1;
    calendar_init();
    if (offscreen_create(&target, width, height) || scene_renderer_init()) return 1;
    offscreen_use(&target);
    for (int i = 4; i < argc; i++) {
        double t = atof(argv[i]);
        for (int r = -1; r < repeats; r++) {  /* r = -1: the untimed first draw */
            double start = platform_seconds();
            calendar_evaluate(t, &world);
            scene_renderer_draw(&world, width, height);
            glFinish();
            if (r >= 0) seconds[r] = platform_seconds() - start;
        }
        qsort(seconds, repeats, sizeof *seconds, by_value);
        double median = repeats % 2 ? seconds[repeats / 2]
                                    : 0.5 * (seconds[repeats / 2 - 1] + seconds[repeats / 2]);
        printf("%.17g %.9f\n", t, median);
    }
    scene_renderer_free();
    offscreen_free(&target);
    return 0;
}
"""


def build_driver(folder: Path, inputs) -> Path:
    """The frame driver: the player's sources but app/main.c, the release's data, size flags, the
    release's names (its data is made with them)."""
    data_c = write_data(generate_parts(inputs), folder)
    names, salt = player_names(inputs, PLAYER_DIR)
    (folder / "bench_frames.c").write_text(DRIVER)
    code = rewritten_sources([data_c], PLAYER_DIR, folder, names, salt)
    sources = [p for p in code if not p.as_posix().endswith("/app/main.c")]  # the driver has main
    out = folder / "bench_frames"
    includes = player_includes(PLAYER_DIR, folder)
    command = [find_gcc(), *WARNINGS, *SIZE_FLAGS, *includes, *map(str, sources)]
    command += [str(data_c), str(folder / "bench_frames.c"), "-o", str(out), *LIBS]
    subprocess.run(command, check=True)
    return out


def player_seconds(driver: Path, size: tuple[int, int]) -> dict[float, float]:
    """One timed draw of every frame (after its untimed first draw) in a fresh player."""
    args = [str(driver), str(size[0]), str(size[1]), "1", *map(repr, TIMES)]
    lines = subprocess.run(args, check=True, capture_output=True, text=True).stdout.splitlines()
    return {float(t): float(s) for t, s in (line.split() for line in lines)}


def sandbox_seconds(engine, target: Offscreen, size: tuple[int, int]) -> dict[float, float]:
    """One timed draw of every frame into `target`."""
    target.use()
    out = {}
    for t in TIMES:

        def frame(t=t) -> None:
            engine.render(t, size)
            engine.ctx.finish()

        out[t] = median_seconds(frame, 1)
    return out


def alternating(engine, driver: Path, size: tuple[int, int], rounds: int):
    """Median seconds per frame of the sandbox and of the player, the two taking turns."""
    target = Offscreen(engine.ctx, size)
    sandbox_seconds(engine, target, size)  # first draws: llvmpipe compiles shader variants
    sandbox: dict[float, list[float]] = {t: [] for t in TIMES}
    player: dict[float, list[float]] = {t: [] for t in TIMES}
    for _ in range(rounds):
        for t, seconds in sandbox_seconds(engine, target, size).items():
            sandbox[t].append(seconds)
        for t, seconds in player_seconds(driver, size).items():
            player[t].append(seconds)
    target.release()
    medians = ({t: statistics.median(v) for t, v in side.items()} for side in (sandbox, player))
    return tuple(medians)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", type=parse_size, default=[(480, 270), (1280, 720)])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    inputs = load_inputs(None)  # its engine is loaded and baked: the sandbox side
    scenes = {t: inputs.engine.world(t).scene.name for t in TIMES}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        driver = build_driver(Path(tmp), inputs)
        for size in args.sizes:
            sandbox, player = alternating(inputs.engine, driver, size, args.repeats)
            for t in TIMES:
                rows.append(
                    {
                        "size": f"{size[0]}x{size[1]}",
                        "time": t,
                        "scene": scenes[t],
                        "sandbox_ms": 1000 * sandbox[t],
                        "player_ms": 1000 * player[t],
                        "player/sandbox": player[t] / sandbox[t],
                    }
                )
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"{'size':>9} {'t':>5} {'scene':<11} {'sandbox ms':>10} {'player ms':>10} {'ratio':>6}")
    for row in rows:
        print(
            f"{row['size']:>9} {row['time']:>5.1f} {row['scene']:<11} {row['sandbox_ms']:>10.2f} "
            f"{row['player_ms']:>10.2f} {row['player/sandbox']:>6.2f}"
        )


if __name__ == "__main__":
    main()
