"""What each CLI command does; `sandbox.cli` parses and dispatches, this module acts.

Headless commands share one recipe (`sandbox.cli.headless`): open the project, make an EGL context,
load the engine with `--preset` and `--set`, then do their one job.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

from sandbox.cli.headless import fail_on_problems, load_engine, print_problems, project_of
from sandbox.cli.outputs import check_output_file, check_output_folder
from sandbox.core.errors import SandboxError


def cmd_window(args: argparse.Namespace) -> int:
    from sandbox.live.app import run_window

    return run_window(project_of(args), args, panel=args.command == "live")


def cmd_check(args: argparse.Namespace) -> int:
    from sandbox.files.presets import load_preset

    engine = load_engine(args)
    engine.bakes.update()
    problems = engine.problems()
    for preset in sorted(engine.project.presets.glob("*.toml")):
        if preset.resolve() == engine.preset_path.resolve() or preset.name.endswith(
            ".recovery.toml"
        ):
            continue
        try:
            load_preset(preset, engine.registry)
        except SandboxError as exc:
            problems.append(exc.problem)
    print_problems(problems)
    if not args.quiet:
        verdict = f"{len(problems)} problem(s)" if problems else "ok"
        print(
            f"{engine.project.root}: {len(engine.bakes.passes)} textures, "
            f"{len(engine.registry)} parameters, "
            f"{len(engine.timeline.scenes) if engine.timeline else 0} scenes: {verdict}"
        )
    return 1 if problems else 0


def cmd_still(args: argparse.Namespace) -> int:
    from PIL import Image

    from sandbox.gl.offscreen import Offscreen

    check_output_file(Path(args.out))
    engine = load_engine(args)
    fail_on_problems(engine)
    target = Offscreen(engine.ctx, args.size)
    target.use()
    engine.render(args.time, args.size)
    timing = engine.timings.wait() if args.timings else None
    save_image(Image.fromarray(target.read()), args.out)
    print(f"wrote {args.out} ({args.size[0]}x{args.size[1]}, t={args.time:.2f} s)")
    if args.timings:
        from sandbox.gl.timings import format_timings

        print(format_timings(timing, engine.timings.missing))
    return 0


def save_image(image, path: str | Path) -> None:
    """Save a PIL image; a folder that is not there or an unknown extension is the user's error."""
    try:
        image.save(path)
    except (OSError, ValueError) as exc:  # Pillow: ValueError for an unknown extension
        message = getattr(exc, "strerror", None) or exc
        raise SandboxError(f"cannot write the image: {message}", path) from None


def project_summary(engine) -> dict:
    """What `sandbox info` shows, as data."""

    timeline = engine.timeline
    scenes = [
        {"name": s.name, "start": s.start, "end": s.end, "file": engine.project.relative(s.path)}
        for s in (timeline.scenes if timeline else [])
    ]
    song = engine.song
    return {
        "project": str(engine.project.root),
        "duration": engine.duration,
        "scenes": scenes,
        "parameters": len(engine.registry),
        "parameter_groups": {g: len(specs) for g, specs in engine.registry.groups().items()},
        "textures": {
            name: list(engine.bakes.size_of(name)) for name in sorted(engine.bakes.passes)
        },
        "music": None
        if song is None
        else {
            "file": engine.project.relative(engine.project.music_file),
            "duration": song.duration,
            "notes": len(song.notes),
        },
        "problems": [str(p) for p in [*engine.problems(), *engine.warnings()]],
    }


def cmd_info(args: argparse.Namespace) -> int:
    summary = project_summary(load_engine(args))
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"project   {summary['project']}")
    print(f"duration  {summary['duration']:.1f} s in {len(summary['scenes'])} scenes")
    for index, scene in enumerate(summary["scenes"], start=1):
        print(
            f"  {index}. {scene['start']:6.1f} – {scene['end']:6.1f} s  {scene['name']}"
            f"  ({scene['file']})"
        )
    groups = ", ".join(f"{g} {n}" for g, n in summary["parameter_groups"].items())
    print(f"params    {summary['parameters']} ({groups})")
    textures = ", ".join(f"{n} {w}x{h}" for n, (w, h) in summary["textures"].items())
    print(f"textures  {textures}")
    music = summary["music"]
    if music:
        print(f"music     {music['file']}: {music['duration']:.1f} s, {music['notes']} notes")
    else:
        print("music     none")
    for problem in summary["problems"]:
        print(f"problem   {problem}")
    return 0


def cmd_params(args: argparse.Namespace) -> int:
    engine = load_engine(args)
    rows = [
        {
            "id": spec.id,
            "type": spec.type,
            "kind": spec.kind,
            "value": engine.registry.values[spec.id],
            "default": spec.default,
            "min": spec.min,
            "max": spec.max,
            "label": spec.display_label,
            "origin": spec.origin,
        }
        for spec in engine.registry
    ]
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max(len(r["id"]) for r in rows) if rows else 10
    for row in rows:
        span = "" if row["min"] is None else f"{row['min']:g}..{row['max']:g}"
        value = row["value"]
        shown = ", ".join(f"{v:g}" for v in value) if isinstance(value, tuple) else f"{value}"
        print(f"{row['id']:<{width}}  {row['type']:<5} {row['kind']:<7} {shown:<22} {span:<14}"
              f" {row['label']}")  # fmt: skip
    return 0


def cmd_textures(args: argparse.Namespace) -> int:
    from sandbox.render.texture_sheet import write_textures

    check_output_folder(Path(args.out))
    engine = load_engine(args)
    engine.bakes.update()
    fail_on_problems(engine)
    written = write_textures(engine.bakes, Path(args.out))
    for path in written:
        print(f"wrote {path}")
    return 0


def cmd_ships(args: argparse.Namespace) -> int:
    from sandbox.render.ship_grid import render_ship_grid, write_ship_obj

    check_output_file(Path(args.obj or args.out), "--obj" if args.obj else "--out")
    engine = load_engine(args)
    if args.obj:
        seed = args.seed if args.seed is not None else engine.registry.get("ships.seed")
        write_ship_obj(engine.registry, int(seed), Path(args.obj))
        print(f"wrote {args.obj} (ship seed {seed})")
        return 0
    seeds = [args.seed] if args.seed is not None else parse_seeds(args.seeds)
    image = render_ship_grid(engine.ctx, engine.registry, seeds, args.cell)
    save_image(image, args.out)
    print(f"wrote {args.out} ({len(seeds)} ships)")
    return 0


def parse_seeds(text: str) -> list[int]:
    """`1-16`, `3,7,42` or a mix (`1-4,9`) → seeds; at most 256."""
    seeds: list[int] = []
    try:
        for part in text.split(","):
            if "-" in part.strip()[1:]:
                low, high = (int(v) for v in part.split("-", 1))
                if high < low:
                    raise ValueError
                seeds += range(low, high + 1)
            else:
                seeds.append(int(part))
    except ValueError:
        raise SandboxError(f"--seeds {text!r}: expected a range (1-16) or a list (3,7)") from None
    if not 1 <= len(seeds) <= 256:
        raise SandboxError(f"--seeds {text!r}: give 1 to 256 seeds")
    return seeds


def cmd_audio(args: argparse.Namespace) -> int:
    from sandbox.audio.midi import load_midi
    from sandbox.audio.synth import SynthSettings, render_song
    from sandbox.audio.wav import write_wav

    check_output_file(Path(args.out))
    project = project_of(args)
    midi = Path(args.midi) if args.midi else project.music_file
    settings = SynthSettings()
    pcm = render_song(load_midi(midi), settings)
    write_wav(Path(args.out), pcm, settings.rate)
    print(f"wrote {args.out} ({len(pcm) / settings.rate:.1f} s from {midi})")
    return 0


def cmd_new(args: argparse.Namespace) -> int:
    from sandbox.core.project import new_project

    project = new_project(args.dir)
    print(
        f"created {project.root}: run `sandbox live {args.dir}` and edit its shaders/ and scenes/"
    )
    return 0


def cmd_preset(args: argparse.Namespace) -> int:
    from sandbox.core.errors import PresetError
    from sandbox.core.tomlfile import read_toml
    from sandbox.files.presets import diff_values, flatten

    def values(path: str) -> dict:
        data, _ = read_toml(Path(path), PresetError)
        data.pop("schema", None)
        flat = flatten(data)
        return {k: tuple(v) if isinstance(v, list) else v for k, v in flat.items()}

    differences = diff_values(values(args.a), values(args.b))
    for param_id, a, b in differences:
        print(f"{param_id}: {'(unset)' if a is None else a} -> {'(unset)' if b is None else b}")
    if not differences:
        print("no differences")
    return 0


def cmd_midi(args: argparse.Namespace) -> int:
    from sandbox.cli import midi_cli

    return midi_cli.run(args)


def cmd_events(args: argparse.Namespace) -> int:
    from sandbox.cli import events_cli

    return events_cli.run(args)


def cmd_keys(args: argparse.Namespace) -> int:
    from sandbox.cli import keys_cli

    return keys_cli.run(args)


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "live": cmd_window,
    "play": cmd_window,
    "check": cmd_check,
    "still": cmd_still,
    "info": cmd_info,
    "params": cmd_params,
    "textures": cmd_textures,
    "ships": cmd_ships,
    "audio": cmd_audio,
    "new": cmd_new,
    "preset": cmd_preset,
    "events": cmd_events,
    "keys": cmd_keys,
    "midi": cmd_midi,
}
