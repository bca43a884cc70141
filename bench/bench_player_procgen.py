"""Ship generation in the C player against Python: 1,000 ships with the release's parameters.

The C side is the player's own procgen_*.c, built with the release's size flags into a small
driver whose `param()` answers from the values this script passes (the same values Python
uses), so both generate exactly the same ships; both totals of triangles are printed to show it.

Usage: python bench/bench_player_procgen.py [--ships N] [--repeats N] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import tempfile
from pathlib import Path

from benchlib import median_seconds

from sandbox.procgen.ships import SHIP_PARAMS, generate_ship, ship_spec_from_params
from sandbox.release.compile import PLAYER_DIR, SIZE_FLAGS, WARNINGS, find_gcc

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "core/params.h"
#include "procgen/ships.h"
static char **pairs; static int pair_count; static double value;
double param(const char *id) {  /* "ID=VALUE" arguments stand in for the release's data */
    size_t n = strlen(id);
    for (int i = 0; i < pair_count; i++)
        if (!strncmp(pairs[i], id, n) && pairs[i][n] == '=') return atof(pairs[i] + n + 1);
    fprintf(stderr, "no value for %s\n", id);
    exit(2);
}
const double *param_values(const char *id) { value = param(id); return &value; }
int main(int argc, char **argv) {
    int ships = atoi(argv[1]);
    pairs = argv + 2, pair_count = argc - 2;
    long triangles = 0;
    struct timespec start, end;
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (int seed = 1; seed <= ships; seed++) {
        Mesh mesh;
        if (ship_mesh(seed, &mesh)) return 1;
        triangles += mesh.triangle_count;
        mesh_free(&mesh);
    }
    clock_gettime(CLOCK_MONOTONIC, &end);
    printf("%.9f %ld\n", (end.tv_sec - start.tv_sec) + 1e-9 * (end.tv_nsec - start.tv_nsec),
           triangles);
    return 0;
}
"""
SOURCES = ("procgen/ships.c", "procgen/loft.c", "procgen/bezier.c", "procgen/lcg.c",
           "procgen/mesh.c")  # fmt: skip


def release_values() -> dict:
    """The bundled release's ships.* values, short names (what the player's data carries)."""
    from sandbox.release.inputs import load_inputs

    return load_inputs(None).engine.registry.group("ships")


def build_driver(work: Path) -> Path:
    """The C driver, compiled like the release's player."""
    driver, exe = work / "bench_driver.c", work / "bench_driver"
    driver.write_text(DRIVER)
    sources = [str(PLAYER_DIR / name) for name in SOURCES]
    command = [find_gcc(), *WARNINGS, *SIZE_FLAGS, f"-I{PLAYER_DIR}", str(driver), *sources]
    subprocess.run([*command, "-lm", "-o", str(exe)], check=True)
    return exe


def c_fleet(exe: Path, values: dict, ships: int) -> tuple[float, int]:
    """Seconds the driver takes for `ships` ships (timed inside it), and their triangles."""
    ids = [s.id for s in SHIP_PARAMS if s.kind == "bake"]
    pairs = [f"{i}={float(values[i.split('.', 1)[1]])!r}" for i in ids]
    command = [str(exe), str(ships), *pairs]
    seconds, triangles = subprocess.run(
        command, capture_output=True, text=True, check=True
    ).stdout.split()
    return float(seconds), int(triangles)


def run(ships: int, repeats: int) -> dict[str, float]:
    """Median seconds for `ships` ships in C and in Python, their ratio and triangle totals.

    The two alternate, one fleet each per repeat, so that a busy machine slows both alike.
    """
    values = release_values()

    def python_fleet() -> int:
        return sum(
            generate_ship(ship_spec_from_params(values, seed=seed)).triangle_count
            for seed in range(1, ships + 1)
        )

    python_triangles = python_fleet()  # warm numpy and the loft template cache
    python_samples, c_samples = [], []
    with tempfile.TemporaryDirectory() as work:
        exe = build_driver(Path(work))
        for _ in range(repeats):
            python_samples.append(median_seconds(python_fleet, 1))
            seconds, c_triangles = c_fleet(exe, values, ships)
            c_samples.append(seconds)
    python_s, c_s = statistics.median(python_samples), statistics.median(c_samples)
    return {
        "ships": ships,
        "python_s": python_s,
        "c_s": c_s,
        "speedup": python_s / c_s,
        "python_triangles": python_triangles,
        "c_triangles": c_triangles,
    }


def main(argv: list[str] | None = None) -> int:
    """Parse arguments, measure, print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ships", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    result = run(args.ships, args.repeats)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{result['ships']} ships (seeds 1..{result['ships']}), release parameters, median of "
          f"{args.repeats}")  # fmt: skip
    print("| generator | time | per ship | triangles |\n|---|---:|---:|---:|")
    for name, key, tri in (("Python (numpy)", "python_s", "python_triangles"),
                           ("C player (-Os)", "c_s", "c_triangles")):  # fmt: skip
        seconds = result[key]
        print(f"| {name} | {seconds * 1e3:.1f} ms | {seconds / result['ships'] * 1e6:.1f} µs "
              f"| {result[tri]} |")  # fmt: skip
    print(f"\nC is {result['speedup']:.0f}x faster")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
