"""Lens flare: drawn when the sun is in view, dimmed by what hides it (read from the depth, in
a multisampled target as in a single-sampled one), none when the sun is behind the camera, and
the same pixels every time."""

from __future__ import annotations

import numpy as np
import pytest
from pyglm import glm

from sandbox.core.params import Registry
from sandbox.core.project import Project, bundled_project_dir
from sandbox.gl.offscreen import Offscreen
from sandbox.render.scene import SceneRenderer
from sandbox.timeline.state import CameraState, PlanetState, SceneRef, SunState, WorldState

pytestmark = pytest.mark.gl

W, H = 160, 90
SUN_DIRECTION = tuple(glm.normalize(glm.vec3(0.3, 0.15, -1.0)))


def world(occluder_radius: float = 0.0, sun_direction=SUN_DIRECTION) -> WorldState:
    """The camera at the origin looking down -z; a planet of `occluder_radius` towards the sun."""
    objects = {}
    if occluder_radius > 0.0:
        centre = tuple(4.0 * c for c in SUN_DIRECTION)
        objects["rock"] = PlanetState(
            id="rock", type="planet", position=centre, rotation=(0.0, 0.0, 0.0), scale=1.0,
            opacity=1.0, visible=True, texture="mars", radius=occluder_radius, clouds=False,
        )  # fmt: skip
    return WorldState(
        time=0.0,
        scene=SceneRef(0, "test", 0.0, 10.0),
        camera=CameraState((0.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), 60.0),
        sun=SunState(sun_direction, 400.0, 8.0, 1.0),
        music_start=None,
        objects=objects,
    )


@pytest.fixture
def renderer(ctx):
    # No baked textures: the sun's fallback texture is clear, so what lights the sky is the flare.
    scene = SceneRenderer(ctx, Project(bundled_project_dir()), Registry(), {})
    scene.reload_all()
    assert scene.problems() == []
    yield scene
    scene.release()


def draw(ctx, renderer: SceneRenderer, state: WorldState, samples: int = 4) -> np.ndarray:
    target = Offscreen(ctx, (W, H), samples=samples)
    try:
        target.use()
        renderer.render(state, (W, H))
        return target.read().astype(np.int64)
    finally:
        target.release()


def flare_light(ctx, renderer: SceneRenderer, state: WorldState, samples: int = 4) -> int:
    """The light the flare adds: the frame minus the same frame with the flare off."""
    lit = draw(ctx, renderer, state, samples)
    registry = renderer.registry
    saved = {i: registry.values[i] for i in ("flare.glare", "flare.ghost_strength")}
    for name in saved:
        registry.set(name, 0.0)
    try:
        dark = draw(ctx, renderer, state, samples)
    finally:
        for name, value in saved.items():
            registry.set(name, value)
    assert (lit >= dark).all(), "the flare only adds light"
    return int((lit - dark).sum())


@pytest.mark.parametrize("samples", [4, 0])
def test_flare_dims_as_the_sun_is_hidden(ctx, renderer, samples):
    open_sky = flare_light(ctx, renderer, world(), samples)
    # The sun's radius is 8/400 of its distance: 4 units away that is 0.08 units.
    partly = flare_light(ctx, renderer, world(occluder_radius=0.06), samples)
    hidden = flare_light(ctx, renderer, world(occluder_radius=0.5), samples)
    print(
        f"samples={samples}: flare light open {open_sky}, partly hidden {partly}, hidden {hidden}"
    )
    assert open_sky > 0
    assert 0 < partly < 0.9 * open_sky
    assert hidden == 0


def test_flare_draws_ghosts_along_the_line_through_the_centre(ctx, renderer):
    lit = draw(ctx, renderer, world())
    registry = renderer.registry
    registry.set("flare.ghost_strength", 0.0)
    try:
        glare_only = draw(ctx, renderer, world())
    finally:
        registry.set("flare.ghost_strength", 0.25)
    ghosts = (lit - glare_only).sum(axis=2)
    assert ghosts.sum() > 0
    # The sun is up and to the right: the chain crosses the centre to the lower left.
    rows, cols = np.nonzero(ghosts)
    assert cols.min() < W / 2 < cols.max() and rows.min() < H / 2 < rows.max()
    assert ghosts[H // 2 :, : W // 2].sum() > 0  # lower left (rows run top to bottom)


def test_no_flare_with_the_sun_behind_the_camera(ctx, renderer):
    behind = tuple(-c for c in SUN_DIRECTION)
    assert flare_light(ctx, renderer, world(sun_direction=behind)) == 0


def test_flare_is_deterministic(ctx, renderer):
    state = world(occluder_radius=0.06)
    assert np.array_equal(draw(ctx, renderer, state), draw(ctx, renderer, state))
