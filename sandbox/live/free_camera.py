"""Free camera: orbit and zoom around the scripted camera's target, without touching the script.

Pure math (no ImGui, no GL): the window turns mouse drags into `orbit` and wheel steps into
`zoom`; while active, `state()` replaces the scripted camera for drawing only. It starts from
the scripted camera's own position, so taking over never makes the picture jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sandbox.timeline.state import CameraState, Vec3

DEGREES_PER_PIXEL = 0.3
ZOOM_PER_STEP = 0.9  # each wheel notch brings the camera 10 % closer
PITCH_LIMIT = 89.0  # degrees: stay off the poles, where look-at with up = y degenerates
DISTANCE_RANGE = (0.05, 5000.0)


@dataclass
class FreeCamera:
    """Spherical coordinates (yaw, pitch, distance) around `target`; inactive until taken over."""

    active: bool = False
    target: Vec3 = (0.0, 0.0, 0.0)
    yaw: float = 0.0  # degrees about y, 0 looks from +z
    pitch: float = 0.0  # degrees above the target's horizon
    distance: float = 10.0
    fov: float = 60.0

    def take_over(self, scripted: CameraState) -> None:
        """Become active at the scripted camera's position, looking at its target."""
        dx, dy, dz = (p - t for p, t in zip(scripted.position, scripted.target, strict=True))
        distance = math.sqrt(dx * dx + dy * dy + dz * dz) or 1.0
        self.target = scripted.target
        self.distance = _clamp(distance, *DISTANCE_RANGE)
        self.yaw = math.degrees(math.atan2(dx, dz))
        self.pitch = _clamp(math.degrees(math.asin(dy / distance)), -PITCH_LIMIT, PITCH_LIMIT)
        self.fov = scripted.fov
        self.active = True

    def orbit(self, dx_pixels: float, dy_pixels: float) -> None:
        """Turn around the target: drag right turns the view right, drag down looks from above."""
        self.yaw = (self.yaw - dx_pixels * DEGREES_PER_PIXEL) % 360.0
        self.pitch = _clamp(self.pitch + dy_pixels * DEGREES_PER_PIXEL, -PITCH_LIMIT, PITCH_LIMIT)

    def zoom(self, steps: float) -> None:
        """Move closer (positive steps) or further away (negative)."""
        self.distance = _clamp(self.distance * ZOOM_PER_STEP**steps, *DISTANCE_RANGE)

    def state(self) -> CameraState:
        """The camera to draw with while active."""
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        offset = (
            self.distance * math.cos(pitch) * math.sin(yaw),
            self.distance * math.sin(pitch),
            self.distance * math.cos(pitch) * math.cos(yaw),
        )
        position = tuple(t + o for t, o in zip(self.target, offset, strict=True))
        return CameraState(position, self.target, (0.0, 1.0, 0.0), self.fov)  # type: ignore[arg-type]


def _clamp(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)
