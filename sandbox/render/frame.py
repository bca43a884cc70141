"""What every object's draw code shares in one frame: matrices, camera, light, programs."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import moderngl
from pyglm import glm

from sandbox.gl.programs import ProgramSlot, error_program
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

    @property
    def uniforms(self) -> dict[str, Any]:
        return {
            "u_view": self.view.to_bytes(),
            "u_proj": self.proj.to_bytes(),
            "u_camera_pos": self.camera_pos,
            "u_light_dir": self.light_dir,
            "u_light_color": self.light_color,
            "u_ambient_light": self.ambient_light,
        }


class Programs:
    """The object program slots, plus the magenta stand-in for a slot that never compiled."""

    def __init__(self, ctx: moderngl.Context, root: Path):
        self.ctx = ctx
        self.root = root
        self.slots: dict[str, ProgramSlot] = {}
        self._error: moderngl.Program | None = None

    def add(self, name: str, stem: str, defines: dict[str, str] | None = None) -> ProgramSlot:
        """A slot over `shaders/objects/<stem>.vert` and `.frag`."""
        folder = self.root / "shaders" / "objects"
        stages = {
            "vertex_shader": folder / f"{stem}.vert",
            "fragment_shader": folder / f"{stem}.frag",
        }
        slot = ProgramSlot(self.ctx, name, stages, self.root, defines)
        self.slots[name] = slot
        return slot

    def use(self, name: str) -> tuple[moderngl.Program, str, int, bool]:
        """(program, cache key, generation, is_error) to draw slot `name` with now."""
        slot = self.slots[name]
        if slot.program is not None:
            return slot.program, slot.name, slot.generation, False
        if self._error is None:
            self._error = error_program(self.ctx, 3)
        return self._error, "error", 0, True

    def release(self) -> None:
        for slot in self.slots.values():
            slot.release()
        if self._error is not None:
            self._error.release()


def set_uniforms(program: moderngl.Program, values: dict[str, Any]) -> None:
    """Write uniforms by name (bytes: raw data, e.g. a matrix), skipping removed ones."""
    for name, value in values.items():
        member = program.get(name, None)
        if isinstance(member, moderngl.Uniform):
            if isinstance(value, bytes):
                member.write(value)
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
