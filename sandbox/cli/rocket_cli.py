"""`sandbox keys import FILE.rocket` and `sandbox keys export FILE.rocket`
(sandbox/files/rocket.py).

Import replaces the keys of every parameter the file has a track for (in every scene file,
through the one edit layer, validated as `sandbox check` validates); export writes the keys of
every animated parameter. Rows are beats ÷ `--rows-per-beat` of the project's music.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from sandbox.core.errors import SandboxError


def run_rocket(files: Any, action: str, words: list[str], rows_per_beat: int) -> int:
    """Carry out `keys import|export FILE`; the exit status."""
    if len(words) != 1:
        raise SandboxError(f"keys {action}: give one FILE.rocket (see sandbox keys -h)")
    if rows_per_beat < 1:
        raise SandboxError(f"--rows-per-beat {rows_per_beat}: give 1 or more")
    tempo = files.tempo
    if tempo is None:
        raise SandboxError("Rocket rows are beats of the music, and this project has none")
    per_row = tempo.ticks_per_beat / rows_per_beat
    path = Path(words[0])
    if action == "export":
        return _export(files, path, lambda t: float(tempo.seconds_to_ticks(t)) / per_row)
    return _import(files, path, lambda row: float(tempo.ticks_to_seconds(row * per_row)))


def _import(files: Any, path: Path, row_seconds: Any) -> int:
    from sandbox.files.key_edit import NewKey, replace_keys
    from sandbox.files.rocket import import_tracks, parse_rocket

    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SandboxError(f"cannot read: {exc}", path) from None
    imported = import_tracks(parse_rocket(text, str(path)), _specs(files.project), row_seconds)
    scenes = files.scenes()
    changes = dict(files.texts)
    for param_id, keys in sorted(imported.keys.items()):
        owners: dict[Path, list[NewKey]] = {p: [] for p, _, _ in scenes}
        for key in keys:
            playing = [p for p, scene, _ in scenes if scene.start <= key.time <= scene.end]
            if not playing:
                imported.warnings.append(f"{param_id}: key at {key.time:g} s is after the "
                                         "intro's end; left out")  # fmt: skip
                continue
            owners[playing[-1]].append(NewKey(key.time, key.value, key.interpolation))
        for scene_path, scene, _ in scenes:
            changes[scene_path] = replace_keys(changes[scene_path], scene_path, param_id,
                                               owners[scene_path], (scene.start, scene.end),
                                               files.tempo).text  # fmt: skip
    for warning in imported.warnings:
        print(f"{path}: {warning}", file=sys.stderr)
    if not imported.keys:
        raise SandboxError("no track of this file names a parameter of the project", path)
    status = files.write(changes)
    if status == 0:
        print(f"imported {len(imported.keys)} parameter(s): {', '.join(sorted(imported.keys))}")
    return status


def _export(files: Any, path: Path, seconds_row: Any) -> int:
    from sandbox.core.atomic import write_atomic
    from sandbox.files.rocket import export_tracks
    from sandbox.files.scenes import load_scenes

    timeline = load_scenes(files.project.scenes, files.tempo.bar_beat_to_seconds)
    if not timeline.keys:
        raise SandboxError("no parameter is animated: nothing to export")
    text, warnings = export_tracks(timeline.keys, {}, seconds_row)
    for warning in warnings:
        print(f"{path}: {warning}", file=sys.stderr)
    write_atomic(path, text)
    print(f"wrote {path} ({len(timeline.keys)} parameter(s))")
    return 0


def _specs(project: Any) -> dict[str, Any]:
    """The project's parameter declarations (an engine on a headless context reads them)."""
    from sandbox.engine.engine import Engine
    from sandbox.gl.context import headless_context

    ctx = headless_context()
    engine = Engine(ctx, project)
    try:
        engine.load()
        return dict(engine.registry.specs)
    finally:
        engine.release()
        ctx.release()
