"""Shadows from the sun: depth maps seen from the sun, which the planet and ship shaders read.

Each frame, before the scene, planets and ships are drawn into a square depth texture
(`shadows.resolution`) through an orthographic projection along the sunlight, with the same
vertex shaders as in the scene (the slots "planet_caster" and "ship_caster": planet.frag and
ship.frag with SHADOW_CASTER defined, which leaves them nothing to do), so the vertices, relief
displacement included, are exactly the scene's. The map covers the bounding
sphere of the view frustum from the camera out to `shadows.distance`, snapped to whole texels
(no shimmer while the camera moves), and reaches SHADOW_REACH units towards the sun, so that a
planet or ship outside the view still shadows what is in it. `shaders/lib/shadow.glsl` samples
it with a normal offset (`shadows.bias`, texels), a 4x4 PCF (`shadows.softness`, texels) and
`shadows.strength`.

Two maps of the same projection: one of every caster, which ships read (ship on ship, planet on
ship), and one of every caster but the planets, which planets read with no bias. A planet
shadowing itself is left to its Phong shading (its relief's normal): under a low sun, as at
sunrise, its own depth in a map varies by many texels' worth across a texel, so the bias that
keeps acne off its ground would lift the ground above a landed ship and lose the ship's long
shadow, the one a viewer looks for.

The matrix is computed in float64 from the frame's float32 matrices (the player's
render/shadows.c does the same in double), then handed to GL as float32.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import replace

import moderngl
import numpy as np
from pyglm import glm

from sandbox.core.params import ParamSpec, Registry
from sandbox.render.frame import NEAR, Frame, Programs, set_uniforms

SHADOW_PARAMS = [
    ParamSpec("shadows.resolution", "int", 2048, 256, 4096, "Shadow map size (texels)"),
    ParamSpec("shadows.distance", "float", 30.0, 1.0, 500.0, "Shadowed distance from the camera"),
    ParamSpec("shadows.bias", "float", 1.5, 0.0, 10.0, "Shadow bias (texels)"),
    ParamSpec("shadows.softness", "float", 1.5, 0.0, 8.0, "Shadow softness (PCF radius, texels)"),
    ParamSpec("shadows.strength", "float", 0.85, 0.0, 1.0, "Shadow strength"),
]
SHADOW_REACH = 200.0  # how far towards the sun casters are taken in, units
SHADOW_UNIT = 6  # texture unit of the map of every caster (flare.py uses 5, objects 0..)
GROUND_UNIT = 7  # texture unit of the map without the planets
# The program slots that sample a map: which unit each reads, and whether shadows.bias applies.
RECEIVERS = {"planet": (GROUND_UNIT, False), "ship": (SHADOW_UNIT, True)}


Vec = tuple[float, float, float]


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _scaled(a: Vec, k: float) -> Vec:
    return (a[0] * k, a[1] * k, a[2] * k)


def _unit(a: Vec) -> Vec:
    return _scaled(a, 1.0 / math.sqrt(_dot(a, a)))


def shadow_matrix(frame: Frame, resolution: int, distance: float) -> tuple[np.ndarray, float]:
    """(world → shadow clip matrix, float64 4x4 row-major; world units per texel).

    Plain float arithmetic in a fixed order (no numpy reductions), as render/shadows.c does.
    """
    proj, view = frame.proj, frame.view
    tan_x, tan_y = 1.0 / float(proj[0][0]), 1.0 / float(proj[1][1])
    forward = (-float(view[0][2]), -float(view[1][2]), -float(view[2][2]))
    # The frustum slice [NEAR, distance] in its bounding sphere (the centre moves out along
    # the view as the slice widens, and never past its far end).
    k2 = tan_x * tan_x + tan_y * tan_y
    along = min(0.5 * (distance + NEAR) * (1.0 + k2), distance)
    radius = math.sqrt((distance - along) * (distance - along) + distance * distance * k2)
    cam = frame.camera_pos
    centre = tuple(float(cam[i]) + forward[i] * along for i in range(3))
    light = _unit(tuple(float(c) for c in frame.light_dir))
    up: Vec = (0.0, 1.0, 0.0) if abs(light[1]) < 0.99 else (1.0, 0.0, 0.0)
    right = _unit(_cross(up, light))
    up = _cross(light, right)
    # Snap the centre to whole texels across the light, so the map's texels stay put.
    texel = 2.0 * radius / resolution
    for axis in (right, up):
        offset = _dot(axis, centre)
        shift = math.floor(offset / texel) * texel - offset
        centre = tuple(centre[i] + axis[i] * shift for i in range(3))
    depth = SHADOW_REACH + radius
    matrix = np.zeros((4, 4))
    matrix[0] = (*_scaled(right, 1.0 / radius), -_dot(right, centre) / radius)
    matrix[1] = (*_scaled(up, 1.0 / radius), -_dot(up, centre) / radius)
    # z: -1 at SHADOW_REACH towards the sun from the centre, +1 at `radius` beyond it.
    matrix[2] = (
        *_scaled(light, -2.0 / depth),
        2.0 * (SHADOW_REACH + _dot(light, centre)) / depth - 1.0,
    )
    matrix[3, 3] = 1.0
    return matrix, texel


def matrix_bytes(matrix: np.ndarray) -> bytes:
    """A row-major float64 4x4 as GL wants it: float32, column-major."""
    return np.ascontiguousarray(matrix.T, dtype=np.float32).tobytes()


class ShadowRenderer:
    """The shadow map, its framebuffer, and the uniforms the receivers read."""

    def __init__(self, ctx: moderngl.Context, programs: Programs, registry: Registry):
        self.ctx = ctx
        self.registry = registry
        for receiver in RECEIVERS:
            sets = programs.sets(receiver)  # what the receiver's own draw code writes
            programs.add(f"{receiver}_caster", receiver, {"SHADOW_CASTER": "1"}, sets=sets)
        # unit -> (depth texture, its framebuffer): every caster, and every caster but planets
        self.maps: dict[int, tuple[moderngl.Texture, moderngl.Framebuffer]] = {}
        # Bound while the map itself is drawn (a texture may not be read and written at once)
        # and when shadows are off: a sampler2DShadow must always see a depth texture.
        self._lit = self._depth_texture((1, 1), np.ones(1, dtype=np.float32).tobytes())
        self._uniforms: dict = {}

    def _depth_texture(self, size: tuple[int, int], data: bytes | None = None):
        texture = self.ctx.depth_texture(size, data)
        texture.compare_func = "<="
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        return texture

    @property
    def enabled(self) -> bool:
        return float(self.registry.values["shadows.strength"]) > 0.0

    def render(
        self,
        frame: Frame,
        target: moderngl.Framebuffer,
        programs: Programs,
        draw_planets: Callable[[Frame], int],
        draw_others: Callable[[Frame], int],
        more_receivers: Iterable[str] = (),
    ) -> int:
        """Draw the maps (`draw_planets` and `draw_others` draw the casters into the bound
        framebuffer for a frame seen from the sun), bind `target` again and give the
        RECEIVERS programs their uniforms, and the slots `more_receivers` (shader objects,
        which may include lib/shadow.glsl) those of the full map, as ships read it. Returns
        the casters' draw calls."""
        values = self.registry.values
        calls = 0
        uniforms = {"u_shadow_strength": 0.0}
        if self.enabled:
            resolution = int(values["shadows.resolution"])
            matrix, texel = shadow_matrix(frame, resolution, float(values["shadows.distance"]))
            caster = replace(frame, view=glm.mat4(*matrix.T.flatten()), proj=glm.mat4(1.0))
            for unit in (SHADOW_UNIT, GROUND_UNIT):
                self._lit.use(unit)  # no map is bound while it is written
            for unit, draws in (
                (SHADOW_UNIT, (draw_planets, draw_others)),
                (GROUND_UNIT, (draw_others,)),
            ):
                fbo = self._map(unit, resolution)[1]
                fbo.use()
                fbo.clear(depth=1.0)
                self.ctx.enable_only(moderngl.DEPTH_TEST)  # every face casts: no culling
                calls += sum(draw(caster) for draw in draws)
            target.use()
            uniforms.update(
                u_shadow_matrix=matrix_bytes(matrix),
                u_shadow_texel=texel,
                u_shadow_softness=float(values["shadows.softness"]),
                u_shadow_strength=float(values["shadows.strength"]),
            )
        for unit in (SHADOW_UNIT, GROUND_UNIT):
            (self.maps[unit][0] if self.enabled else self._lit).use(unit)
        bias = float(values["shadows.bias"])
        others = {name: (SHADOW_UNIT, 1.0) for name in more_receivers}
        for name, (unit, biased) in {**RECEIVERS, **others}.items():
            program = programs.use(name)[0]
            set_uniforms(
                program, {**uniforms, "u_shadow_map": unit, "u_shadow_bias": bias * biased}
            )
        return calls

    def _map(self, unit: int, resolution: int) -> tuple[moderngl.Texture, moderngl.Framebuffer]:
        """The map of `unit` at `resolution` texels a side (made again when that changes)."""
        made = self.maps.get(unit)
        if made is None or made[0].size != (resolution, resolution):
            self._release_map(unit)
            texture = self._depth_texture((resolution, resolution))
            made = self.maps[unit] = (texture, self.ctx.framebuffer(depth_attachment=texture))
        return made

    def _release_map(self, unit: int) -> None:
        texture, fbo = self.maps.pop(unit, (None, None))
        if fbo is not None:
            fbo.release()
        if texture is not None:
            texture.release()

    def release_map(self) -> None:
        for unit in list(self.maps):
            self._release_map(unit)

    def release(self) -> None:
        self.release_map()
        self._lit.release()
