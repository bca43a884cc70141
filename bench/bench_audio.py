"""Soundtrack benchmark: MIDI parse time, synthesis speed and cache hits on the theme.

Prints markdown table rows (median of --repeats runs), or one JSON object with --json.
Run: python bench/bench_audio.py [--repeats 3] [--json] [--midi music/theme.mid]
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from benchlib import median_seconds

from sandbox.audio.midi import load_midi
from sandbox.audio.synth import SynthSettings, render_cached, render_song

ROOT = Path(__file__).resolve().parents[1]


def run(midi: Path, repeats: int, rate: int) -> dict[str, float]:
    """All measurements, keyed by name."""
    settings = SynthSettings(rate=rate)
    song = load_midi(midi)
    parse_s = median_seconds(lambda: load_midi(midi), max(repeats, 5))
    render_s = median_seconds(lambda: render_song(song, settings), repeats)
    dry_s = median_seconds(lambda: render_song(song, SynthSettings(rate=rate, reverb=0.0)), repeats)
    audio_s = song.duration + settings.tail_s
    with tempfile.TemporaryDirectory() as cache:
        render_cached(midi, cache, settings)
        hit_s = median_seconds(lambda: render_cached(midi, cache, settings), max(repeats, 5))
    return {
        "notes": float(len(song.notes)),
        "audio_s": audio_s,
        "parse_ms": parse_s * 1e3,
        "render_s": render_s,
        "realtime_factor": audio_s / render_s,
        "realtime_factor_no_reverb": audio_s / dry_s,
        "cache_hit_ms": hit_s * 1e3,
    }


def main(argv: list[str] | None = None) -> int:
    """Parse arguments, measure, print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--midi", type=Path, default=ROOT / "music" / "theme.mid")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rate", type=int, default=44100)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    result = run(args.midi, max(1, args.repeats), args.rate)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    units = {
        "notes": "",
        "audio_s": "s",
        "parse_ms": "ms",
        "render_s": "s",
        "realtime_factor": "x",
        "realtime_factor_no_reverb": "x",
        "cache_hit_ms": "ms",
    }
    print(f"| audio: {args.midi.name} @ {args.rate} Hz, median of {args.repeats} | value | unit |")
    print("|---|---:|---|")
    for name, value in result.items():
        print(f"| {name} | {value:.2f} | {units[name]} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
