"""Everything a release is made from: the loaded engine and what it exports."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sandbox.core.errors import Problem, SandboxError
from sandbox.engine.engine import Engine
from sandbox.release.snapshot import (
    ExportData,
    build_export,
    events_from_timeline,
    keys_from_timeline,
    scenes_from_timeline,
    seeds_from_timeline,
)


@dataclass
class ReleaseInputs:
    """A loaded project ready to be written as C data (the engine keeps its GL context alive:
    the data parts read expanded shader sources and bake headers through it)."""

    engine: Engine
    export: ExportData
    midi: bytes


class ProjectRefused(SandboxError):
    """The project has problems; `problems` are the `path:line: message` lines of `check`."""

    def __init__(self, problems: Sequence[Problem]):
        super().__init__(f"{len(problems)} problem(s) in the project; nothing was compiled")
        self.problems = list(problems)


def load_inputs(
    project_dir: str | Path | None, preset: str | Path | None = None, sets: Sequence[str] = ()
) -> ReleaseInputs:
    """Open, load and check the project with its preset and `--set` overrides; raise
    ProjectRefused with every problem `sandbox check` would list."""
    from sandbox.core.project import open_project
    from sandbox.gl.context import headless_context

    project = open_project(project_dir)
    preset_path = Path(preset) if preset else None
    if preset_path is not None and not preset_path.exists():
        raise SandboxError("preset not found", preset_path)
    engine = Engine(headless_context(), project, preset=preset_path, overrides=list(sets))
    engine.load()
    engine.bakes.compile()  # the player bakes; the release needs the programs checked
    problems = engine.problems()
    if problems:
        raise ProjectRefused(problems)
    if engine.timeline is None:
        raise SandboxError("the scenes do not load; `sandbox check` lists the problems")
    export = build_export(
        engine.registry,
        events_from_timeline(engine.timeline),
        seeds_from_timeline(engine.timeline),
        scenes_from_timeline(engine.timeline),
        keys_from_timeline(engine.timeline, engine.animated),
    )
    midi_path = project.music_file
    midi = midi_path.read_bytes() if midi_path.exists() else b""
    return ReleaseInputs(engine, export, midi)
