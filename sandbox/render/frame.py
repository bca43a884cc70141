"""What every object's draw code shares in one frame: matrices, camera, light, programs."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
from pyglm import glm

from sandbox.audio.music_clock import SILENCE, MusicValues, as_floats
from sandbox.core.errors import Problem
from sandbox.core.params import Registry
from sandbox.gl.programs import Expander, ProgramSlot, error_program
from sandbox.gl.source import expand
from sandbox.render.program_params import ProgramParams
from sandbox.timeline.state import Vec3

# Scene scale: planets are a few units, ships 0.05–0.3; the sun sits at SUN_DISTANCE in front
# of the far plane. A 24-bit depth buffer over 0.02..1000 resolves ~1 cm at 20 units.
NEAR = 0.02
FAR = 1000.0
SUN_DISTANCE = 0.9 * FAR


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


class Programs:
    """The object program slots, their `@param` parameters, and the magenta stand-in for a
    slot that never compiled.

    A saved file rebuilds the slots that read it one a frame (`files_changed` builds the first,
    `start_frame` one more at the top of each following frame), the others drawing with their
    last good program meanwhile. A driver compiles and links in the calling thread (Mesa's
    llvmpipe does, GL_KHR_parallel_shader_compile offered or not, and moderngl cannot adopt a
    program linked elsewhere), so building planet.frag's three programs at once stalled one
    frame by all three builds.
    """

    def __init__(self, ctx: moderngl.Context, root: Path, registry: Registry | None = None):
        self.ctx = ctx
        self.root = root
        self.slots: dict[str, ProgramSlot] = {}
        self.params = ProgramParams(registry if registry is not None else Registry())
        self._sets: dict[str, frozenset[str]] = {}
        self._error: moderngl.Program | None = None
        self._queued: list[str] = []  # slots a save made stale, built one a frame
        self._built_this_frame = False  # files_changed built one before the frame's start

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
        if slot is not None:
            self.params.forget(slot)
            slot.release()
        self._sets.pop(name, None)

    def reload(self, name: str) -> bool:
        """Rebuild slot `name` from disk; a new program re-reads its `@param` lines."""
        slot = self.slots[name]
        generation = slot.generation
        swapped = slot.reload()
        if slot.generation != generation or not self.params.knows(name):
            self.params.sync(slot, self._sets[name])
        return swapped

    def reload_all(self) -> None:
        """Compile every slot (a failing one keeps its last good program)."""
        self._queued.clear()
        for name in self.slots:
            self.reload(name)

    def files_changed(self, paths: Iterable[Path]) -> bool:
        """Queue the slots that read any of `paths` and build the first now; True if any
        reads them. The rest follow one a frame (`start_frame`)."""
        paths = list(paths)
        stale = [n for n, s in self.slots.items() if any(s.uses(path) for path in paths)]
        self._queued += [name for name in stale if name not in self._queued]
        self._built_this_frame = self.build_next() is not None
        return bool(stale)

    @property
    def queued(self) -> list[str]:
        """The slots waiting for their rebuild after a save (the next frames build them)."""
        return list(self._queued)

    def start_frame(self) -> None:
        """At the top of a frame: build the next queued slot, unless the save routed just
        before this frame built one already."""
        if not self._built_this_frame:
            self.build_next()
        self._built_this_frame = False

    def build_next(self) -> str | None:
        """Rebuild the next queued slot; its name, or None when none waits."""
        if not self._queued:
            return None
        name = self._queued.pop(0)
        self.reload(name)
        return name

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
