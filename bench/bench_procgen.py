"""Generation time of the procedural meshes: one ship, a fleet of 1,000 ships, UV spheres.

Usage: python bench/bench_procgen.py [--repeats N] [--json]
Prints markdown table rows (median and spread over the repeats), or one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

from sandbox.procgen.ships import ShipSpec, generate_ship
from sandbox.procgen.sphere import skydome, uv_sphere


def _timings(work: Callable[[], object], repeats: int) -> list[float]:
    work()  # warm caches and imports
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        samples.append(time.perf_counter() - start)
    return samples


def _fleet(count: int) -> Callable[[], object]:
    return lambda: [generate_ship(ShipSpec(seed=seed)) for seed in range(1, count + 1)]


def run(repeats: int) -> dict[str, dict[str, float]]:
    """Median, min and max seconds per case, and the triangles each case makes."""
    cases: dict[str, tuple[Callable[[], object], int, int]] = {
        "ship x1 (seed 1)": (lambda: generate_ship(ShipSpec(seed=1)), repeats * 20, 1),
        "ships x1000 (seeds 1..1000)": (_fleet(1000), max(3, repeats // 3), 1000),
        "uv_sphere 64x128": (lambda: uv_sphere(64, 128), repeats * 10, 1),
        "uv_sphere 256x512": (lambda: uv_sphere(256, 512), repeats, 1),
        "skydome 32x64": (lambda: skydome(32, 64, 500.0), repeats * 10, 1),
    }
    results = {}
    for name, (work, count, items) in cases.items():
        samples = _timings(work, count)
        results[name] = {
            "median_s": statistics.median(samples),
            "min_s": min(samples),
            "max_s": max(samples),
            "repeats": count,
            "per_item_ms": statistics.median(samples) / items * 1e3,
        }
    triangles = [generate_ship(ShipSpec(seed=s)).triangle_count for s in range(1, 101)]
    results["ship triangles (seeds 1..100)"] = {
        "median": statistics.median(triangles),
        "min": min(triangles),
        "max": max(triangles),
    }
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9, help="base repeat count (default 9)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    results = run(max(1, args.repeats))
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print("| case | median | min | max | repeats | per item |")
    print("|---|---|---|---|---|---|")
    for name, r in results.items():
        if "median_s" in r:
            print(
                f"| {name} | {r['median_s'] * 1e3:.2f} ms | {r['min_s'] * 1e3:.2f} ms "
                f"| {r['max_s'] * 1e3:.2f} ms | {r['repeats']:.0f} | {r['per_item_ms']:.3f} ms |"
            )
        else:
            print(f"| {name} | {r['median']:.0f} | {r['min']:.0f} | {r['max']:.0f} | 100 | |")


if __name__ == "__main__":
    main()
