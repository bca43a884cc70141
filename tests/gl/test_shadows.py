"""Shadows from the sun: a ship darkens the ground under it (and not beside it), a ship under
another is shadowed, a planet shadows a ship behind it, lit ground has no acne, the map is fitted
in whole texels, and the same world gives the same pixels."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from pyglm import glm

from sandbox.core.params import Registry
from sandbox.core.project import Project, bundled_project_dir
from sandbox.gl.offscreen import Offscreen
from sandbox.render.scene import SceneRenderer
from sandbox.render.shadows import shadow_matrix
from sandbox.timeline.state import CameraState, PlanetState, SceneRef, SunState, WorldState
from tests.gl.test_fleets import fleet

pytestmark = pytest.mark.gl

W, H = 200, 150
GROUND = 20.0  # planet radius: its top at y = 20 is a nearly flat ground
SUN_HIGH = (0.0, 1.0, 0.0)  # straight overhead: the shadow falls right under the ship


def world(*objects, sun=SUN_HIGH, camera=(0.0, 23.0, 3.0), target=(0.0, 20.0, 0.0)) -> WorldState:
    return WorldState(
        time=0.0,
        scene=SceneRef(0, "test", 0.0, 10.0),
        camera=CameraState(camera, target, (0.0, 1.0, 0.0), 50.0),
        sun=SunState(sun, 400.0, 8.0, 0.0),  # the sun's disc and flare hidden: light only
        music_start=None,
        objects={o.id: o for o in objects},
    )


def ground(radius: float = GROUND, position=(0.0, 0.0, 0.0), id_: str = "ground") -> PlanetState:
    return PlanetState(
        id=id_, type="planet", position=position, rotation=(0.0, 0.0, 0.0), scale=1.0,
        opacity=1.0, visible=True, texture="mars", radius=radius, clouds=False,
    )  # fmt: skip


def ship_at(position, scale=0.6, id_="ship"):
    return replace(fleet(1, seeds=(5,), id_=id_, scale=scale), position=position)


@pytest.fixture
def renderer(ctx):
    scene = SceneRenderer(ctx, Project(bundled_project_dir()), Registry(), {})
    scene.registry.set("mars.relief", 0.0)  # flat ground: only shadows change its brightness
    scene.registry.set("mars.detail", 0.0)
    scene.registry.set("mars.atmosphere", (0.0, 0.0, 0.0))
    scene.registry.set("exhaust.intensity", 0.0)
    scene.registry.set("dust.intensity", 0.0)
    scene.reload_all()
    assert scene.problems() == []
    yield scene
    scene.release()


def draw(ctx, renderer, state, strength: float | None = None) -> np.ndarray:
    if strength is not None:
        renderer.registry.set("shadows.strength", strength)
    target = Offscreen(ctx, (W, H))
    try:
        target.use()
        renderer.render(state, (W, H))
        return target.read().astype(np.int64).sum(axis=2)
    finally:
        target.release()
        renderer.registry.set(
            "shadows.strength", renderer.registry.specs["shadows.strength"].default
        )


def project(renderer, state, point) -> tuple[int, int]:
    """(row, column) of a world point in the frame (rows top to bottom)."""
    frame = renderer.frame(state, (W, H), None)
    clip = frame.proj * frame.view * glm.vec4(*point, 1.0)
    ndc = clip / clip.w
    return int((1.0 - ndc.y) * 0.5 * H), int((ndc.x + 1.0) * 0.5 * W)


def test_a_ship_shadows_the_ground_under_it_not_beside_it(ctx, renderer):
    state = world(ground(), ship_at((0.0, 20.6, 0.0)))
    lit, unlit = draw(ctx, renderer, state), draw(ctx, renderer, state, strength=0.0)
    bare = draw(ctx, renderer, world(ground()))
    # Ground just in front of the ship (towards the camera) is in its shadow, seen past its rim;
    # ground well to the side is not.
    row, col = project(renderer, state, (0.0, 20.0, 0.75))
    side_row, side_col = project(renderer, state, (2.0, 20.0, 0.0))
    under = lit[row - 1 : row + 2, col - 1 : col + 2].mean()
    beside = lit[side_row - 1 : side_row + 2, side_col - 1 : side_col + 2].mean()
    print(f"ground under the ship {under:.0f}, beside it {beside:.0f}")
    assert bare[row, col] == unlit[row, col], "the ship itself does not cover that spot"
    assert under < 0.7 * unlit[row - 1 : row + 2, col - 1 : col + 2].mean()
    assert beside == pytest.approx(
        bare[side_row - 1 : side_row + 2, side_col - 1 : side_col + 2].mean(), abs=3
    )


def test_lit_ground_has_no_acne(ctx, renderer):
    # Sun low over the ground (grazing light is where self-shadowing shows first).
    sun = tuple(glm.normalize(glm.vec3(0.0, 0.35, -1.0)))
    state = world(ground(), sun=sun)
    lit, unlit = draw(ctx, renderer, state), draw(ctx, renderer, state, strength=0.0)
    planet = unlit > 0
    assert planet.mean() > 0.3
    assert np.abs(lit - unlit)[planet].max() <= 3


def test_a_ship_under_another_is_shadowed(ctx, renderer):
    lower = ship_at((0.0, 21.0, 0.0), id_="lower")
    upper = ship_at((0.0, 22.0, 0.0), scale=1.2, id_="upper")
    state = world(ground(), lower, upper, camera=(0.0, 21.2, 4.0), target=(0.0, 21.0, 0.0))
    alone = world(ground(), lower, camera=(0.0, 21.2, 4.0), target=(0.0, 21.0, 0.0))
    row, col = project(renderer, state, (0.0, 21.05, 0.0))
    shaded = draw(ctx, renderer, state)[row - 2 : row + 3, col - 2 : col + 3].mean()
    free = draw(ctx, renderer, alone)[row - 2 : row + 3, col - 2 : col + 3].mean()
    print(f"lower ship under the upper one {shaded:.0f}, alone {free:.0f}")
    assert shaded < 0.8 * free


def test_a_planet_shadows_a_ship_behind_it(ctx, renderer):
    # The sun along +x; a planet at the origin; one ship in its shadow (-x), one beside it.
    sun = (1.0, 0.0, 0.0)
    camera, target = (0.0, 0.0, 12.0), (-4.0, 0.0, 0.0)
    behind = ship_at((-5.0, 0.0, 0.0), scale=0.5, id_="behind")
    clear = ship_at((-5.0, 3.0, 0.0), scale=0.5, id_="clear")
    planet = ground(radius=2.0)
    state = world(planet, behind, clear, sun=sun, camera=camera, target=target)
    without = world(behind, clear, sun=sun, camera=camera, target=target)
    renderer.registry.set("shadows.distance", 20.0)
    try:
        with_planet, without_planet = draw(ctx, renderer, state), draw(ctx, renderer, without)
    finally:
        renderer.registry.set(
            "shadows.distance", renderer.registry.specs["shadows.distance"].default
        )
    for name, centre, darker in (
        ("behind", (-5.0, 0.0, 0.0), True),
        ("clear", (-5.0, 3.0, 0.0), False),
    ):
        row, col = project(renderer, state, centre)
        a = with_planet[row - 2 : row + 3, col - 2 : col + 3].mean()
        b = without_planet[row - 2 : row + 3, col - 2 : col + 3].mean()
        print(f"ship {name}: with the planet {a:.0f}, without {b:.0f}")
        assert (a < 0.8 * b) if darker else (a == pytest.approx(b, abs=3))


def test_the_map_is_fitted_in_whole_texels(renderer):
    state = world(ground())
    frame = renderer.frame(state, (W, H), None)
    matrix, texel = shadow_matrix(frame, 1024, 30.0)
    # Moving the camera by a fraction of a texel across the light moves the map by 0 or 1 texel.
    for shift in (0.1, 0.37, 0.9):
        moved = world(
            ground(), camera=(shift * texel, 23.0, 3.0), target=(shift * texel, 20.0, 0.0)
        )
        other, _ = shadow_matrix(renderer.frame(moved, (W, H), None), 1024, 30.0)
        step = (other[:2, 3] - matrix[:2, 3]) * 1024 / 2.0
        assert np.allclose(step, np.round(step), atol=1e-6), step


def test_shadows_are_deterministic(ctx, renderer):
    state = world(ground(), ship_at((0.0, 20.6, 0.0)))
    assert np.array_equal(draw(ctx, renderer, state), draw(ctx, renderer, state))


LOW_SUN = tuple(glm.normalize(glm.vec3(0.0, math.tan(math.radians(4.0)), -1.0)))  # 4° up, ahead


def test_a_landed_ship_throws_its_long_shadow_towards_the_camera_under_a_low_sun(ctx, renderer):
    """The sunrise: a ship as small as the intro's (scale 0.2) resting on the ground, the sun 4°
    above the horizon in front of the camera. Its shadow runs about 14 times its height towards
    the camera (from about 0.6 to 1.4 units in front of it, the hull being a little above the
    ground): that strip is darker than without the shadow, ground beside it not."""
    ship = ship_at((0.0, GROUND + 0.03, -2.0), scale=0.2)
    state = world(ground(), ship, sun=LOW_SUN, camera=(0.0, GROUND + 0.6, 1.0),
                  target=(0.0, GROUND, -2.0))  # fmt: skip
    lit, unlit = draw(ctx, renderer, state), draw(ctx, renderer, state, strength=0.0)
    strip = [project(renderer, state, (0.0, GROUND, -2.0 + z)) for z in (0.8, 1.0, 1.2)]
    beside = project(renderer, state, (0.8, GROUND, -1.6))
    for (row, col), z in zip(strip, (0.8, 1.0, 1.2), strict=True):
        shaded, free = lit[row, col], unlit[row, col]
        print(f"ground {z} in front of the ship: {shaded} with shadows, {free} without")
        assert shaded < 0.5 * free, z
    assert lit[beside] == unlit[beside]


def test_ground_with_relief_under_a_grazing_sun_has_no_acne(ctx, renderer):
    """With its relief (as the intro's Mars), lit by a sun 4° up: shadows change nothing where
    no ship is (a planet's own slopes are its shading's, not the map's)."""
    renderer.registry.set("mars.relief", renderer.registry.specs["mars.relief"].default)
    state = world(ground(), sun=LOW_SUN, camera=(0.0, GROUND + 0.6, 1.0),
                  target=(0.0, GROUND, -2.0))  # fmt: skip
    lit, unlit = draw(ctx, renderer, state), draw(ctx, renderer, state, strength=0.0)
    planet = unlit > 0
    assert planet.mean() > 0.3
    assert np.abs(lit - unlit)[planet].max() <= 3
