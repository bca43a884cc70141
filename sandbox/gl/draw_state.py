"""The GL state a program is drawn with, recorded with `glGet` on the GL thread and drawn again
in another context, so that a driver which compiles a shader variant per draw state (Mesa's
llvmpipe does, at the first draw) compiles it there and its shader cache serves the GL thread.

What is recorded is what llvmpipe's variant keys read: the framebuffer's attachment formats and
sample counts, the draw buffers, the capabilities switched on (moderngl switches on seamless
cube maps, which every sampler's key reads), blend, depth, culling and colour mask, each sampler
uniform's texture (target, format, size and levels, its parameters, a sampler object's) and the
vertex attributes' formats, strides and offsets. The replay makes objects of the same formats
(textures of the same size and levels, a 4×4 framebuffer), draws one primitive and deletes them.
It needs GL 4.5's direct state access queries; `Recorder.of` is None without them.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from sandbox.gl.raw import Loader, gl_function

_u, _i, _ub, _P = ctypes.c_uint, ctypes.c_int, ctypes.c_ubyte, ctypes.POINTER
_SIGNATURES: dict[str, tuple[Any, ...]] = {
    # recording
    "glGetIntegerv": (None, _u, _P(_i)),
    "glGetBooleanv": (None, _u, _P(_ub)),
    "glIsEnabled": (_ub, _u),
    "glActiveTexture": (None, _u),
    "glGetProgramiv": (None, _u, _u, _P(_i)),
    "glGetActiveUniform": (None, _u, _u, _i, _P(_i), _P(_i), _P(_u), ctypes.c_char_p),
    "glGetUniformLocation": (_i, _u, ctypes.c_char_p),
    "glGetUniformiv": (None, _u, _i, _P(_i)),
    "glGetTextureLevelParameteriv": (None, _u, _i, _u, _P(_i)),
    "glGetTextureParameteriv": (None, _u, _u, _P(_i)),
    "glGetSamplerParameteriv": (None, _u, _u, _P(_i)),
    "glGetNamedFramebufferAttachmentParameteriv": (None, _u, _u, _u, _P(_i)),
    "glGetNamedRenderbufferParameteriv": (None, _u, _u, _P(_i)),
    "glGetVertexArrayIndexediv": (None, _u, _u, _u, _P(_i)),
    "glGetVertexArrayIndexed64iv": (None, _u, _u, _u, _P(ctypes.c_int64)),
    # replaying
    "glUseProgram": (None, _u),
    "glUniform1i": (None, _i, _i),
    "glGenVertexArrays": (None, _i, _P(_u)),
    "glBindVertexArray": (None, _u),
    "glDeleteVertexArrays": (None, _i, _P(_u)),
    "glGenBuffers": (None, _i, _P(_u)),
    "glBindBuffer": (None, _u, _u),
    "glBufferData": (None, _u, ctypes.c_ssize_t, ctypes.c_void_p, _u),
    "glDeleteBuffers": (None, _i, _P(_u)),
    "glEnableVertexAttribArray": (None, _u),
    "glVertexAttribPointer": (None, _u, _i, _u, _ub, _i, ctypes.c_void_p),
    "glVertexAttribIPointer": (None, _u, _i, _u, _i, ctypes.c_void_p),
    "glVertexAttribDivisor": (None, _u, _u),
    "glGenTextures": (None, _i, _P(_u)),
    "glBindTexture": (None, _u, _u),
    "glDeleteTextures": (None, _i, _P(_u)),
    "glTexStorage2D": (None, _u, _i, _u, _i, _i),
    "glTexStorage3D": (None, _u, _i, _u, _i, _i, _i),
    "glTexStorage2DMultisample": (None, _u, _i, _u, _i, _i, _ub),
    "glTexParameteri": (None, _u, _u, _i),
    "glGenSamplers": (None, _i, _P(_u)),
    "glBindSampler": (None, _u, _u),
    "glSamplerParameteri": (None, _u, _u, _i),
    "glDeleteSamplers": (None, _i, _P(_u)),
    "glGenFramebuffers": (None, _i, _P(_u)),
    "glBindFramebuffer": (None, _u, _u),
    "glDeleteFramebuffers": (None, _i, _P(_u)),
    "glGenRenderbuffers": (None, _i, _P(_u)),
    "glBindRenderbuffer": (None, _u, _u),
    "glRenderbufferStorageMultisample": (None, _u, _i, _u, _i, _i),
    "glDeleteRenderbuffers": (None, _i, _P(_u)),
    "glFramebufferRenderbuffer": (None, _u, _u, _u, _u),
    "glFramebufferTexture": (None, _u, _u, _u, _i),
    "glDrawBuffers": (None, _i, _P(_u)),
    "glEnable": (None, _u),
    "glDisable": (None, _u),
    "glBlendFuncSeparate": (None, _u, _u, _u, _u),
    "glBlendEquationSeparate": (None, _u, _u),
    "glDepthFunc": (None, _u),
    "glDepthMask": (None, _ub),
    "glCullFace": (None, _u),
    "glFrontFace": (None, _u),
    "glColorMask": (None, _ub, _ub, _ub, _ub),
    "glViewport": (None, _i, _i, _i, _i),
    "glDrawArrays": (None, _u, _i, _i),
    "glFinish": (None,),
    "glGetError": (_u,),
    "glCheckFramebufferStatus": (_u, _u),
}

# Sampler uniform types → texture targets, and each target's binding query.
_SAMPLER_TARGETS = {
    0x8B5E: 0x0DE1, 0x8B62: 0x0DE1, 0x8DCA: 0x0DE1, 0x8DD2: 0x0DE1,  # 2D, 2D shadow, i/u 2D
    0x8B60: 0x8513, 0x8DC5: 0x8513,  # cube, cube shadow
    0x8DC1: 0x8C1A, 0x8DC4: 0x8C1A,  # 2D array, 2D array shadow
    0x8B5F: 0x806F,  # 3D
    0x9108: 0x9100,  # 2D multisample
}  # fmt: skip
_BINDINGS = {0x0DE1: 0x8069, 0x8513: 0x8514, 0x8C1A: 0x8C1D, 0x806F: 0x806A, 0x9100: 0x9104}
_LAYERED = (0x8C1A, 0x806F)
# Texture parameters a variant key reads: filters, wraps, compare, swizzle, base/max level.
_TEXTURE_PARAMS = (
    0x2801, 0x2800, 0x2802, 0x2803, 0x8072, 0x884C, 0x884D,
    0x8E42, 0x8E43, 0x8E44, 0x8E45, 0x813C, 0x813D,
)  # fmt: skip
_SAMPLER_PARAMS = (*_TEXTURE_PARAMS[:7], 0x813A, 0x813B)  # a sampler object's, with min/max lod
# Blend, depth, cull, stencil, alpha to coverage, multisample, point size, depth clamp, polygon
# offset, sRGB writes, seamless cube maps, primitive restart (two), rasterizer discard, dither,
# sample shading, sample mask, sample coverage, two clip distances.
_CAPABILITIES = (
    0x0BE2, 0x0B71, 0x0B44, 0x0B90, 0x809E, 0x809D, 0x8642, 0x864F, 0x8037, 0x8DB9,
    0x884F, 0x8F9D, 0x8D69, 0x8C89, 0x0BD0, 0x8C36, 0x8E51, 0x80A0, 0x3000, 0x3001,
)  # fmt: skip
# Blend src/dst rgb/alpha, blend equations, depth func, cull face, front face, depth mask.
_INTEGERS = (0x80C9, 0x80C8, 0x80CB, 0x80CA, 0x8009, 0x883D, 0x0B74, 0x0B45, 0x0B46, 0x0B72)
# Colour 0-3, depth, stencil (one object at both is attached at depth-stencil in the replay).
_ATTACHMENTS = (0x8CE0, 0x8CE1, 0x8CE2, 0x8CE3, 0x8D00, 0x8D20)
_DEPTH, _STENCIL, _DEPTH_STENCIL = 0x8D00, 0x8D20, 0x821A
_DRAW_BUFFERS = 4
_MAX_LEVELS = 14  # a 16384-texel texture's; a query past the driver's largest level is an error
_RENDERBUFFER, _TEXTURE = 0x8D41, 0x1702
_MULTISAMPLE_TARGET = 0x9100
_REPLAY_SIZE = 4  # the replay framebuffer's width and height
_FRAMEBUFFER, _ARRAY_BUFFER, _COMPLETE = 0x8D40, 0x8892, 0x8CD5


@dataclass(frozen=True)
class SamplerState:
    """One sampler uniform's unit and the texture (and sampler object) bound there."""

    name: bytes
    unit: int
    target: int
    format: int
    size: tuple[int, int, int]
    levels: int
    params: tuple[tuple[int, int], ...]
    sampler: tuple[tuple[int, int], ...] | None


@dataclass(frozen=True)
class DrawState:
    """What one draw of a program ran with (GL enums and values, all hashable)."""

    mode: int
    samplers: tuple[SamplerState, ...]
    attributes: tuple[tuple[int, ...], ...]  # index, size, type, normalized, integer, divisor,
    # stride, offset
    attachments: tuple[tuple[int, int, int, int, int], ...]  # point, kind, format, samples, target
    draw_buffers: tuple[int, ...]
    capabilities: tuple[tuple[int, int], ...]
    integers: tuple[tuple[int, int], ...]
    colour_mask: tuple[int, ...]


class _Calls:
    """GL functions by name through one context's loader, looked up on first use."""

    def __init__(self, load: Loader):
        self._load = load

    def __getattr__(self, name: str) -> Any:
        function = gl_function(self._load, name, *_SIGNATURES[name])
        setattr(self, name, function)
        return function

    def integer(self, pname: int) -> int:
        value = (ctypes.c_int * 4)()
        self.glGetIntegerv(pname, value)
        return value[0]


def _query(function: Any, *args: int) -> int:
    value = (ctypes.c_int * 4)()
    function(*args, value)
    return value[0]


class Recorder:
    """Records draw states on the GL thread (queries only; the active texture unit, which
    the sampler queries change, is put back)."""

    def __init__(self, load: Loader):
        self.gl = _Calls(load)
        for name in _SIGNATURES:  # all or nothing: a driver below GL 4.5 has no DSA queries
            if name.startswith("glGet"):
                getattr(self.gl, name)

    @classmethod
    def of(cls, load: Loader | None) -> Recorder | None:
        """A recorder over `load`, or None where the driver lacks a query it needs."""
        if load is None:
            return None
        try:
            return cls(load)
        except LookupError:
            return None

    def record(self, program: int, vertex_array: int, mode: int) -> DrawState | None:
        """The state a draw of `program` with `vertex_array` would run with now; None when it
        draws into the window's own framebuffer, whose formats no query gives."""
        gl = self.gl
        framebuffer = gl.integer(0x8CA6)  # GL_DRAW_FRAMEBUFFER_BINDING
        if framebuffer == 0:
            return None
        return DrawState(
            mode=mode,
            samplers=self._samplers(program),
            attributes=self._attributes(vertex_array),
            attachments=self._attachments(framebuffer),
            draw_buffers=tuple(gl.integer(0x8825 + k) for k in range(_DRAW_BUFFERS)),
            capabilities=tuple((c, int(gl.glIsEnabled(c))) for c in _CAPABILITIES),
            integers=tuple((p, gl.integer(p)) for p in _INTEGERS),
            colour_mask=self._colour_mask(),
        )

    def _samplers(self, program: int) -> tuple[SamplerState, ...]:
        gl = self.gl
        count = _query(gl.glGetProgramiv, program, 0x8B86)  # GL_ACTIVE_UNIFORMS
        active = gl.integer(0x84E0)  # GL_ACTIVE_TEXTURE
        found = []
        try:
            for index in range(count):
                name = ctypes.create_string_buffer(256)
                length, size, kind = ctypes.c_int(), ctypes.c_int(), ctypes.c_uint()
                gl.glGetActiveUniform(program, index, 256, length, size, kind, name)
                target = _SAMPLER_TARGETS.get(kind.value)
                if target is None:
                    continue
                location = gl.glGetUniformLocation(program, name.value)
                unit = _query(gl.glGetUniformiv, program, location)
                gl.glActiveTexture(0x84C0 + unit)
                texture, sampler = gl.integer(_BINDINGS[target]), gl.integer(0x8919)
                found.append(self._sampler(name.value, unit, target, texture, sampler))
        finally:
            gl.glActiveTexture(active)
        return tuple(found)

    def _sampler(
        self, name: bytes, unit: int, target: int, texture: int, sampler: int
    ) -> SamplerState:
        gl = self.gl

        def level(lod: int, pname: int) -> int:
            return _query(gl.glGetTextureLevelParameteriv, texture, lod, pname)

        levels = 0
        while texture and levels < _MAX_LEVELS and level(levels, 0x1000) > 0:
            levels += 1
        own = None
        if sampler:
            get_sampler = gl.glGetSamplerParameteriv
            own = tuple((p, _query(get_sampler, sampler, p)) for p in _SAMPLER_PARAMS)
        if not texture:
            return SamplerState(name, unit, target, 0, (0, 0, 0), 0, (), own)
        get_texture = gl.glGetTextureParameteriv
        return SamplerState(
            name=name,
            unit=unit,
            target=target,
            format=level(0, 0x1003),  # GL_TEXTURE_INTERNAL_FORMAT
            size=(level(0, 0x1000), level(0, 0x1001), level(0, 0x8071)),
            levels=levels,
            params=tuple((p, _query(get_texture, texture, p)) for p in _TEXTURE_PARAMS),
            sampler=own,
        )

    def _attributes(self, vertex_array: int) -> tuple[tuple[int, ...], ...]:
        gl = self.gl
        found = []
        for index in range(16):

            def get(pname: int, index: int = index) -> int:
                return _query(gl.glGetVertexArrayIndexediv, vertex_array, index, pname)

            if not get(0x8622):  # GL_VERTEX_ATTRIB_ARRAY_ENABLED
                continue
            offset = (ctypes.c_int64 * 1)()
            gl.glGetVertexArrayIndexed64iv(vertex_array, index, 0x82D7, offset)  # binding offset
            found.append(
                (index, get(0x8623), get(0x8625), get(0x886A), get(0x88FD), get(0x88FE),
                 get(0x8624), offset[0] + get(0x82D5))
            )  # fmt: skip
        return tuple(found)

    def _attachments(self, framebuffer: int) -> tuple[tuple[int, int, int, int, int], ...]:
        gl = self.gl
        attachment = gl.glGetNamedFramebufferAttachmentParameteriv
        found: dict[int, tuple[int, int, int, int, int]] = {}
        names: dict[int, int] = {}
        for point in _ATTACHMENTS:

            def get(pname: int, point: int = point) -> int:
                return _query(attachment, framebuffer, point, pname)

            kind = get(0x8CD0)  # GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE
            if kind not in (_RENDERBUFFER, _TEXTURE):
                continue
            name = names[point] = get(0x8CD1)
            if kind == _RENDERBUFFER:
                fmt = _query(gl.glGetNamedRenderbufferParameteriv, name, 0x8D44)
                samples = _query(gl.glGetNamedRenderbufferParameteriv, name, 0x8CAB)
                found[point] = (point, kind, fmt, samples, 0)
            else:
                fmt = _query(gl.glGetTextureLevelParameteriv, name, 0, 0x1003)
                samples = _query(gl.glGetTextureLevelParameteriv, name, 0, 0x9106)
                target = _query(gl.glGetTextureParameteriv, name, 0x1006)  # GL_TEXTURE_TARGET
                found[point] = (point, kind, fmt, samples, target)
        if _DEPTH in names and names.get(_STENCIL) == names[_DEPTH]:  # a depth-stencil image
            del found[_STENCIL]
            found[_DEPTH] = (_DEPTH_STENCIL, *found[_DEPTH][1:])
        return tuple(found.values())

    def _colour_mask(self) -> tuple[int, ...]:
        mask = (ctypes.c_ubyte * 4)()
        self.gl.glGetBooleanv(0x0C23, mask)  # GL_COLOR_WRITEMASK
        return tuple(mask)


def replay(load: Loader, program: int, states: Iterable[DrawState]) -> int:
    """Draw `program` (linked in the current context) once with each of `states`, in objects
    made for it and deleted after; waits for the driver (`glFinish`). How many were drawn
    with a complete framebuffer and no GL error."""
    gl = _Calls(load)
    while gl.glGetError():  # what an earlier call left is not this replay's
        pass
    drawn = 0
    gl.glUseProgram(program)
    for state in states:
        made = _Made(gl)
        try:
            _bind_attributes(gl, made, state.attributes)
            for sampler in state.samplers:
                _bind_texture(gl, made, program, sampler)
            _bind_framebuffer(gl, made, state)
            _set_state(gl, state)
            gl.glViewport(0, 0, _REPLAY_SIZE, _REPLAY_SIZE)
            complete = gl.glCheckFramebufferStatus(_FRAMEBUFFER) == _COMPLETE
            if complete:
                gl.glDrawArrays(state.mode, 0, 3)
                gl.glFinish()
            drawn += complete and gl.glGetError() == 0
        finally:
            made.delete()
            while gl.glGetError():
                pass
    gl.glUseProgram(0)
    return drawn


class _Made:
    """The objects of one replay, deleted together."""

    def __init__(self, gl: _Calls):
        self.gl = gl
        self.names: dict[str, list[int]] = {}

    def new(self, kind: str) -> int:
        name = ctypes.c_uint()
        getattr(self.gl, f"glGen{kind}")(1, ctypes.byref(name))
        self.names.setdefault(kind, []).append(name.value)
        return name.value

    def delete(self) -> None:
        self.gl.glBindFramebuffer(_FRAMEBUFFER, 0)
        self.gl.glBindVertexArray(0)
        for kind, names in self.names.items():
            array = (ctypes.c_uint * len(names))(*names)
            getattr(self.gl, f"glDelete{kind}")(len(names), array)


def _bind_attributes(gl: _Calls, made: _Made, attributes: Iterable[tuple[int, ...]]) -> None:
    gl.glBindVertexArray(made.new("VertexArrays"))
    gl.glBindBuffer(_ARRAY_BUFFER, made.new("Buffers"))
    gl.glBufferData(_ARRAY_BUFFER, 1 << 16, None, 0x88E4)  # GL_STATIC_DRAW, zeros enough
    for index, size, kind, normalized, integer, divisor, stride, offset in attributes:
        gl.glEnableVertexAttribArray(index)
        pointer = ctypes.c_void_p(offset)
        if integer:
            gl.glVertexAttribIPointer(index, size, kind, stride, pointer)
        else:
            gl.glVertexAttribPointer(index, size, kind, normalized, stride, pointer)
        gl.glVertexAttribDivisor(index, divisor)


def _bind_texture(gl: _Calls, made: _Made, program: int, sampler: SamplerState) -> None:
    gl.glActiveTexture(0x84C0 + sampler.unit)
    gl.glUniform1i(gl.glGetUniformLocation(program, sampler.name), sampler.unit)
    if not sampler.format:
        return  # nothing bound there in the view either
    target, (width, height, depth) = sampler.target, sampler.size
    gl.glBindTexture(target, made.new("Textures"))
    if target == _MULTISAMPLE_TARGET:
        gl.glTexStorage2DMultisample(target, 4, sampler.format, width, height, 1)
    elif target in _LAYERED:
        gl.glTexStorage3D(target, sampler.levels, sampler.format, width, height, depth)
    else:
        gl.glTexStorage2D(target, sampler.levels, sampler.format, width, height)
    if target != _MULTISAMPLE_TARGET:
        for pname, value in sampler.params:
            gl.glTexParameteri(target, pname, value)
    if sampler.sampler is not None:
        name = made.new("Samplers")
        for pname, value in sampler.sampler:
            gl.glSamplerParameteri(name, pname, value)
        gl.glBindSampler(sampler.unit, name)


def _bind_framebuffer(gl: _Calls, made: _Made, state: DrawState) -> None:
    gl.glBindFramebuffer(_FRAMEBUFFER, made.new("Framebuffers"))
    size = _REPLAY_SIZE
    for point, kind, fmt, samples, target in state.attachments:
        if kind == _RENDERBUFFER:
            name = made.new("Renderbuffers")
            gl.glBindRenderbuffer(_RENDERBUFFER, name)
            gl.glRenderbufferStorageMultisample(_RENDERBUFFER, samples, fmt, size, size)
            gl.glFramebufferRenderbuffer(_FRAMEBUFFER, point, _RENDERBUFFER, name)
        else:
            name = made.new("Textures")
            gl.glBindTexture(target, name)
            if target == _MULTISAMPLE_TARGET:
                gl.glTexStorage2DMultisample(target, samples, fmt, size, size, 1)
            else:
                gl.glTexStorage2D(target, 1, fmt, size, size)
            gl.glFramebufferTexture(_FRAMEBUFFER, point, name, 0)
    buffers = (ctypes.c_uint * len(state.draw_buffers))(*state.draw_buffers)
    gl.glDrawBuffers(len(state.draw_buffers), buffers)


def _set_state(gl: _Calls, state: DrawState) -> None:
    for capability, on in state.capabilities:
        (gl.glEnable if on else gl.glDisable)(capability)
    value: Mapping[int, int] = dict(state.integers)
    gl.glBlendFuncSeparate(value[0x80C9], value[0x80C8], value[0x80CB], value[0x80CA])
    gl.glBlendEquationSeparate(value[0x8009], value[0x883D])
    gl.glDepthFunc(value[0x0B74])
    gl.glCullFace(value[0x0B45])
    gl.glFrontFace(value[0x0B46])
    gl.glDepthMask(value[0x0B72])
    gl.glColorMask(*state.colour_mask)
