"""The commands that turn the tuned project into the release: export, budget, release, render."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from sandbox.cli.headless import fail_on_problems, load_engine, print_problems
from sandbox.cli.outputs import check_output_file, check_output_folder
from sandbox.core.errors import SandboxError

T = TypeVar("T")
# What `sandbox release --target T` writes into its folder.
RELEASE_FILES = {"linux": ("intro", "intro.elf"), "windows": ("intro.exe", "intro-unpacked.exe")}


def cmd_export(args: argparse.Namespace) -> int:
    from sandbox.release.export import EXPORT_FILES, export_project

    out = Path(args.out)
    check_output_folder(out, EXPORT_FILES)
    paths = _refusing(lambda: export_project(out, args.project, args.preset, args.set, _progress))
    if paths is None:
        return 1
    for path in paths:
        print(f"wrote {path}")
    return 0


def cmd_budget(args: argparse.Namespace) -> int:
    from sandbox.release.budget import measure_release

    detail = args.detail is not None  # `--detail [TOP]`: the size profile as well
    target = args.target
    return _report(
        lambda: measure_release(args.project, args.preset, args.set, _progress, detail, target),
        args.detail,
    )


def cmd_release(args: argparse.Namespace) -> int:
    from sandbox.release.build import build_release
    from sandbox.release.sizes import LIMIT

    limit = LIMIT if args.limit is None else args.limit
    out = Path(args.out)
    sets, target = args.set, args.target
    check_output_folder(out, RELEASE_FILES[target])  # before a build that takes a while
    return _report(
        lambda: build_release(out, args.project, args.preset, sets, limit, _progress, target=target)
    )


def _report(build, detail: int | None = None) -> int:
    """Run a release build and print its size table (and its `detail` top items): 1 when over
    the limit, or when the project is refused (with the same `path:line: message` lines as
    `sandbox check`)."""
    from sandbox.release.sizes import format_detail, format_table

    table = _refusing(build)
    if table is None:
        return 1
    print(format_table(table))
    if detail is not None:
        print("\n" + format_detail(table, detail))
    return 1 if table.over_limit else 0


def _refusing(work: Callable[[], T]) -> T | None:
    """What `work` (which loads the project as `sandbox release` does) returns, or None when the
    project is refused, after printing its `path:line: message` lines as `sandbox check` does."""
    from sandbox.release.inputs import ProjectRefused

    try:
        return work()
    except ProjectRefused as refused:
        print_problems(refused.problems)
        print(f"error: {refused}", file=sys.stderr)
        return None
    except OSError as exc:  # what the checks before could not see: a full disk, a race
        path = exc.filename or ""
        raise SandboxError(f"stopped: {exc.strerror or exc}", path) from None


def _progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def cmd_render(args: argparse.Namespace) -> int:
    from sandbox.audio.synth import render_cached
    from sandbox.engine.offline import EngineFrames, render_video, write_png_sequence

    if args.frames:
        check_output_folder(Path(args.frames), flag="--frames")
    else:
        check_output_file(Path(args.out))
    engine = load_engine(args)
    fail_on_problems(engine)
    end = engine.duration if args.end is None else args.end
    if not 0 <= args.start < end <= engine.duration + 1e-9:
        raise SandboxError(
            f"--from {args.start} --to {end}: need 0 <= from < to <= {engine.duration:.2f}"
        )
    frames = EngineFrames(engine, args.size)
    if args.frames:
        written = write_png_sequence(frames, Path(args.frames), args.fps, args.start, end)
        print(f"wrote {len(written)} frames to {args.frames}")
        return 0
    audio, rate = None, 48_000
    midi = engine.project.music_file
    if midi.exists():
        rendered = render_cached(midi, engine.project.cache / "audio")
        audio, rate = rendered.pcm, rendered.rate
    count = render_video(frames, Path(args.out), args.fps, args.start, end, audio, rate)
    print(f"wrote {args.out} ({count} frames, {args.size[0]}x{args.size[1]} at {args.fps} fps)")
    return 0


COMMANDS = {
    "export": cmd_export,
    "budget": cmd_budget,
    "release": cmd_release,
    "render": cmd_render,
}
