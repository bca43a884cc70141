"""Our ImGui renderer on a headless EGL context: text from the dynamic font atlas, ImGui's
texture requests honoured (created, updated, destroyed — freed in GL), application textures
shown with `imgui.image`, the texture viewer's checkerboard and elided labels."""

from __future__ import annotations

import ctypes
import ctypes.util
from collections.abc import Callable, Iterator

import moderngl
import numpy as np
import pytest
from imgui_bundle import imgui

from sandbox.core.project import open_project
from sandbox.gl.context import release_framebuffer
from sandbox.live.ui.imgui_renderer import ImGuiRenderer
from sandbox.live.ui.textures_panel import (
    CHECKER_DARK,
    CHECKER_LIGHT,
    TexturesPanel,
    elided_text,
)
from sandbox.render.bake import BakeCache

pytestmark = pytest.mark.gl

SIZE = (480, 320)
TEXT_COLOUR = (255, 255, 255)
BARE = imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.no_background


class Frames:
    """An ImGui context drawing into an offscreen target through the renderer under test
    (other GL tests of panels use it too)."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int] = SIZE):
        self.ctx = ctx
        self.size = size
        imgui.create_context()
        imgui.get_io().set_ini_filename("")
        self.renderer = ImGuiRenderer(ctx)
        self.target = ctx.framebuffer([ctx.texture(size, 4)])

    def draw(self, build: Callable[[], None], pixels_per_point: float = 1.0) -> np.ndarray:
        """One frame of `build()`; the target's pixels as (H, W, 3), top row first."""
        width, height = self.size
        io = imgui.get_io()
        io.display_size = imgui.ImVec2(width / pixels_per_point, height / pixels_per_point)
        io.display_framebuffer_scale = imgui.ImVec2(pixels_per_point, pixels_per_point)
        io.delta_time = 1 / 60
        imgui.new_frame()
        build()
        imgui.render()
        self.target.use()
        self.ctx.clear(0.0, 0.0, 0.0, 1.0)
        self.renderer.render(imgui.get_draw_data())
        data = self.target.read(components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(height, width, 3)[::-1]

    def release(self) -> None:
        self.renderer.release()
        imgui.destroy_context()
        release_framebuffer(self.ctx, self.target)


@pytest.fixture
def frames(ctx: moderngl.Context) -> Iterator[Frames]:
    made = Frames(ctx)
    yield made
    made.release()


@pytest.fixture(scope="module")
def baked(gl_session_context: moderngl.Context) -> Iterator[BakeCache]:
    """The bundled project's textures, baked small."""
    cache = BakeCache(gl_session_context, open_project())
    for name in cache.names:
        cache.registry.set(f"{name}.resolution", 64)
    cache.update()
    yield cache
    cache.release()


def bare_window(name: str = "w") -> None:
    """A window filling the target with no title, padding or background (known positions)."""
    imgui.set_next_window_pos(imgui.ImVec2(0, 0))
    imgui.set_next_window_size(imgui.get_io().display_size)
    imgui.push_style_var(imgui.StyleVar_.window_padding, imgui.ImVec2(0, 0))
    imgui.push_style_var(imgui.StyleVar_.window_border_size, 0.0)
    imgui.begin(name, None, BARE)
    imgui.pop_style_var(2)


def text_pixels(pixels: np.ndarray) -> int:
    return int(np.all(pixels == TEXT_COLOUR, axis=-1).sum())


def gl_is_texture(name: int) -> bool:
    """Ask GL itself whether `name` is still a texture (moderngl keeps no count)."""
    library = ctypes.util.find_library("OpenGL") or ctypes.util.find_library("GL")
    assert library, "no libOpenGL / libGL to ask"
    return bool(ctypes.CDLL(library).glIsTexture(name))


def test_text_is_drawn_from_the_font_atlas_the_renderer_created(frames: Frames):
    def build() -> None:
        bare_window()
        imgui.text("Hello, glyphs 0123456789")
        imgui.end()

    pixels = frames.draw(build)
    assert text_pixels(pixels[:20, :220]) > 150, "glyph pixels where the text is"
    assert text_pixels(pixels[40:]) == 0, "and nowhere else"
    atlas = list(imgui.get_platform_io().textures)
    assert len(atlas) == 1 and atlas[0].status == imgui.ImTextureStatus.ok
    assert list(frames.renderer.textures) == [atlas[0].get_tex_id()]


def test_textures_imgui_destroys_are_freed_in_gl(frames: Frames):
    """Text at ever larger sizes makes the dynamic atlas grow: each larger texture replaces the
    last, which ImGui then asks the renderer to destroy."""
    seen: set[int] = set()
    for frame in range(30):

        def build(frame: int = frame) -> None:
            bare_window()
            for size in range(12, 24 + 6 * frame, 6):
                imgui.push_font(None, float(size))
                imgui.text("Wg@#")
                imgui.pop_font()
            imgui.end()

        frames.draw(build)
        seen.update(frames.renderer.textures)
    live = set(frames.renderer.textures)
    freed = seen - live
    assert len(seen) >= 3, "the atlas should have grown a few times"
    assert len(live) == 1 and freed
    assert all(gl_is_texture(name) for name in live)
    assert not any(gl_is_texture(name) for name in freed), "destroyed textures stay in GL"
    statuses = [tex.status for tex in imgui.get_platform_io().textures]
    assert statuses == [imgui.ImTextureStatus.ok]


def test_release_frees_every_texture(ctx: moderngl.Context):
    made = Frames(ctx)
    made.draw(lambda: imgui.text("text"))
    names = list(made.renderer.textures)
    made.release()
    assert names and not any(gl_is_texture(name) for name in names)


@pytest.mark.parametrize("how", ["content scale", "framebuffer scale"])
def test_fonts_are_rasterised_at_the_scale_they_are_shown_at(frames: Frames, how: str):
    """At content scale 2 (font_scale_dpi: a 192 dpi screen) or 2 framebuffer pixels per point
    (Retina) the glyphs are twice as tall and as crisp as at 1: ImGui rasterises them at that
    size (a stretched atlas would blur every edge into grey)."""

    def at(scale: float) -> np.ndarray:
        imgui.get_style().font_scale_dpi = scale if how == "content scale" else 1.0

        def build() -> None:
            bare_window()
            imgui.text("HHHH EEEE")
            imgui.end()

        density = scale if how == "framebuffer scale" else 1.0
        return frames.draw(build, pixels_per_point=density)[..., 0]

    small, large = at(1.0), at(2.0)
    rows = [np.flatnonzero(image.max(axis=1) > 128) for image in (small, large)]
    heights = [int(r[-1] - r[0] + 1) for r in rows]
    assert heights[1] == pytest.approx(2 * heights[0], abs=2)
    for image in (small, large):
        ink = image[image > 0]
        assert np.mean(ink > 200) > 0.9, "glyph edges are whole pixels, not blurred"


def test_image_of_a_baked_texture_shows_its_pixels(frames: Frames, baked: BakeCache):
    texture = baked.textures["earth"]  # its alpha holds data: shown opaque
    width, height = texture.size

    def build() -> None:
        bare_window()
        ref = frames.renderer.texture_ref(texture, opaque=True)
        imgui.image(ref, imgui.ImVec2(width, height), imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))
        imgui.end()

    pixels = frames.draw(build)[:height, :width].astype(int)
    expected = baked.read("earth")[..., :3].astype(int)  # top row first, as on screen
    assert np.abs(pixels - expected).max() <= 2


def test_a_texture_is_only_drawable_in_the_frame_that_referenced_it(frames: Frames):
    texture = frames.ctx.texture((4, 4), 4)
    try:
        stale: list[imgui.ImTextureRef] = []

        def first() -> None:
            stale.append(frames.renderer.texture_ref(texture))
            imgui.image(stale[0], imgui.ImVec2(4, 4))

        frames.draw(first)
        with pytest.raises(KeyError, match="neither its own nor this frame's"):
            frames.draw(lambda: imgui.image(stale[0], imgui.ImVec2(4, 4)))
    finally:
        texture.release()


def checker_pixels(pixels: np.ndarray) -> int:
    return sum(int(np.all(pixels == c, axis=-1).sum()) for c in (CHECKER_LIGHT, CHECKER_DARK))


@pytest.mark.parametrize(("name", "checkered"), [("clouds", True), ("sun", True), ("earth", False)])
def test_texture_viewer_shows_opacity_over_a_checkerboard(
    frames: Frames, baked: BakeCache, name: str, checkered: bool
):
    panel = TexturesPanel(frames.renderer)
    try:

        def build() -> None:
            imgui.set_next_window_pos(imgui.ImVec2(0, 0))
            imgui.set_next_window_size(imgui.ImVec2(*SIZE))
            panel.draw({name: baked.textures[name]}, baked.passes)

        pixels = frames.draw(build)
    finally:
        panel.release()
    shown = checker_pixels(pixels)
    if checkered:
        assert shown > 500, "where the texture is transparent, the checkerboard shows"
        assert np.all(pixels == (255, 255, 255), axis=-1).sum() > 100, "and the white shape"
    else:
        assert shown == 0, "alpha that holds data is not opacity: the colour alone"


def test_labels_that_do_not_fit_are_elided(frames: Frames):
    widths: list[float] = []

    def build() -> None:
        bare_window()
        elided_text("milkyway 4096x2048 and a very long name indeed", 120.0)
        widths.append(imgui.get_item_rect_size().x)
        elided_text("sun 64x64", 120.0)
        widths.append(imgui.get_item_rect_size().x)
        imgui.end()

    frames.draw(build)
    assert widths[0] <= 120.0
    assert widths[1] == pytest.approx(imgui.calc_text_size("sun 64x64").x)
