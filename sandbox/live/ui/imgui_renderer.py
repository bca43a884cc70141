"""Dear ImGui's draw data drawn with moderngl, with ImGui 1.92's texture protocol.

Since 1.92 ImGui owns a dynamic font atlas: glyphs are rasterised when first needed (at the
size and framebuffer density they are drawn at, so text stays crisp at any scale), and each
frame the draw data's texture list asks the renderer to create, update (new glyph rectangles)
or destroy textures (`ImGuiBackendFlags_RendererHasTextures`). moderngl-window's integration
predates that protocol, hence this renderer.

Textures of the application (baked textures, the intro's view) are shown through
`texture_ref(texture, opaque)`: the reference is valid for the frame being built, so a texture
that a re-bake released can never be drawn by a stale name.
"""

from __future__ import annotations

import ctypes
from typing import Any

import moderngl
from imgui_bundle import imgui

VERTEX_SHADER = """
#version 330
uniform mat4 u_projection;
in vec2 in_position;
in vec2 in_uv;
in vec4 in_color;
out vec2 v_uv;
out vec4 v_color;
void main() {
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = u_projection * vec4(in_position, 0.0, 1.0);
}
"""

FRAGMENT_SHADER = """
#version 330
uniform sampler2D u_texture;
uniform bool u_opaque;  // ignore the texture's alpha (the intro's view, data-alpha textures)
in vec2 v_uv;
in vec4 v_color;
out vec4 f_color;
void main() {
    vec4 texel = texture(u_texture, v_uv);
    if (u_opaque) texel.a = 1.0;
    f_color = v_color * texel;
}
"""

INITIAL_VERTICES = 1 << 14


class ImGuiRenderer:
    """Draws `imgui.get_draw_data()` into the bound framebuffer and serves texture requests."""

    def __init__(self, ctx: moderngl.Context):
        if imgui.get_current_context() is None:
            raise RuntimeError("create the ImGui context before its renderer")
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=FRAGMENT_SHADER)
        self.program["u_texture"].value = 0
        self._vertices = ctx.buffer(reserve=INITIAL_VERTICES * imgui.VERTEX_SIZE, dynamic=True)
        self._indices = ctx.buffer(reserve=INITIAL_VERTICES * imgui.INDEX_SIZE, dynamic=True)
        self._vao = ctx.vertex_array(
            self.program,
            [(self._vertices, "2f 2f 4f1", "in_position", "in_uv", "in_color")],
            index_buffer=self._indices,
            index_element_size=imgui.INDEX_SIZE,
        )
        # ImGui's own textures (the font atlas), by the GL name handed back as their TexID.
        self.textures: dict[int, moderngl.Texture] = {}
        # The application's textures referenced while building the current frame, by the
        # negative ids handed out for them (ImGui's own are GL names, > 0), with `opaque`.
        self._frame_textures: dict[int, tuple[moderngl.Texture, bool]] = {}
        self._frame_ids: dict[tuple[int, bool], int] = {}
        io = imgui.get_io()
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        platform = imgui.get_platform_io()
        largest = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
        platform.renderer_texture_max_width = platform.renderer_texture_max_height = largest

    # -- the application's textures --------------------------------------------------------
    def texture_ref(self, texture: moderngl.Texture, opaque: bool = False) -> imgui.ImTextureRef:
        """A reference for `imgui.image` & co., valid until this frame is rendered.

        `opaque` shows the colour alone (alpha read as 1)."""
        key = (texture.glo, opaque)
        tex_id = self._frame_ids.get(key)
        if tex_id is None:
            tex_id = self._frame_ids[key] = -1 - len(self._frame_ids)
            self._frame_textures[tex_id] = (texture, opaque)
        return imgui.ImTextureRef(tex_id)

    # -- a frame ---------------------------------------------------------------------------
    def render(self, draw_data: imgui.ImDrawData) -> None:
        """Serve the texture requests, then draw every command list (alpha-blended; opaque
        images without blending)."""
        if draw_data.textures is not None:
            for tex in draw_data.textures:
                if tex.status != imgui.ImTextureStatus.ok:
                    self._update_texture(tex)
        try:
            self._draw(draw_data)
        finally:
            self._frame_textures.clear()
            self._frame_ids.clear()

    def _draw(self, draw_data: imgui.ImDrawData) -> None:
        (x0, y0), (width, height) = draw_data.display_pos, draw_data.display_size
        scale_x, scale_y = draw_data.framebuffer_scale
        fb_width, fb_height = int(width * scale_x), int(height * scale_y)
        if fb_width <= 0 or fb_height <= 0:
            return
        ctx = self.ctx
        self.program["u_projection"].value = (
            2.0 / width, 0.0, 0.0, 0.0,
            0.0, -2.0 / height, 0.0, 0.0,
            0.0, 0.0, -1.0, 0.0,
            -(2.0 * x0 + width) / width, (2.0 * y0 + height) / height, 0.0, 1.0,
        )  # fmt: skip
        ctx.viewport = (0, 0, fb_width, fb_height)
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_equation = moderngl.FUNC_ADD
        ctx.blend_func = (
            moderngl.SRC_ALPHA,
            moderngl.ONE_MINUS_SRC_ALPHA,
            moderngl.ONE,
            moderngl.ONE_MINUS_SRC_ALPHA,
        )
        opaque = self.program["u_opaque"]
        opaque.value = blending_off = False
        try:
            for commands in draw_data.cmd_lists:
                self._upload(commands)
                for command in commands.cmd_buffer:
                    left, top, right, bottom = command.clip_rect
                    left, right = (left - x0) * scale_x, (right - x0) * scale_x
                    top, bottom = (top - y0) * scale_y, (bottom - y0) * scale_y
                    if right <= left or bottom <= top:
                        continue
                    texture, is_opaque = self._texture(command.get_tex_id())
                    texture.use(0)
                    if is_opaque != blending_off:  # an opaque image needs no blending (cheaper)
                        blending_off = is_opaque
                        opaque.value = is_opaque
                        (ctx.disable if is_opaque else ctx.enable)(moderngl.BLEND)
                    ctx.scissor = (
                        int(left),
                        int(fb_height - bottom),
                        int(right - left),
                        int(bottom - top),
                    )
                    self._vao.render(
                        moderngl.TRIANGLES, vertices=command.elem_count, first=command.idx_offset
                    )
        finally:
            ctx.scissor = None
            ctx.enable_only(moderngl.NOTHING)

    def _texture(self, tex_id: int) -> tuple[moderngl.Texture, bool]:
        """The texture a draw command names, and whether to ignore its alpha."""
        if tex_id in self.textures:
            return self.textures[tex_id], False
        if tex_id in self._frame_textures:
            return self._frame_textures[tex_id]
        raise KeyError(f"ImGui drew texture {tex_id}, which is neither its own nor this frame's")

    def _upload(self, commands: Any) -> None:
        """Copy one draw list's vertices and indices into the buffers (grown when needed)."""
        for buffer, vector, item in (
            (self._vertices, commands.vtx_buffer, imgui.VERTEX_SIZE),
            (self._indices, commands.idx_buffer, imgui.INDEX_SIZE),
        ):
            size = vector.size() * item
            if size > buffer.size:
                buffer.orphan(max(size, 2 * buffer.size))
            if size:
                buffer.write((ctypes.c_byte * size).from_address(vector.data_address()))

    # -- ImGui's texture requests ----------------------------------------------------------
    def _update_texture(self, tex: imgui.ImTextureData) -> None:
        status = tex.status
        if status == imgui.ImTextureStatus.want_create:
            self._create(tex)
        elif status == imgui.ImTextureStatus.want_updates:
            self._write_updates(tex)
        elif status == imgui.ImTextureStatus.want_destroy and tex.unused_frames > 0:
            self._destroy(tex)

    def _create(self, tex: imgui.ImTextureData) -> None:
        alpha_only = tex.format == imgui.ImTextureFormat.alpha8
        texture = self.ctx.texture(
            (tex.width, tex.height), 1 if alpha_only else 4, tex.get_pixels_array().tobytes()
        )
        if alpha_only:
            texture.swizzle = "111R"  # white, with the coverage in alpha
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        self.textures[texture.glo] = texture
        tex.set_tex_id(texture.glo)
        tex.set_status(imgui.ImTextureStatus.ok)

    def _write_updates(self, tex: imgui.ImTextureData) -> None:
        """Upload the rectangles ImGui filled since the last frame (new glyphs)."""
        texture = self.textures[tex.get_tex_id()]
        pixels = tex.get_pixels_array().reshape(tex.height, tex.width, tex.bytes_per_pixel)
        for rect in tex.updates:
            block = pixels[rect.y : rect.y + rect.h, rect.x : rect.x + rect.w]
            texture.write(block.tobytes(), viewport=(rect.x, rect.y, rect.w, rect.h))
        tex.set_status(imgui.ImTextureStatus.ok)

    def _destroy(self, tex: imgui.ImTextureData) -> None:
        texture = self.textures.pop(tex.get_tex_id(), None)
        if texture is not None:
            texture.release()
        tex.set_tex_id(0)
        tex.set_status(imgui.ImTextureStatus.destroyed)

    def release(self) -> None:
        """Free every GL object; ImGui's textures are marked destroyed (re-created on demand)."""
        for tex in imgui.get_platform_io().textures:
            if tex.ref_count == 1 and tex.status != imgui.ImTextureStatus.destroyed:
                self._destroy(tex)
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()
        imgui.get_io().backend_flags &= ~imgui.BackendFlags_.renderer_has_textures
        for item in (self._vao, self._vertices, self._indices, self.program):
            item.release()
