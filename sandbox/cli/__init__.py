"""Command line: `sandbox COMMAND [options]`; `python -m sandbox` lands here too.

Errors the user caused (a bad file, a bad value, a missing folder) print as `path:line: message`
and exit with status 2; `sandbox check` exits 1 when it found problems. No tracebacks for those.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from sandbox import __version__
from sandbox.cli import commands, events_cli, keys_cli, midi_cli, release_commands
from sandbox.core.errors import SandboxError
from sandbox.live import shortcuts

# Every subcommand's handler: `build_parser` declares its options, this table what it runs.
HANDLERS: dict[str, Callable[[argparse.Namespace], int]] = {
    **commands.COMMANDS,
    **release_commands.COMMANDS,
}
# The window commands' --help ends with the keys they answer to.
WINDOW_HELP = {"live": shortcuts.help_text(), "play": shortcuts.help_text(play=True)}


def _size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH like 1280x720, got {text!r}") from None
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"size {text} is outside 16..8192 per side")
    return width, height


def build_parser() -> argparse.ArgumentParser:
    """The whole command-line interface."""
    parser = argparse.ArgumentParser(
        prog="sandbox",
        description="Live-coding workbench for a 64 KiB demoscene intro: Martian ships travel "
        "from Mars to Earth. Without a command (or with just a project folder) it opens the "
        "live window.",
        epilog=WINDOW_HELP["live"],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"sandbox {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")

    def command(name: str, help_text: str, project: bool = True, tuning: bool = True):
        sub = subparsers.add_parser(
            name,
            help=help_text,
            description=help_text,
            epilog=WINDOW_HELP.get(name),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        if project:
            sub.add_argument(
                "project",
                nargs="?",
                help="project folder (default: the bundled intro; `sandbox new DIR` makes one)",
            )
        if tuning:
            sub.add_argument(
                "--preset", metavar="FILE", help="preset to load (presets/default.toml)"
            )
            sub.add_argument(
                "--set",
                metavar="ID=VALUE",
                action="append",
                default=[],
                help="override one parameter, e.g. --set earth.fraction=0.4 (repeatable)",
            )
        return sub

    live = command("live", "open the window with the panel, hot-reloading on save (the default)")
    live.add_argument("--size", type=_size, default=(1280, 720), help="window size (1280x720)")
    play = command("play", "play the finished intro in a window, no panel; exits at the end")
    play.add_argument("--fullscreen", action="store_true", help="full screen")
    play.add_argument("--size", type=_size, default=(1280, 720), help="window size (1280x720)")

    check = command(
        "check", "compile every shader, validate scenes and presets; exit 1 on problems"
    )
    check.add_argument("--quiet", action="store_true", help="print only the problems")

    still = command("still", "render one frame headlessly to PNG")
    still.add_argument("--time", type=float, default=0.0, metavar="T", help="intro time in seconds")
    still.add_argument("--size", type=_size, default=(1280, 720), help="image size (1280x720)")
    still.add_argument("--out", default="frame.png", help="output PNG (frame.png)")
    still.add_argument(
        "--timings",
        action="store_true",
        help="print GPU and CPU time per pass (this first frame bakes every texture)",
    )

    info = command("info", "summarise the project: scenes and spans, parameters, textures, music")
    info.add_argument("--json", action="store_true", help="machine-readable output")
    params = command("params", "list the parameter registry")
    params.add_argument("--json", action="store_true", help="machine-readable output")

    textures = command("textures", "bake every texture to PNG plus a labelled contact sheet")
    textures.add_argument("--out", default="textures", help="output folder (textures/)")

    ships = command("ships", "render a labelled grid of generated ships, or write one as OBJ")
    ships.add_argument("--seeds", default="1-16", help="seed range or list, e.g. 1-16 or 3,7,42")
    ships.add_argument("--seed", type=int, help="one seed (with --obj)")
    ships.add_argument("--out", default="ships.png", help="grid image (ships.png)")
    ships.add_argument("--obj", metavar="FILE", help="write the ship of --seed as Wavefront OBJ")
    ships.add_argument("--cell", type=int, default=256, help="grid cell size in pixels (256)")

    audio = command("audio", "render the soundtrack (or any MIDI file) to WAV", tuning=False)
    audio.add_argument("--midi", metavar="FILE", help="MIDI file (default: the project's music)")
    audio.add_argument("--out", default="theme.wav", help="output WAV (theme.wav)")

    export = command(
        "export",
        "write what the player reads: intro_data.c (the release's C data, its names applied)"
        " and intro_params.json (parameters, calendar, scenes, for other tools)",
    )
    export.add_argument("--out", default="export", help="output folder (export/)")
    budget = command(
        "budget", "build the release in a temporary folder; its packed size, part by part"
    )
    budget.add_argument(
        "--detail",
        type=int,
        nargs="?",
        const=40,
        metavar="TOP",
        help="also where the bytes go: the TOP (40; 0: all) C functions and data items",
    )
    release = command(
        "release", "build the final intro: DIR/intro (packed, at most 64 KiB) and DIR/intro.elf"
    )
    release.add_argument("--out", required=True, metavar="DIR", help="output folder")
    for built in (budget, release):
        built.add_argument(
            "--target",
            choices=("linux", "windows"),
            default="linux",
            help="linux (DIR/intro, DIR/intro.elf) or windows, cross-built with MinGW-w64 "
            "(DIR/intro.exe, DIR/intro-unpacked.exe); default linux",
        )
    # Tests build against a tiny limit to see the over-limit path.
    release.add_argument("--limit", type=int, help=argparse.SUPPRESS)

    render = command("render", "render the intro offline to a video with its music")
    render.add_argument("--out", default="intro.mp4", help="output video (intro.mp4)")
    render.add_argument("--frames", metavar="DIR", help="write a PNG sequence to DIR instead")
    render.add_argument("--size", type=_size, default=(1920, 1080), help="frame size (1920x1080)")
    render.add_argument("--fps", type=int, default=60, help="frames per second (60)")
    render.add_argument("--from", dest="start", type=float, default=0.0, metavar="T")
    render.add_argument("--to", dest="end", type=float, default=None, metavar="T")

    events_cli.add_parser(subparsers)
    keys_cli.add_parser(subparsers)
    midi_cli.add_parser(subparsers)

    new = subparsers.add_parser("new", help="copy the bundled intro into DIR to start your own")
    new.add_argument("dir")

    preset = subparsers.add_parser("preset", help="preset tools")
    preset_commands = preset.add_subparsers(dest="preset_command", metavar="ACTION", required=True)
    diff = preset_commands.add_parser(
        "diff", help="show the parameters two presets set differently"
    )
    diff.add_argument("a")
    diff.add_argument("b")
    return parser


def parse_command_line(words: Sequence[str]) -> argparse.Namespace:
    """Parse `words`; plain `sandbox` and `sandbox PROJECT_DIR [options]` mean `sandbox live`.
    A command name always wins over a folder of that name (`sandbox ./play` opens the folder)."""
    parser = build_parser()
    words = list(words)
    if not words or (
        not words[0].startswith("-") and words[0] not in HANDLERS and Path(words[0]).is_dir()
    ):
        words.insert(0, "live")
    return parser.parse_args(words)


def run(args: argparse.Namespace) -> int:
    """Dispatch a parsed command line to its handler."""
    return HANDLERS[args.command](args)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `sandbox` script; returns the exit status."""
    args = parse_command_line(sys.argv[1:] if argv is None else argv)
    try:
        return run(args)
    except SandboxError as exc:
        print(f"error: {exc}", file=sys.stderr)
        if exc.source_line:
            print(f"    {exc.source_line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
