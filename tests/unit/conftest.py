"""Unit-test fixtures: a copy of the bundled intro and the engine's timeline side without GL."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.audio.midi import Song, load_midi
from sandbox.core.errors import Problem, SceneError
from sandbox.core.params import Registry
from sandbox.core.project import Project, new_project
from sandbox.files.presets import Preset
from sandbox.files.scene_session import SceneSession
from sandbox.live.clock import Clock
from sandbox.live.workbench import Workbench
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.state import WorldState


class SceneEngine:
    """What the workbench needs of `sandbox.engine.engine.Engine` for timeline edits, without GL:
    the same scene loading (from its scene session, last good timeline kept on errors)."""

    def __init__(self, project: Project):
        self.project = project
        self.registry = Registry()
        self.preset = Preset()
        self.preset_path = project.default_preset
        midi = project.music_file
        self.song: Song | None = load_midi(midi) if midi.exists() else None
        self.scene_session = SceneSession(project.scenes)
        self.timeline: Timeline | None = None
        self.scene_problems: list[Problem] = []
        self.loads = 0
        self.load_scenes()

    @property
    def duration(self) -> float:
        return self.timeline.duration if self.timeline else 0.0

    def load_scenes(self) -> bool:
        self.loads += 1
        bar_beat = self.song.tempo_map.bar_beat_to_seconds if self.song else None
        try:
            self.timeline = self.scene_session.load(bar_beat)
        except SceneError as exc:
            self.scene_problems = list(exc.problems)
            return False
        self.scene_problems = []
        return True

    def world(self, t: float) -> WorldState | None:
        return self.timeline.evaluate(t) if self.timeline else None

    def files_changed(self, paths: set[Path]) -> list[str]:
        if any(p.is_relative_to(self.project.scenes) for p in paths):
            self.scene_session.files_changed(paths)
            self.load_scenes()
            return ["scenes"]
        return []

    def save_preset(self, path: Path | None = None) -> Path:
        target = path or self.preset_path
        target.write_text("schema = 1\n")
        return target

    def problems(self) -> list[Problem]:
        return list(self.scene_problems)


@pytest.fixture
def intro(tmp_path: Path) -> Project:
    """A copy of the bundled intro (scenes, music, shaders, presets) to edit."""
    return new_project(tmp_path / "intro")


@pytest.fixture
def scene_wb(intro: Project) -> Workbench:
    """A workbench over the intro copy, paused at 0."""
    engine = SceneEngine(intro)
    return Workbench(engine, Clock(engine.duration))
