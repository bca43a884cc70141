"""`sandbox midi [PROJECT]`: the MIDI system, its input ports and the project's mappings;
`sandbox midi monitor [PROJECT]`: every message that arrives, as a mapping names its control,
so a person finds a controller's port, channel and numbers."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from sandbox.core.errors import SandboxError

DESCRIPTION = __doc__
MONITOR_POLL_S = 0.005


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register `midi` on the CLI's subcommands."""
    parser = commands.add_parser(
        "midi",
        help="MIDI: list the ports and the project's mappings; `monitor` prints what arrives",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("words", nargs="*", metavar="ARG", help="[monitor] [PROJECT]")
    parser.add_argument(
        "--seconds", type=float, metavar="S", help="monitor: stop after S seconds (default: ^C)"
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Carry out `sandbox midi ...`; the exit status."""
    from sandbox.core.project import open_project
    from sandbox.files.midi_map import load_mappings
    from sandbox.live.midi.ports import open_input

    words = list(args.words)
    monitor = bool(words) and words[0] == "monitor"
    if monitor:
        words.pop(0)
    if len(words) > 1 or (words and not Path(words[0]).is_dir()):
        raise SandboxError(f"midi: unexpected {' '.join(words)!r} (sandbox midi [monitor] [DIR])")
    project = open_project(words[0] if words else None)
    mappings = load_mappings(project.midi_mappings)  # a bad file: path:line, exit 2
    midi, line = open_input()
    print(line)
    try:
        if monitor:
            if midi is None:
                return 1
            _monitor(midi, mappings, args.seconds)
            return 0
        for name in midi.port_names() if midi else []:
            virtual = " (this program's virtual port)" if name == midi.virtual_name else ""
            print(f"  {name}{virtual}")
    finally:
        if midi is not None:
            midi.close()
    print(f"mappings ({project.relative(project.midi_mappings)}): {len(mappings) or 'none'}")
    for m in mappings:
        print(f"  {m.target:<28} <- {m.describe()}  {m.mode}  (line {m.line})")
    return 0


def _monitor(midi: Any, mappings: list[Any], seconds: float | None) -> None:
    import mido

    from sandbox.live.midi.controls import decode, hears

    print("monitoring: move a control (Ctrl+C stops)", flush=True)
    end = None if seconds is None else time.monotonic() + seconds
    try:
        while end is None or time.monotonic() < end:
            for port, data in midi.drain():
                message = decode(port, data)
                text = _describe(message) if message else str(mido.Message.from_bytes(data))
                drives = [m.target for m in mappings if message and hears(m, message)]
                arrow = f"  -> {', '.join(drives)}" if drives else ""
                print(f"{port}  {text}{arrow}", flush=True)
            time.sleep(MONITOR_POLL_S)
    except KeyboardInterrupt:
        print(file=sys.stderr)


def _describe(message: Any) -> str:
    channel = f"ch{message.channel + 1}"
    if message.kind == "cc":
        return f"{channel} CC {message.number} = {message.value}"
    if message.kind == "pitch_bend":
        return f"{channel} pitch bend {message.value}"
    state = "on" if message.kind == "note_on" else "off"
    return f"{channel} note {message.number} {state} (velocity {message.value})"
