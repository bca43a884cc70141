"""Timeline evaluation cost early and late in the intro: it must not grow with t.

Evaluates the default scenes at t = 1 s and t = 70 s many times and reports the median cost of
`Timeline.evaluate` and of `fleet_instance_matrices` for every fleet, plus the late/early ratio.
The default scenes differ in content, so a synthetic timeline (one planet, `--chain` back-to-back
move_to events) is timed too: there the only difference between early and late is the past.

    python bench/bench_timeline.py [--scenes scenes] [--repeat 2000] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from benchlib import median_seconds

from sandbox.audio.midi import load_midi
from sandbox.files.scenes import load_scenes
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.formations import fleet_instance_matrices
from sandbox.timeline.model import Event, ObjectDecl, Scene
from sandbox.timeline.state import FleetState

ROOT = Path(__file__).resolve().parents[1]


def median_us(fn, repeat: int) -> float:
    """Median wall time of one call of `fn`, microseconds, after one warm-up call (jitter
    tables, imports)."""
    return median_seconds(fn, repeat, warmup=True) * 1e6


def measure(timeline: Timeline, t: float, repeat: int) -> dict[str, float]:
    state = timeline.evaluate(t)
    fleets = [o for o in state.objects.values() if isinstance(o, FleetState)]

    def matrices() -> None:
        for fleet in fleets:
            fleet_instance_matrices(fleet, state.objects)

    return {
        "t": t,
        "evaluate_us": median_us(lambda: timeline.evaluate(t), repeat),
        "fleet_matrices_us": median_us(matrices, repeat),
        "ships": sum(f.count for f in fleets),
    }


def chain_timeline(events: int) -> Timeline:
    """One planet moved by `events` back-to-back one-second move_to events."""
    mars = ObjectDecl("mars", "planet", {}, {"texture": "mars", "radius": 1.0})
    moves = tuple(
        Event(float(i), i + 1.0, "mars", "move_to", (float(i + 1), 0.0, 0.0)) for i in range(events)
    )
    return Timeline([Scene("chain", 0.0, events + 1.0, (mars,), moves)])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=Path, default=ROOT / "scenes")
    parser.add_argument("--repeat", type=int, default=2000)
    parser.add_argument("--chain", type=int, default=5000, help="events in the synthetic chain")
    parser.add_argument("--json", action="store_true", help="print JSON instead of markdown")
    args = parser.parse_args(argv)

    started = time.perf_counter()
    music = args.scenes.parent / "music" / "theme.mid"  # bar:beat times need its tempo map
    tempo = load_midi(music).tempo_map.bar_beat_to_seconds if music.exists() else None
    timeline = load_scenes(args.scenes, tempo)
    load_ms = (time.perf_counter() - started) * 1000.0
    early, late = (measure(timeline, t, args.repeat) for t in (1.0, 70.0))
    ratio = late["evaluate_us"] / early["evaluate_us"]
    chain = chain_timeline(args.chain)
    chain_early, chain_late = (
        median_us(lambda t=t: chain.evaluate(t), args.repeat) for t in (0.5, args.chain - 0.5)
    )
    result = {
        "load_ms": load_ms,
        "events": len(timeline.events),
        "rows": [early, late],
        "evaluate_ratio_late_over_early": ratio,
        "chain": {
            "events": args.chain,
            "early_us": chain_early,
            "late_us": chain_late,
            "ratio": chain_late / chain_early,
        },
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"scenes loaded in {load_ms:.1f} ms ({len(timeline.events)} events)\n")
    print("| t (s) | evaluate (µs, median) | fleet matrices (µs, median) | ships |")
    print("|---:|---:|---:|---:|")
    for row in (early, late):
        print(
            f"| {row['t']:g} | {row['evaluate_us']:.1f} | {row['fleet_matrices_us']:.1f} "
            f"| {row['ships']} |"
        )
    print(f"\nevaluate(70 s) / evaluate(1 s) = {ratio:.2f}\n")
    print(f"| synthetic chain of {args.chain} events | evaluate (µs, median) |")
    print("|---|---:|")
    print(f"| first event active | {chain_early:.1f} |")
    print(f"| last event active | {chain_late:.1f} |")
    print(f"\nlast / first = {chain_late / chain_early:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
