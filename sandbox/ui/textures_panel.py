"""Texture viewer: a thumbnail of every baked texture; click one to see it large.

ImGui draws textures by GL name through the window's renderer, which must know each texture
object: the panel registers the current ones every frame and forgets those a re-bake replaced
(GL may hand a released texture's name to a new one).
"""

from __future__ import annotations

import moderngl
from imgui_bundle import imgui

THUMBNAIL_WIDTH = 160.0
ENLARGED_WIDTH = 640.0
# GL textures start at the bottom row; ImGui's v runs down the screen.
UV_TOP_LEFT, UV_BOTTOM_RIGHT = imgui.ImVec2(0, 1), imgui.ImVec2(1, 0)


class TexturesPanel:
    """Thumbnails plus one enlarged view; `renderer` is moderngl-window's ImGui renderer."""

    def __init__(self, renderer: object):
        self.renderer = renderer
        self.enlarged: str | None = None
        self._registered: dict[int, moderngl.Texture] = {}

    def draw(self, textures: dict[str, moderngl.Texture]) -> None:
        self._register(textures)
        if imgui.begin("Textures")[0]:
            self._thumbnails(textures)
        imgui.end()
        if self.enlarged in textures:
            self._enlarged(self.enlarged, textures[self.enlarged])

    def _thumbnails(self, textures: dict[str, moderngl.Texture]) -> None:
        if not textures:
            imgui.text_disabled("no baked textures")
        columns = max(1, int(imgui.get_content_region_avail().x // (THUMBNAIL_WIDTH + 12)))
        for index, (name, texture) in enumerate(sorted(textures.items())):
            if index % columns:
                imgui.same_line()
            imgui.begin_group()
            size = _fit(texture, THUMBNAIL_WIDTH)
            if imgui.image_button(name, texture.glo, size, UV_TOP_LEFT, UV_BOTTOM_RIGHT):
                self.enlarged = None if self.enlarged == name else name
            imgui.text(f"{name} {texture.width}x{texture.height}")
            imgui.end_group()

    def _enlarged(self, name: str, texture: moderngl.Texture) -> None:
        imgui.set_next_window_size(imgui.ImVec2(ENLARGED_WIDTH + 20, 0), imgui.Cond_.first_use_ever)
        expanded, keep = imgui.begin(f"Texture: {name}###texture-view", True)
        if expanded:
            width = max(imgui.get_content_region_avail().x, 64.0)
            imgui.image(texture.glo, _fit(texture, width), UV_TOP_LEFT, UV_BOTTOM_RIGHT)
        imgui.end()
        if not keep:
            self.enlarged = None

    def _register(self, textures: dict[str, moderngl.Texture]) -> None:
        current = {t.glo: t for t in textures.values()}
        for glo, texture in list(self._registered.items()):
            if current.get(glo) is not texture:
                self.renderer.remove_texture(texture)  # type: ignore[attr-defined]
                del self._registered[glo]
        for glo, texture in current.items():
            if glo not in self._registered:
                self.renderer.register_texture(texture)  # type: ignore[attr-defined]
                self._registered[glo] = texture


def _fit(texture: moderngl.Texture, width: float) -> imgui.ImVec2:
    return imgui.ImVec2(width, width * texture.height / max(texture.width, 1))
