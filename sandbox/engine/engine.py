"""The engine: everything a frame needs, as a function of (time, parameters, files).

One engine serves every face of the sandbox — the live window, `play`, offline `render` and the
headless checks — so there is one rendering code path. It owns the parameter registry, the bake
cache (textures), the scene renderer (3D objects) and the last good timeline, and routes file
changes to exactly the pieces that read the changed file. GL calls happen only on the thread
that calls its methods (the main thread).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import moderngl

from sandbox.audio.midi import Song, load_midi
from sandbox.core.errors import MidiError, Problem, SandboxError, SceneError
from sandbox.core.params import SANDBOX_OWNER, Registry, Value, parse_assignment
from sandbox.core.project import Project, outside, outside_message
from sandbox.files.presets import Preset, apply_preset, load_preset, save_preset
from sandbox.files.scene_session import ExpectWrite, SceneSession
from sandbox.files.scenes import unknown_textures
from sandbox.gl.offscreen import Offscreen
from sandbox.gl.timings import FrameTimer
from sandbox.render.bake import BakeCache
from sandbox.render.scene import SceneRenderer
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.keys import key_problems, typed_value
from sandbox.timeline.state import CameraState, WorldState

PREWARM_SIZE = (64, 36)


@dataclass
class FrameStats:
    """What the last frame cost, for the stats panel and the benchmarks."""

    draw_calls: int = 0
    bakes: list[str] = field(default_factory=list)
    reloads: list[str] = field(default_factory=list)


class Engine:
    """Loads a project and draws it at any time t into the bound framebuffer."""

    def __init__(
        self,
        ctx: moderngl.Context,
        project: Project,
        preset: Path | None = None,
        overrides: Iterable[str] = (),
        expect_write: ExpectWrite | None = None,
    ):
        """`expect_write` is the file watcher's (the live window's): told of each scene file
        the engine's scene session is about to write, so that our saves are not news."""
        self.ctx = ctx
        self.project = project
        self.registry = Registry()
        # Per-pass times of every frame (`render` begins one); the window adds its panel.
        self.timings = FrameTimer.for_context(ctx)
        self.bakes = BakeCache(ctx, project, self.registry, self.timings)
        self.renderer = SceneRenderer(
            ctx, project, self.registry, lambda: self.bakes.textures, self.timings
        )
        self.preset_path = preset or project.default_preset
        self.preset = Preset()
        self.preset_problems: list[Problem] = []
        self.preset_warnings: list[Problem] = []  # ids the registry does not know (kept)
        self.overrides = list(overrides)
        self.timeline: Timeline | None = None
        self.scene_problems: list[Problem] = []
        # The scene files' texts, each parsed once; the window's timeline edits change them
        # (unsaved until written) and loading reads them instead of the files.
        self.scene_session = SceneSession(project.scenes, expect_write)
        self.reference_problems: list[Problem] = []  # scenes naming textures that do not exist
        self.key_problems: list[Problem] = []  # keys the parameters' declarations refuse
        self.animated: tuple[str, ...] = ()  # ids whose keys are valid: moved every frame
        self.held: set[str] = set()  # ids a controller is recording: their live value is drawn
        self.song: Song | None = None
        self.music_problems: list[Problem] = []
        self.stats = FrameStats()

    # -- loading ---------------------------------------------------------------------------
    def load(self) -> None:
        """Declare every parameter, apply the preset and overrides, build programs and scenes."""
        self.registry.claim(SANDBOX_OWNER, SceneRenderer.param_specs())
        self.bakes.discover()
        # Every program declares its @param lines before the preset and the overrides set
        # them: the object programs, and those of the scenes' shader objects.
        self.renderer.reload_all()
        self.load_music()
        self.load_scenes()
        self.load_preset(self.preset_path)
        for assignment in self.overrides:
            self.registry.set(*parse_assignment(assignment, self.registry))
        self.check_references()

    def prewarm(self) -> None:
        """Draw the middle of every scene once into a tiny target, so that drivers which
        compile shader variants at first use (llvmpipe does, ~0.1 s each) do it now rather
        than as a dropped frame at the first scene change. For faces that play in real time
        (the window); headless commands need not pay for it."""
        if self.timeline is None:
            return
        previous = self.ctx.fbo
        target = Offscreen(self.ctx, PREWARM_SIZE)
        target.use()
        for scene in self.timeline.scenes:
            self.render(0.5 * (scene.start + scene.end), PREWARM_SIZE)
        if previous is not None:
            previous.use()
        target.release()

    def load_preset(self, path: Path) -> None:
        """Apply a preset; a broken one is reported and leaves the current values alone."""
        self.preset_problems = []
        self.preset_warnings = []
        if not path.exists() and path == self.project.default_preset:
            return  # a new project may have no preset yet: defaults are fine
        try:
            preset = load_preset(path, self.registry)
        except SandboxError as exc:
            self.preset_problems = [exc.problem]
            return
        apply_preset(preset, self.registry)
        self.preset = preset
        self.preset_path = path
        self.preset_warnings = list(preset.warnings)

    def save_preset(self, path: Path | None = None) -> Path:
        target = path or self.preset_path
        save_preset(target, self.registry, self.preset.unknown)
        self.preset = load_preset(target, self.registry)
        self.preset_path = target
        return target

    def load_music(self) -> None:
        midi = self.project.music_file
        self.music_problems = []
        if not midi.exists():
            self.song = self.renderer.song = None
            return
        real = outside(midi, self.project.root)
        if real is not None:  # the last good song stays, as for a file that does not parse
            self.music_problems = [Problem(str(midi), 0, outside_message(real))]
            return
        try:
            self.song = load_midi(midi)
        except MidiError as exc:
            self.music_problems = [exc.problem]
        self.renderer.song = self.song

    def load_scenes(self) -> bool:
        """(Re)load scenes/*.toml; on failure keep the last good timeline and keep the error."""
        bar_beat = self.song.tempo_map.bar_beat_to_seconds if self.song else None
        try:
            timeline = self.scene_session.load(bar_beat)
        except SceneError as exc:
            self.scene_problems = list(getattr(exc, "problems", None) or [exc.problem])
            return False
        self.timeline = timeline
        self.scene_problems = []
        self.renderer.sync_objects(timeline, self.bakes.names)
        self.check_keys()
        return True

    def check_references(self) -> None:
        """What the scenes name that the shaders do not give (a planet's texture); asked again
        after every change to either."""
        timeline, passes = self.timeline, self.bakes.passes
        self.reference_problems = unknown_textures(timeline, passes) if timeline else []
        self.check_keys()

    def check_keys(self) -> None:
        """Which parameters the keys may move, against the declarations now (a shader's
        @param lines can change under them); the rest are `key_problems`."""
        tracks = self.timeline.keys if self.timeline else {}
        specs = self.registry.specs
        found = {pid: key_problems({pid: track}, specs) for pid, track in tracks.items()}
        self.key_problems = [p for problems in found.values() for p in problems]
        self.animated = tuple(pid for pid, problems in found.items() if not problems)

    # -- live changes ----------------------------------------------------------------------
    def files_changed(self, paths: set[Path]) -> list[str]:
        """Route changed files to what reads them; returns what was reloaded (for the log)."""
        paths = {p.resolve() for p in paths}
        project = self.project
        reloaded: list[str] = []
        shaders = {p for p in paths if p.is_relative_to(project.shaders.resolve())}
        if shaders:
            reloaded += [f"texture {n}" for n in self.bakes.files_changed(shaders)]
            if self.renderer.files_changed(shaders):
                reloaded.append("objects")
            if self.timeline is not None and self.renderer.sync_objects(
                self.timeline, self.bakes.names
            ):
                reloaded.append("shader objects")
        music = {p for p in paths if p.is_relative_to(project.music.resolve())}
        if music:
            self.load_music()
            reloaded.append("music")
        if music or any(p.is_relative_to(project.scenes.resolve()) for p in paths):
            self.scene_session.files_changed(paths)  # outside saves: their new texts
            self.load_scenes()
            reloaded.append("scenes")
        if self.preset_path.resolve() in paths:
            reloaded.append("preset on disk changed (not reloaded: use Load)")
        self.check_references()
        self.stats.reloads = reloaded
        return reloaded

    def reload_everything(self) -> None:
        """F5: rebuild every program and texture, reread scenes and music."""
        self.bakes.discover()
        self.bakes.invalidate_all()
        self.renderer.reload_all()
        self.load_music()
        self.scene_session.files_changed()
        self.load_scenes()
        self.check_references()

    def problems(self) -> list[Problem]:
        """Every current error, from shaders, scenes, presets and music, each once (a broken
        library file breaks every program that includes it, with the same message)."""
        found = [
            *self.bakes.problems(),
            *self.renderer.problems(),
            *self.scene_problems,
            *self.reference_problems,
            *self.key_problems,
            *self.preset_problems,
            *self.music_problems,
        ]
        return list(dict.fromkeys(found))

    def warnings(self) -> list[Problem]:
        """Things worth showing that are not errors (a preset's unknown ids, kept on save)."""
        return [*self.preset_warnings, *self.renderer.warnings()]

    def release(self) -> None:
        """Free every GL object the engine made (textures, programs, meshes)."""
        self.bakes.release()
        self.renderer.release()
        self.timings.release()

    # -- frames ----------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        return self.timeline.duration if self.timeline else 0.0

    def animated_values(self, t: float) -> dict[str, Value]:
        """The value at t of every parameter with valid keys (the keys refused by
        `key_problems` leave their parameter at its tuned value)."""
        if self.timeline is None:
            return {}
        tracks, specs = self.timeline.keys, self.registry.specs
        return {
            pid: typed_value(specs[pid], tracks[pid].value(t))
            for pid in self.animated
            if pid not in self.held
        }

    def world(self, t: float) -> WorldState | None:
        return self.timeline.evaluate(t) if self.timeline else None

    def render(
        self, t: float, size: tuple[int, int], camera: CameraState | None = None
    ) -> FrameStats:
        """Bake what is dirty, then draw time t into the bound framebuffer (viewport = size).

        Begins a frame of `timings`: its sections run until the next `render`."""
        self.timings.begin_frame()
        self.stats.bakes = self.bakes.update()
        world = self.world(t)
        self.ctx.viewport = (0, 0, *size)
        if world is None:
            self.ctx.clear(0.0, 0.0, 0.0, 1.0)
            self.stats.draw_calls = 0
        else:
            # After the bakes: an animated value never reaches a baked texture.
            with self.registry.animated(self.animated_values(t)):
                self.renderer.render(world, size, camera)
            self.stats.draw_calls = self.renderer.draw_calls
        return self.stats
