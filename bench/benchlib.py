"""What the benchmark scripts share: timing a call, configurations timed in turns, a percentile,
a WxH size argument.

The scripts run as `python bench/NAME.py`, so this folder is first on `sys.path` and they import
this module by its bare name.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_seconds(fn: Callable[[], object], repeat: int, warmup: bool = False) -> float:
    """Median wall time of one call of `fn()` over `repeat` calls, in seconds.

    `warmup` calls it once first, untimed (first-use compiles, caches, buffer growth).
    """
    if warmup:
        fn()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def percentile(values: list[float], share: float) -> float:
    """The nearest-rank value below which `share` (0..1) of `values` lie."""
    ordered = sorted(values)
    return ordered[max(0, round(share * len(ordered)) - 1)]


def parse_size(text: str) -> tuple[int, int]:
    """`1280x720` → (1280, 720), for argparse's `type=`."""
    width, height = (int(v) for v in text.lower().split("x"))
    return width, height


def interleaved(configs: dict[str, Callable[[], None]], frames: int) -> dict[str, float]:
    """Median ms of each config's call, the configs taking turns call by call so that a busy
    machine slows them all alike; each is called once first (first-use compiles, allocations)."""
    times: dict[str, list[float]] = {name: [] for name in configs}
    for setup in configs.values():
        setup()
    for _ in range(frames):
        for name, setup in configs.items():
            start = time.perf_counter()
            setup()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(v) * 1e3 for name, v in times.items()}
