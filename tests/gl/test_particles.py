"""Stateless particles: draw calls per kind whatever the number of ships, where and in what
colour each kind lands, and determinism (a seek draws what playing up to it draws)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sandbox.core.params import Registry
from sandbox.core.project import Project, bundled_project_dir, open_project
from sandbox.engine.engine import Engine
from sandbox.gl.offscreen import Offscreen
from sandbox.render.particles import KINDS, PARTICLE_PARAMS, ship_instances
from sandbox.render.scene import SceneRenderer
from sandbox.timeline.state import LaunchState, LiftState, PlanetState
from tests.gl.test_fleets import draw, fleet, world

pytestmark = pytest.mark.gl

W, H = 160, 90


@pytest.fixture
def target(make_target):
    return make_target((W, H))


@pytest.fixture
def renderer(ctx):
    scene = SceneRenderer(ctx, Project(bundled_project_dir()), Registry(), {})
    scene.registry.set("ships.sides", 1)  # small ship meshes keep 10,000 ships quick
    scene.registry.set("ships.rings", 1)
    scene.reload_all()
    assert scene.problems() == []
    yield scene
    scene.release()


def planet(explosion: float = 0.0, opacity: float = 1.0) -> PlanetState:
    return PlanetState(
        id="rock", type="planet", position=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), scale=1.0,
        opacity=opacity, visible=opacity > 0, texture="mars", radius=1.0, clouds=False,
        explosion=explosion,
    )  # fmt: skip


def test_every_kind_has_its_knobs():
    ids = {s.id for s in PARTICLE_PARAMS}
    for kind in KINDS:
        for knob in ("lifetime", "speed", "spread", "size_birth", "size_death", "intensity"):
            assert f"{kind.name}.{knob}" in ids
        assert (f"{kind.name}.count" in ids) == (kind.count is not None)
        assert {f"{kind.name}.color_{s}" for s in ("birth", "mid", "death")} <= ids


def test_one_draw_call_per_kind_whatever_the_number_of_ships(renderer, target):
    calls = {}
    for count in (10, 10_000):
        ships = fleet(count, seeds=(1, 2, 3))
        ships = replace(ships, launch=LaunchState(0.5, (0.0, 5.0, 0.0), 0.3))
        draw(renderer, target, world(ships))
        ship_calls = 3  # one per distinct seed
        calls[count] = renderer.particles.calls
        assert renderer.draw_calls == ship_calls + calls[count]
        assert renderer.particles.particles == count * (24 + 40)  # exhaust + missiles
    assert calls[10] == calls[10_000] == 2


def test_kinds_are_drawn_only_when_they_have_something_to_show(renderer, target):
    flying = fleet(20, seeds=(1,))
    draw(renderer, target, world(flying))
    assert renderer.particles.calls == 1  # exhaust
    landed = replace(flying, lift=LiftState("rock", 0.5, 0.5))
    draw(renderer, target, world(landed, planet()))
    assert renderer.particles.calls == 2  # exhaust, dust
    draw(renderer, target, world(planet(explosion=0.3, opacity=0.0)))
    assert renderer.particles.calls == 3  # a faded planet still explodes: debris, ring, flash
    assert renderer.draw_calls == 3
    draw(renderer, target, world(planet(explosion=1.0, opacity=0.0)))
    assert renderer.draw_calls == 0
    renderer.registry.set("exhaust.intensity", 0.0)
    draw(renderer, target, world(flying))
    assert renderer.particles.calls == 0 and renderer.draw_calls == 1


def test_exhaust_glows_warm_behind_each_ship(renderer, target):
    ship = fleet(1, seeds=(5,), scale=0.6)
    # From above, the ship's nose pointing +z (towards the camera's bottom edge).
    scene = world(ship, camera=(0.0, 8.0, 0.01))
    lit = draw(renderer, target, scene).astype(int)
    renderer.registry.set("exhaust.intensity", 0.0)
    dark = draw(renderer, target, scene).astype(int)
    added = (lit - dark).clip(0)
    glow = added.sum(axis=2) > 30
    assert glow.sum() > 20, "no exhaust drawn"
    rows = np.nonzero(glow)[0]
    assert rows.mean() < H / 2, "the exhaust is not behind the ship (towards -z, image top)"
    r, g, b = (added[glow].sum(axis=0)).tolist()
    assert r > g > b, "exhaust colour is not a warm ramp"


def test_dust_rises_under_ships_lifting_off_and_not_before(ctx, renderer, target):
    dark = ctx.texture((1, 1), 4, bytes((20, 20, 20, 255)))
    renderer.textures.textures = {"mars": dark}  # the dust shows against a dark ground
    ground = planet()
    ground = replace(ground, radius=20.0, position=(0.0, -20.0, 0.0))
    ships = replace(fleet(9, seeds=(5,), spacing=1.5, scale=0.3), position=(0.0, 3.0, 0.0))
    renderer.registry.set("exhaust.intensity", 0.0)
    camera = (0.0, 2.0, 8.0)

    def dust_added(progress: float) -> np.ndarray:
        state = world(replace(ships, lift=LiftState("rock", progress, 0.0)), ground, camera=camera)
        renderer.registry.set("dust.intensity", 0.35)
        with_dust = draw(renderer, target, state).astype(int)
        renderer.registry.set("dust.intensity", 0.0)
        return (with_dust - draw(renderer, target, state).astype(int)).clip(0)

    assert dust_added(0.0).sum() == 0  # still landed: no dust
    added = dust_added(0.15)
    assert added.sum(axis=2).astype(bool).sum() > 50, "no dust around the lifting ships"
    r, _, b = added.reshape(-1, 3).sum(axis=0).tolist()
    assert r > b, "dust is not the ground's brown"
    assert dust_added(1.0).sum() < added.sum() / 10  # gone once the ships are up
    dark.release()


def test_explosion_flash_then_debris_and_ring(renderer, target):
    camera = (0.0, 6.0, 14.0)
    centre = np.s_[H // 2 - 10 : H // 2 + 10, W // 2 - 10 : W // 2 + 10]
    before = draw(renderer, target, world(planet(), camera=camera)).astype(int)
    flash = draw(renderer, target, world(planet(0.01, 0.9), camera=camera)).astype(int)
    assert flash[centre].mean() > before[centre].mean() + 80, "no flash"
    close = (0.0, 3.0, 7.0)
    later = draw(renderer, target, world(planet(0.3, 0.0), camera=close)).astype(int)
    lit = later.sum(axis=2) > 40
    assert lit.sum() > 0.05 * W * H, "no debris or ring"
    _, xs = np.nonzero(lit)
    assert xs.max() - xs.min() > W / 2, "the shockwave ring has not spread wide"
    assert draw(renderer, target, world(planet(1.0, 0.0), camera=camera)).sum() == 0


def test_missiles_fly_from_the_ships_to_the_target(renderer, target):
    ships = replace(fleet(4, seeds=(5,), spacing=4.0, scale=0.3), position=(0.0, 0.0, -3.0))
    renderer.registry.set("exhaust.intensity", 0.0)
    frames = []
    for progress in (0.0, 0.5, 0.8):
        state = replace(ships, launch=LaunchState(progress, (0.0, 0.0, 3.0), 0.3))
        frames.append(draw(renderer, target, world(state, camera=(0.0, 10.0, 0.01))).astype(int))
    assert (frames[1] - frames[0]).clip(0).sum() > 0, "no missile trail half way"
    # Half way the trails are between the ships (top) and the target (bottom of the image).
    moved = (frames[2] - frames[0]).clip(0).sum(axis=2) > 30
    mid = (frames[1] - frames[0]).clip(0).sum(axis=2) > 30
    assert np.nonzero(moved)[0].mean() > np.nonzero(mid)[0].mean()


def test_ship_instance_data_carries_ground_and_launch():
    ground = planet()
    ships = replace(fleet(3), lift=LiftState("rock", 0.2), launch=LaunchState(0.4, (1, 2, 3), 0.5))
    data = ship_instances([ships], {"rock": ground, "fleet": ships})
    assert data.shape == (3, 27)
    assert np.allclose(data[:, 18:20], [0.5, 0.4])
    assert np.allclose(data[:, 20:24], [0.0, 0.0, 0.0, 1.0 + 0.5 * ships.scale])
    assert np.allclose(data[:, 24:27], [1, 2, 3])
    flying = ship_instances([replace(ships, lift=LiftState(None))], {"fleet": ships})
    assert np.all(flying[:, 23] == 0.0)


@pytest.fixture(scope="module")
def engine_frames(gl_session_context):
    """Draw frames of the bundled intro with one engine: `frame(t)`."""
    ctx = gl_session_context
    engine = Engine(ctx, open_project(None))
    engine.load()
    assert not engine.problems(), engine.problems()
    offscreen = Offscreen(ctx, (W, H))

    def frame(t: float) -> np.ndarray:
        offscreen.use()
        engine.render(t, (W, H))
        return offscreen.read()

    yield frame
    offscreen.release()
    engine.release()


def test_seeking_draws_what_playing_draws(engine_frames):
    """Particles integrate nothing: the frame at t is the same after a seek, a jump back,
    or a run of frames leading up to it."""
    for t in (11.5, 30.0, 58.9, 60.5):
        seek = engine_frames(t)
        for step in np.arange(t - 0.5, t, 1 / 30):
            engine_frames(float(step))
        played = engine_frames(t)
        engine_frames(t + 7.0)
        back = engine_frames(t)
        assert np.array_equal(seek, played) and np.array_equal(seek, back), t
