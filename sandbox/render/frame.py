"""What every object's draw code shares in one frame: matrices, camera, light, programs."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
from pyglm import glm

from sandbox.audio.music_clock import SILENCE, MusicValues, as_floats
from sandbox.core.errors import Problem
from sandbox.core.params import Registry
from sandbox.gl.background import BackgroundBuilder, Job, describe_failure
from sandbox.gl.draw_state import DrawState, Recorder
from sandbox.gl.programs import Expander, Prepared, ProgramSlot, error_program
from sandbox.gl.raw import context_loader
from sandbox.gl.source import expand
from sandbox.render.program_params import ProgramParams
from sandbox.timeline.state import Vec3

# Scene scale: planets are a few units, ships 0.05–0.3; the sun sits at SUN_DISTANCE in front
# of the far plane. A 24-bit depth buffer over 0.02..1000 resolves ~1 cm at 20 units.
NEAR = 0.02
FAR = 1000.0
SUN_DISTANCE = 0.9 * FAR
# A swap's build on the GL thread slower than this share of the worker's, and than the floor
# (tiny programs take a millisecond either way): the cache missed.
CACHE_MISSED, CACHE_MISSED_FLOOR_S = 0.5, 0.02


@dataclass(frozen=True)
class Frame:
    """Per-frame values; `uniforms` holds those every object program reads."""

    view: glm.mat4
    proj: glm.mat4
    camera_pos: Vec3
    light_dir: Vec3
    light_color: Vec3  # colour × intensity
    ambient_light: Vec3
    time: float
    resolution: tuple[int, int] = (1, 1)  # the target's size in pixels
    music: MusicValues = SILENCE

    @property
    def uniforms(self) -> dict[str, Any]:
        return {
            "u_view": self.view.to_bytes(),
            "u_proj": self.proj.to_bytes(),
            "u_camera_pos": self.camera_pos,
            "u_light_dir": self.light_dir,
            "u_light_color": self.light_color,
            "u_ambient_light": self.ambient_light,
            "u_time": self.time,
            "u_resolution": tuple(float(v) for v in self.resolution),
            "u_beat": self.music.beat,
            "u_bar": self.music.bar,
            "u_channel": as_floats(self.music),
            "u_near": NEAR,
            "u_far": FAR,
        }


@dataclass
class _Recording:
    """A slot's draws recorded for its background build: in the frame after the save's."""

    job: Job
    armed: bool = False  # recording (from the first frame start after the save)
    states: set[DrawState] = field(default_factory=set)

    def give(self) -> None:
        self.job.give_states(tuple(self.states))


class Programs:
    """The object program slots, their `@param` parameters, and the magenta stand-in for a
    slot that never compiled.

    A save rebuilds the slots that read the file without stalling the view: each one's new
    text is compiled and linked on a worker thread first (sandbox.gl.background), the slot
    drawing with its last good program meanwhile; at the top of the frame after the worker is
    through, the slot builds the same text on the GL thread, which the driver's shader cache
    serves in milliseconds, and swaps (one slot a frame). The draws of the last good program in
    the frame after the save are recorded (`drawing`, sandbox.gl.draw_state), and the worker
    draws the new program with those states too, so that a driver compiling shader variants at
    the first draw (llvmpipe) does that there as well. Where no worker context can be made,
    one console line says so and the slots are built one a frame on the GL thread, as before
    (`background_builds = False` chooses that too).
    """

    def __init__(self, ctx: moderngl.Context, root: Path, registry: Registry | None = None):
        self.ctx = ctx
        self.root = root
        self.slots: dict[str, ProgramSlot] = {}
        self.params = ProgramParams(registry if registry is not None else Registry())
        self.background_builds = True
        self._sets: dict[str, frozenset[str]] = {}
        self._error: moderngl.Program | None = None
        self._queued: list[str] = []  # slots a save made stale, built one a frame
        self._pending: dict[str, tuple[Prepared, Job | None]] = {}  # their texts, their jobs
        self._built_this_frame = False  # files_changed built one before the frame's start
        self._builder: BackgroundBuilder | None = None
        self._recorder: Recorder | None = None
        self._recording: dict[str, _Recording] = {}
        self._said_failure = False
        # Per slot, the draw states the worker drew its program with before its last swap.
        self.warmed: dict[str, int] = {}

    def add(
        self,
        name: str,
        stem: str,
        defines: dict[str, str] | None = None,
        sets: Iterable[str] = (),
    ) -> ProgramSlot:
        """A slot over `shaders/objects/<stem>.vert` and `.frag`. `sets`: the uniforms its
        draw code writes besides the standard ones (a `@param` on them is refused)."""
        folder = self.root / "shaders" / "objects"
        return self.add_files(name, folder / f"{stem}.vert", folder / f"{stem}.frag", defines, sets)

    def add_files(
        self,
        name: str,
        vertex: Path,
        fragment: Path,
        defines: dict[str, str] | None = None,
        sets: Iterable[str] = (),
        expander: Expander = expand,
    ) -> ProgramSlot:
        """A slot over any two stage files (`expander` reads them: see ProgramSlot)."""
        stages = {"vertex_shader": vertex, "fragment_shader": fragment}
        slot = ProgramSlot(self.ctx, name, stages, self.root, defines, expander)
        self.slots[name] = slot
        self._sets[name] = frozenset(sets)
        return slot

    def sets(self, name: str) -> frozenset[str]:
        """The uniforms slot `name`'s draw code writes besides the standard ones."""
        return self._sets[name]

    def remove(self, name: str) -> None:
        """Drop slot `name` (its parameters go with it)."""
        slot = self.slots.pop(name, None)
        if name in self._queued:
            self._queued.remove(name)
        self._drop(name)
        if slot is not None:
            self.params.forget(slot)
            slot.release()
        self._sets.pop(name, None)

    def reload(self, name: str) -> bool:
        """Rebuild slot `name` from disk now, on this thread."""
        prepared = self.slots[name].prepare()
        return self._build(name, prepared)

    def reload_all(self) -> None:
        """Compile every slot (a failing one keeps its last good program)."""
        self._queued.clear()
        for name in list(self._pending):
            self._drop(name)
        for name in self.slots:
            self.reload(name)

    def files_changed(self, paths: Iterable[Path]) -> bool:
        """Queue the slots that read any of `paths`; True if any reads them. Their texts go to
        the worker now; without one, the first is built now and the rest one a frame."""
        paths = list(paths)
        stale = [n for n, s in self.slots.items() if any(s.uses(path) for path in paths)]
        builder = self._background()
        for name in stale:
            prepared = self.slots[name].prepare()
            if prepared is None:  # nothing to compile: a read error (shown now) or no change
                self._build(name, None)
                if name in self._queued:
                    self._queued.remove(name)
                self._drop(name)
                continue
            self._drop(name)  # a newer save's texts replace the older
            job = builder.submit(prepared.stage_texts) if builder is not None else None
            self._pending[name] = (prepared, job)
            if job is not None:
                self._recording[name] = _Recording(job)
            if name not in self._queued:
                self._queued.append(name)
        if builder is None:
            self._built_this_frame = self.build_next() is not None
        return bool(stale)

    @property
    def queued(self) -> list[str]:
        """The slots waiting for their rebuild after a save (the next frames build them)."""
        return list(self._queued)

    def start_frame(self) -> None:
        """At the top of a frame: swap in the next queued slot whose background build is
        through (without a worker: build the next one, unless the save routed just before
        this frame built one already)."""
        for name, recording in list(self._recording.items()):
            if recording.armed:  # the frame after the save's: its draws are recorded
                recording.give()
                del self._recording[name]
            else:
                recording.armed = True
        if not self._built_this_frame:
            ready = [n for n in self._queued if self._ready(n)]
            if ready:
                self._queued.remove(ready[0])
                self._swap(ready[0])
        self._built_this_frame = False

    def build_next(self) -> str | None:
        """Build the next queued slot now, waiting for its background build if one is under
        way; its name, or None when none waits."""
        if not self._queued:
            return None
        name = self._queued.pop(0)
        job = self._pending[name][1]
        if job is not None:
            recording = self._recording.pop(name, None)
            if recording is not None:
                recording.give()  # what was recorded so far: the worker waits for it
            job.done.wait()
        self._swap(name)
        return name

    def drawing(self, name: str, vao: moderngl.VertexArray, mode: int | None = None) -> None:
        """Just before slot `name` draws with `vao` (`mode`: the draw's, else the VAO's): in
        the frame after a save, the draw's state is recorded for the worker."""
        recording = self._recording.get(name)
        if recording is None or not recording.armed or self._recorder is None:
            return
        program = self.slots[name].program
        if program is None:
            return
        state = self._recorder.record(program.glo, vao.glo, vao.mode if mode is None else mode)
        if state is not None:
            recording.states.add(state)

    def _drop(self, name: str) -> None:
        """Forget slot `name`'s pending build (its worker job waits for no states)."""
        self._pending.pop(name, None)
        recording = self._recording.pop(name, None)
        if recording is not None:
            recording.job.give_states(())

    def _ready(self, name: str) -> bool:
        job = self._pending[name][1]
        return job is None or job.done.is_set()

    def _swap(self, name: str) -> None:
        prepared, job = self._pending.pop(name)
        self._recording.pop(name, None)
        if job is None:
            self._build(name, prepared)
            return
        if self._builder is not None and self._builder.failure is not None:
            self._say(self._builder.failure)  # found on the worker: this job was not built
        started = time.perf_counter()
        self._build(name, prepared)
        here = time.perf_counter() - started
        self.warmed[name] = job.replayed
        if job.linked and here > max(CACHE_MISSED * job.seconds, CACHE_MISSED_FLOOR_S):
            self._say(  # the worker's build did not reach the driver's cache
                f"the driver's shader cache did not serve {name}'s program built in the "
                f"background ({here * 1000:.0f} ms on the frame, {job.seconds * 1000:.0f} ms "
                "on the worker)"
            )

    def _build(self, name: str, prepared: Prepared | None) -> bool:
        """Build slot `name` from `prepared` (None: nothing to compile); a new program re-reads
        its `@param` lines."""
        slot = self.slots[name]
        generation = slot.generation
        swapped = prepared is not None and slot.build(prepared)
        if slot.generation != generation or not self.params.knows(name):
            self.params.sync(slot, self._sets[name])
        return swapped

    def _background(self) -> BackgroundBuilder | None:
        """The worker, started at the first save; None where builds stay on the GL thread."""
        if not self.background_builds:
            return None
        if self._builder is None:
            self._builder = BackgroundBuilder(self.ctx.info.get("GL_RENDERER", "?"))
            self._recorder = Recorder.of(context_loader(self.ctx))
        if self._builder.failure is not None:
            self._say(self._builder.failure)
            return None
        return self._builder

    def _say(self, reason: str) -> None:
        """One console line for the whole session: saves may stall the view here."""
        if not self._said_failure:
            self._said_failure = True
            print(describe_failure(reason), file=sys.stderr)

    def use(self, name: str) -> tuple[moderngl.Program, str, int, bool]:
        """(program, cache key, generation, is_error) to draw slot `name` with now; its
        `@param` values are written to it first."""
        slot = self.slots[name]
        if slot.program is not None:
            self.params.write(name, slot.program)
            return slot.program, slot.name, slot.generation, False
        if self._error is None:
            self._error = error_program(self.ctx, 3)
        return self._error, "error", 0, True

    def problems(self) -> list[Problem]:
        """Compile and `@param` problems of every slot, each once."""
        found: list[Problem] = []
        for name, slot in self.slots.items():
            found += slot.problems + self.params.problems(name)
        return list(dict.fromkeys(found))

    def warnings(self) -> list[Problem]:
        return self.params.unused(self.slots.values())

    def release(self) -> None:
        for name in list(self._pending):
            self._drop(name)
        if self._builder is not None:
            self._builder.close()
        for slot in self.slots.values():
            slot.release()
        if self._error is not None:
            self._error.release()


def set_uniforms(program: moderngl.Program, values: dict[str, Any]) -> None:
    """Write uniforms by name (bytes: raw data, e.g. a matrix; a numpy array: an array
    uniform, as many items as the compiler kept), skipping removed ones."""
    for name, value in values.items():
        member = program.get(name, None)
        if isinstance(member, moderngl.Uniform):
            if isinstance(value, bytes):
                member.write(value)
            elif isinstance(value, np.ndarray):
                member.write(value[: member.array_length * member.dimension].tobytes())
            else:
                member.value = value


# What a missing texture is replaced with: white where a surface is lit (the lighting still
# reads), the neutral element where a layer is added or blended on top.
FALLBACK_RGBA = {"sky": (0, 0, 0, 255), "clouds": (255, 255, 255, 0), "sun": (0, 0, 0, 0)}
WHITE = (255, 255, 255, 255)


TextureMap = Mapping[str, moderngl.Texture]


class TextureSource:
    """Baked textures by name, looked up at every draw (a re-bake may replace the object).

    `textures` is a live mapping, or a function returning the current one (for a source such
    as `BakeCache.textures`, which makes a new dict on every read).
    """

    def __init__(self, ctx: moderngl.Context, textures: TextureMap | Callable[[], TextureMap]):
        self.ctx = ctx
        self.textures = textures
        self._fallbacks: dict[tuple[int, ...], moderngl.Texture] = {}

    def get(self, name: str) -> moderngl.Texture:
        current = self.textures() if callable(self.textures) else self.textures
        texture = current.get(name)
        if texture is not None:
            return texture
        rgba = FALLBACK_RGBA.get(name, WHITE)
        if rgba not in self._fallbacks:
            self._fallbacks[rgba] = self.ctx.texture((1, 1), 4, bytes(rgba))
        return self._fallbacks[rgba]

    def release(self) -> None:
        for texture in self._fallbacks.values():
            texture.release()
        self._fallbacks.clear()
