"""Texture viewer: a thumbnail of every baked texture; click one to see it large.

Textures whose alpha is opacity (clouds, sun: white, the shape in alpha) are drawn over a
checkerboard, so their shape shows; textures whose alpha holds data (`@alpha data`) show their
colour alone. Labels too long for a thumbnail are cut with an ellipsis and shown whole in a
tooltip. Textures go through the renderer's per-frame references, so a texture a re-bake
released is never drawn.
"""

from __future__ import annotations

from collections.abc import Mapping

import moderngl
from imgui_bundle import imgui

from sandbox.live.ui.imgui_renderer import ImGuiRenderer
from sandbox.render.bake import PassInfo

THUMBNAIL_WIDTH = 160.0
ENLARGED_WIDTH = 640.0
CHECKER_PX = 8.0
CHECKER_LIGHT, CHECKER_DARK = (154, 154, 154), (90, 90, 90)
# GL textures start at the bottom row; ImGui's v runs down the screen.
UV_TOP_LEFT, UV_BOTTOM_RIGHT = imgui.ImVec2(0, 1), imgui.ImVec2(1, 0)


class TexturesPanel:
    """Thumbnails plus one enlarged view, drawn through `renderer`'s texture references."""

    def __init__(self, renderer: ImGuiRenderer):
        self.renderer = renderer
        self.enlarged: str | None = None
        self._checker: moderngl.Texture | None = None

    def draw(
        self, textures: Mapping[str, moderngl.Texture], passes: Mapping[str, PassInfo]
    ) -> None:
        """One frame; `passes` says which textures carry data, not opacity, in alpha."""
        if imgui.begin("Textures")[0]:
            self._thumbnails(textures, passes)
        imgui.end()
        if self.enlarged in textures:
            self._enlarged(self.enlarged, textures[self.enlarged], passes)

    def _thumbnails(
        self, textures: Mapping[str, moderngl.Texture], passes: Mapping[str, PassInfo]
    ) -> None:
        if not textures:
            imgui.text_disabled("no baked textures")
        spacing = imgui.get_style().item_spacing.x
        width = THUMBNAIL_WIDTH * imgui.get_style().font_scale_dpi
        columns = max(1, int((imgui.get_content_region_avail().x + spacing) // (width + spacing)))
        for index, (name, texture) in enumerate(sorted(textures.items())):
            if index % columns:
                imgui.same_line()
            imgui.begin_group()
            imgui.push_id(name)
            if self._image(texture, _fit(texture, width), _opaque(name, passes), button=True):
                self.enlarged = None if self.enlarged == name else name
            elided_text(f"{name} {texture.width}x{texture.height}", width)
            imgui.pop_id()
            imgui.end_group()

    def _enlarged(
        self, name: str, texture: moderngl.Texture, passes: Mapping[str, PassInfo]
    ) -> None:
        imgui.set_next_window_size(
            imgui.ImVec2(ENLARGED_WIDTH + 20, 0) * imgui.get_style().font_scale_dpi,
            imgui.Cond_.first_use_ever,
        )
        expanded, keep = imgui.begin(f"Texture: {name}###texture-view", True)
        if expanded:
            width = max(imgui.get_content_region_avail().x, 64.0)
            self._image(texture, _fit(texture, width), _opaque(name, passes), button=False)
        imgui.end()
        if not keep:
            self.enlarged = None

    def _image(
        self, texture: moderngl.Texture, size: imgui.ImVec2, opaque: bool, button: bool
    ) -> bool:
        """The texture at the cursor, over a checkerboard unless opaque; True when clicked."""
        top_left = imgui.get_cursor_screen_pos()
        bottom_right = imgui.ImVec2(top_left.x + size.x, top_left.y + size.y)
        if button:
            clicked = imgui.invisible_button("##image", size)
        else:
            imgui.dummy(size)
            clicked = False
        draw = imgui.get_window_draw_list()
        if not opaque:
            squares = imgui.ImVec2(size.x / (2 * CHECKER_PX), size.y / (2 * CHECKER_PX))
            checker = self.renderer.texture_ref(self._checker_texture())
            draw.add_image(checker, top_left, bottom_right, imgui.ImVec2(0, 0), squares)
        ref = self.renderer.texture_ref(texture, opaque)
        draw.add_image(ref, top_left, bottom_right, UV_TOP_LEFT, UV_BOTTOM_RIGHT)
        if button and imgui.is_item_hovered():
            draw.add_rect(top_left, bottom_right, imgui.get_color_u32(imgui.Col_.button_hovered))
        return clicked

    def _checker_texture(self) -> moderngl.Texture:
        """2x2 texels, repeated: one light and one dark square per texel."""
        if self._checker is None:
            light, dark = CHECKER_LIGHT, CHECKER_DARK
            texels = bytes([*light, *dark, *dark, *light])
            self._checker = self.renderer.ctx.texture((2, 2), 3, texels)
            self._checker.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._checker.repeat_x = self._checker.repeat_y = True
        return self._checker

    def release(self) -> None:
        if self._checker is not None:
            self._checker.release()
            self._checker = None


def elided_text(text: str, width: float) -> None:
    """`text` cut to `width` with an ellipsis when it does not fit; whole in a tooltip then."""
    if imgui.calc_text_size(text).x <= width:
        imgui.text_unformatted(text)
        return
    ellipsis = "…"
    kept = text
    while kept and imgui.calc_text_size(kept + ellipsis).x > width:
        kept = kept[:-1]
    imgui.text_unformatted(kept + ellipsis)
    imgui.set_item_tooltip(text)


def _opaque(name: str, passes: Mapping[str, PassInfo]) -> bool:
    info = passes.get(name)
    return info is not None and info.alpha == "data"


def _fit(texture: moderngl.Texture, width: float) -> imgui.ImVec2:
    return imgui.ImVec2(width, width * texture.height / max(texture.width, 1))
