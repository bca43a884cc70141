"""What the baked textures look like: shares, edges, caps, stars, rays, seeds, seams."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import moderngl
import numpy as np
import pytest
from PIL import Image

from sandbox.core.project import new_project, open_project
from sandbox.gl.programs import ProgramSlot
from sandbox.render.bake import BakeCache
from sandbox.render.texture_sheet import write_textures

pytestmark = pytest.mark.gl

SPHERES = ("sky", "mars", "earth", "clouds")


@pytest.fixture(scope="module")
def cache(gl_session_context: moderngl.Context) -> Iterator[BakeCache]:
    """The bundled project's passes at small sizes (the look is resolution-independent)."""
    cache = BakeCache(gl_session_context, open_project())
    for name in cache.names:
        cache.registry.set(f"{name}.resolution", 256)
    cache.registry.set("sun.resolution", 128)
    cache.update()
    yield cache
    cache.release()


def baked(cache: BakeCache, name: str, **values: object) -> np.ndarray:
    """Set parameters of pass `name` (resetting the others of that pass), bake, read."""
    for spec in cache.registry:
        if spec.group == name and spec.name != "resolution":
            cache.registry.reset(spec.id)
    for key, value in values.items():
        cache.registry.set(f"{name}.{key}", value)
    cache.update()
    return cache.read(name).astype(np.float64) / 255.0


def area_weights(height: int) -> np.ndarray:
    """cos(latitude) per row of an equirectangular image whose first row is the north."""
    latitude = (0.5 - (np.arange(height) + 0.5) / height) * np.pi
    return np.cos(latitude)[:, None]


def area_mean(values: np.ndarray) -> float:
    weights = np.broadcast_to(area_weights(values.shape[0]), values.shape)
    return float((values * weights).sum() / weights.sum())


@pytest.mark.parametrize("seed", [2, 77])
def test_land_share_follows_fraction(cache: BakeCache, seed: int) -> None:
    for fraction in (0.2, 0.35, 0.5, 0.65, 0.8):
        water = baked(cache, "earth", fraction=fraction, seed=seed, cap_size=0.0)[..., 3]
        assert area_mean(1.0 - water) == pytest.approx(fraction, abs=0.02)


def test_coast_width_follows_transition(cache: BakeCache) -> None:
    shares = []
    for transition in (0.02, 0.05, 0.1):
        water = baked(cache, "earth", transition=transition, fraction=0.4, cap_size=0.0)[..., 3]
        edge = area_mean(((water > 0.1) & (water < 0.9)).astype(float))
        # smoothstep passes 0.1..0.9 over 0.61 of its 2 * transition span of a uniform value.
        assert edge == pytest.approx(1.216 * transition, rel=0.3)
        shares.append(edge)
    assert shares == sorted(shares)


def cap_radius(image: np.ndarray) -> float:
    """Angular radius (degrees) of the white region in the northern half of a sphere map."""
    north = image[: image.shape[0] // 2, :, :3]
    white = (north.min(axis=2) > 0.85).astype(float)
    weights = np.broadcast_to(area_weights(image.shape[0])[: north.shape[0]], white.shape)
    share = (white * weights).sum() / (2 * weights.sum())  # of the whole sphere
    return float(np.degrees(np.arccos(1.0 - 2.0 * share)))


@pytest.mark.parametrize("planet", ["mars", "earth"])
def test_caps_are_white_and_follow_cap_size(cache: BakeCache, planet: str) -> None:
    for size in (10.0, 20.0, 35.0):
        image = baked(cache, planet, cap_size=size)
        assert cap_radius(image) == pytest.approx(size, abs=3.0)
        rows = max(1, round(image.shape[0] * size / 2 / 180))  # inside half the radius
        assert image[:rows, :, :3].min() > 0.85
        assert image[-rows:, :, :3].min() > 0.85  # the southern cap too
    assert cap_radius(baked(cache, planet, cap_size=0.0)) < 1.0


def test_cloud_coverage_follows_fraction(cache: BakeCache) -> None:
    for fraction in (0.2, 0.5, 0.8):
        clouds = baked(cache, "clouds", fraction=fraction)
        assert area_mean(clouds[..., 3]) == pytest.approx(fraction, abs=0.02)
        assert clouds[..., :3].min() == 1.0  # white; the shape is in alpha


def count_stars(image: np.ndarray, level: float = 0.15) -> int:
    """Local maxima of brightness above `level` (a star is a small round peak)."""
    value = image[..., :3].max(axis=2)
    padded = np.pad(value, 1, mode="wrap")
    neighbours = [
        padded[1 + dy : 1 + dy + value.shape[0], 1 + dx : 1 + dx + value.shape[1]]
        for dy in (-1, 0, 1)
        for dx in (-1, 0, 1)
        if dy or dx
    ]
    peak = (value > level) & np.all([value >= n for n in neighbours], axis=0)
    return int(peak.sum())


def test_star_count_grows_with_density_on_a_dark_sky(cache: BakeCache) -> None:
    cache.registry.set("stars.resolution", 512)
    try:
        counts = [count_stars(baked(cache, "stars", density=d)) for d in (0.1, 0.3, 0.9)]
        image = baked(cache, "stars", density=0.9)
    finally:
        cache.registry.set("stars.resolution", 256)
    assert counts[0] > 20
    assert counts[0] < counts[1] < counts[2]
    assert counts[2] / counts[0] == pytest.approx(9.0, rel=0.35)  # about proportional
    assert np.median(image[..., :3]) < 2 / 255  # black between the stars
    assert np.mean(image[..., :3].max(axis=2) < 0.05) > 0.9


def test_sky_combines_stars_and_milky_way(cache: BakeCache) -> None:
    sky = baked(cache, "sky")
    stars = cache.read("stars").astype(float) / 255.0
    glow = cache.read("milkyway").astype(float) / 255.0
    assert sky[..., :3].mean() > stars[..., :3].mean()  # the band adds light
    band = glow[..., :3].mean(axis=2) > 0.15
    assert band.mean() > 0.03
    assert sky[band][:, :3].mean() > 4 * sky[~band][:, :3].mean()  # a band, not a fog
    assert glow[..., 3].max() > 0.5  # the dust lane exists


def ray_peaks(alpha: np.ndarray, radius: float, samples: int = 720) -> int:
    """How many separate maxima alpha has around a circle of `radius` (in half-widths)."""
    size = alpha.shape[0]
    angle = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    x = ((np.cos(angle) * radius + 1) * 0.5 * size).astype(int).clip(0, size - 1)
    y = ((np.sin(angle) * radius + 1) * 0.5 * size).astype(int).clip(0, size - 1)
    ring = alpha[y, x]
    low = ring.min() + 0.25 * np.ptp(ring)
    high = ring.min() + 0.5 * np.ptp(ring)
    # Count rises through `high` after a visit below `low` (hysteresis: texel noise on a flank
    # must not count twice), starting from a point below `low`.
    start = int(np.argmin(ring))
    peaks, armed = 0, True
    for value in np.roll(ring, -start):
        if armed and value > high:
            peaks, armed = peaks + 1, False
        elif value < low:
            armed = True
    return peaks


def test_sun_falls_off_and_has_its_ray_count(cache: BakeCache) -> None:
    cache.registry.set("sun.resolution", 256)
    try:
        for rays in (5, 12, 17):
            alpha = baked(cache, "sun", rays=rays)[..., 3]
            assert ray_peaks(alpha, 0.25) == rays
        alpha = baked(cache, "sun")[..., 3]
    finally:
        cache.registry.set("sun.resolution", 128)
    size = alpha.shape[0]
    ys, xs = np.mgrid[0:size, 0:size]
    r = np.hypot(xs + 0.5 - size / 2, ys + 0.5 - size / 2) / (size / 2)
    profile = [alpha[(r >= a) & (r < a + 0.1)].mean() for a in np.arange(0.0, 1.0, 0.1)]
    assert profile[0] > 0.99
    assert all(b <= a + 1e-3 for a, b in itertools.pairwise(profile))
    assert alpha[r > 0.99].max() == 0.0  # nothing at the quad's edge


@pytest.mark.parametrize("name", ["stars", "milkyway", "mars", "earth", "clouds", "sun"])
def test_seed_decides_the_pixels(cache: BakeCache, name: str) -> None:
    first = baked(cache, name, seed=11)
    again = baked(cache, name, seed=12)
    same = baked(cache, name, seed=11)
    assert np.array_equal(first, same)
    changed = np.any(first != again, axis=2)
    assert changed.mean() > 0.001  # stars and the sun's rays are sparse: count texels


@pytest.mark.parametrize("name", SPHERES)
def test_u_seam_is_continuous(cache: BakeCache, name: str) -> None:
    image = baked(cache, name)
    if name == "sky":
        image = cache.read("milkyway").astype(float) / 255.0  # stars are points: use the band
    seam = np.abs(image[:, 0] - image[:, -1]).mean()
    inside = np.mean([np.abs(image[:, i] - image[:, i + 1]).mean() for i in range(0, 250, 10)])
    assert seam < 2.5 * inside + 1e-3


def test_perlin_sigma_constant(gl_session_context: moderngl.Context, tmp_path) -> None:
    """PERLIN3_SIGMA in lib/noise.glsl is the measured deviation of perlin(vec3)."""
    project = new_project(tmp_path / "project")
    probe = project.shaders / "probe.glsl"
    probe.write_text(
        '#version 330 core\n#include "lib/noise.glsl"\nin vec2 v_uv;\nout vec4 f_color;\n'
        "void main() {\n    vec3 p = vec3(v_uv * 97.31, fract(v_uv.x * 13.7) * 41.0);\n"
        "    f_color = vec4(perlin(p, 3), perlin(p.zxy + 0.37, 8), PERLIN3_SIGMA, 0.0);\n}\n"
    )
    ctx = gl_session_context
    stages = {"vertex_shader": project.shaders / "lib/fullscreen.vert", "fragment_shader": probe}
    slot = ProgramSlot(ctx, "probe", stages, project.root)
    assert slot.reload(), slot.problems
    texture = ctx.texture((256, 256), 4, dtype="f4")
    fbo = ctx.framebuffer([texture])
    quad = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], "f4").tobytes())
    vao = ctx.vertex_array(slot.program, [(quad, "2f", "in_position")])
    scope = ctx.scope(fbo)  # restores the bound framebuffer: never leave a released one bound
    with scope:
        vao.render(moderngl.TRIANGLE_STRIP)
    scope.release()
    values = np.frombuffer(fbo.read(components=4, dtype="f4"), "f4").reshape(-1, 4)
    for obj in (vao, quad, fbo, texture):
        obj.release()
    slot.release()
    assert abs(values[:, :2].mean()) < 0.01
    assert values[:, :2].std() == pytest.approx(values[0, 2], rel=0.05)
    assert np.abs(values[:, :2]).max() <= 1.0


def test_write_textures(cache: BakeCache, tmp_path) -> None:
    paths = write_textures(cache, tmp_path / "out")
    assert [p.name for p in paths] == [f"{n}.png" for n in cache.names] + ["contact_sheet.png"]
    earth = Image.open(tmp_path / "out" / "earth.png")
    assert earth.mode == "RGBA"
    assert np.array_equal(np.asarray(earth), cache.read("earth"))
    sheet = Image.open(paths[-1])
    assert sheet.width > 2 * 256
    assert sheet.height > 3 * 128  # seven textures, two per row
