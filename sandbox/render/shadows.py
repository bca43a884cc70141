"""Shadows from the sun: a depth map seen from the sun, which the planet and ship shaders read.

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

The matrix is computed in float64 from the frame's float32 matrices (the player's
render_shadows.c does the same in double), then handed to GL as float32.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import replace

import moderngl
import numpy as np
from pyglm import glm

from sandbox.params import ParamSpec, Registry
from sandbox.render.frame import NEAR, Frame, Programs, set_uniforms

SHADOW_PARAMS = [
    ParamSpec("shadows.resolution", "int", 2048, 256, 4096, "Shadow map size (texels)"),
    ParamSpec("shadows.distance", "float", 30.0, 1.0, 500.0, "Shadowed distance from the camera"),
    ParamSpec("shadows.bias", "float", 1.5, 0.0, 10.0, "Shadow bias (texels)"),
    ParamSpec("shadows.softness", "float", 1.5, 0.0, 8.0, "Shadow softness (PCF radius, texels)"),
    ParamSpec("shadows.strength", "float", 0.85, 0.0, 1.0, "Shadow strength"),
]
SHADOW_REACH = 200.0  # how far towards the sun casters are taken in, units
SHADOW_UNIT = 6  # texture unit of the shadow map (flare.py uses 5, objects 0..)
RECEIVERS = ("planet", "ship")  # the program slots that sample the map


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

    Plain float arithmetic in a fixed order (no numpy reductions), as render_shadows.c does.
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
        self.map: moderngl.Texture | None = None
        self._fbo: moderngl.Framebuffer | None = None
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
        draw_casters: Callable[[Frame], int],
        more_receivers: Iterable[str] = (),
    ) -> int:
        """Draw the map with `draw_casters(frame seen from the sun)`, bind `target` again and
        give the RECEIVERS programs (and the slots `more_receivers`: shader objects, which may
        include lib/shadow.glsl) their uniforms. Returns the casters' draw calls."""
        values = self.registry.values
        receivers = [programs.use(name)[0] for name in (*RECEIVERS, *more_receivers)]
        calls = 0
        shadow = {"u_shadow_map": SHADOW_UNIT, "u_shadow_strength": 0.0}
        if self.enabled:
            resolution = int(values["shadows.resolution"])
            if self.map is None or self.map.size != (resolution, resolution):
                self.release_map()
                self.map = self._depth_texture((resolution, resolution))
                self._fbo = self.ctx.framebuffer(depth_attachment=self.map)
            matrix, texel = shadow_matrix(frame, resolution, float(values["shadows.distance"]))
            self._lit.use(SHADOW_UNIT)  # the map is not bound while it is written
            assert self._fbo is not None
            self._fbo.use()
            self._fbo.clear(depth=1.0)
            self.ctx.enable_only(moderngl.DEPTH_TEST)  # every face casts: no culling
            caster = replace(frame, view=glm.mat4(*matrix.T.flatten()), proj=glm.mat4(1.0))
            calls = draw_casters(caster)
            target.use()
            shadow.update(
                u_shadow_matrix=matrix_bytes(matrix),
                u_shadow_texel=texel,
                u_shadow_bias=float(values["shadows.bias"]),
                u_shadow_softness=float(values["shadows.softness"]),
                u_shadow_strength=float(values["shadows.strength"]),
            )
        (self.map if self.enabled and self.map is not None else self._lit).use(SHADOW_UNIT)
        for program in receivers:
            set_uniforms(program, shadow)
        return calls

    def release_map(self) -> None:
        if self._fbo is not None:
            self._fbo.release()
        if self.map is not None:
            self.map.release()
        self._fbo = self.map = None

    def release(self) -> None:
        self.release_map()
        self._lit.release()
