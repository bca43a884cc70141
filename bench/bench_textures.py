"""Bake time per texture at 1024 and 2048 wide, and one parameter tweak against baking all.

Prints markdown table rows (or JSON with --json). Times include the mipmap rebuild and a
`ctx.finish()`, so they are what a person waits for; the first bake of each size is a warm-up
(shader compile, allocation) and is not counted.

    python bench/bench_textures.py [--repeat N] [--sizes 1024 2048] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

from sandbox.core.project import open_project
from sandbox.gl.context import headless_context, renderer_name
from sandbox.render.bake import BakeCache


def timed(ctx, action: Callable[[], object], repeat: int) -> float:
    """Median wall time of `action` in milliseconds, GL work included."""
    samples = []
    for _ in range(repeat):
        ctx.finish()
        start = time.perf_counter()
        action()
        ctx.finish()
        samples.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(samples)


def rebake(cache: BakeCache, name: str) -> Callable[[], object]:
    """One bake of pass `name` alone: bump its seed's revision there and back."""
    seed = f"{name}.seed"

    def action() -> object:
        value = cache.registry.get(seed)
        cache.registry.set(seed, value + 1)
        cache.registry.set(seed, value)
        return cache.update()

    return action


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1024, 2048])
    parser.add_argument("--json", action="store_true", help="print JSON instead of markdown")
    args = parser.parse_args()

    ctx = headless_context()
    cache = BakeCache(ctx, open_project())
    rows: list[dict[str, object]] = []
    for size in args.sizes:
        for name in cache.names:
            cache.registry.set(f"{name}.resolution", size)
        cache.update()  # warm-up: compile and allocate
        for name in cache.names:
            width, height = cache.size_of(name)
            ms = timed(ctx, rebake(cache, name), args.repeat)
            rows.append({"case": f"bake {name}", "size": f"{width}x{height}", "ms": ms})

        def tweak() -> object:
            fraction = cache.registry.get("earth.fraction")
            cache.registry.set("earth.fraction", 0.5 if fraction != 0.5 else 0.4)
            return cache.update()

        def everything() -> object:
            cache.invalidate_all()
            return cache.update()

        rows.append(
            {
                "case": "tweak earth.fraction",
                "size": str(size),
                "ms": timed(ctx, tweak, args.repeat),
            }
        )
        rows.append({"case": "bake all (7 passes)", "size": str(size),
                     "ms": timed(ctx, everything, args.repeat)})  # fmt: skip

    renderer = renderer_name(ctx)
    cache.release()
    if args.json:
        print(json.dumps({"renderer": renderer, "rows": rows}, indent=2))
        return
    print(f"renderer: {renderer}\n")
    print("| case | size | ms |\n|---|---|---:|")
    for row in rows:
        print(f"| {row['case']} | {row['size']} | {row['ms']:.1f} |")


if __name__ == "__main__":
    main()
