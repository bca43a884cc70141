"""Program slots: compile into a new program, swap only on success, keep the last good one.

A slot is what render code holds instead of a `moderngl.Program`. When a reload fails, the
previous program keeps drawing and the slot keeps the error (file, line, message, offending line)
for the console. A slot that never compiled has no program; render code then draws with
`error_program`, a loud magenta pattern, instead of crashing.
"""

from __future__ import annotations

import ctypes
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import moderngl

from sandbox.errors import Problem, SandboxError, ShaderCompileError
from sandbox.gl.errors import parse_log
from sandbox.gl.source import ExpandedSource, IncludeError, expand

STAGES = ("vertex_shader", "geometry_shader", "fragment_shader")


class ProgramSlot:
    """One named GL program built from shader files on disk.

    `generation` increases with every successful swap: caches of objects that belong to a
    program (VAOs) key on it, never on GL ids, which GL reuses.
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        name: str,
        stages: Mapping[str, Path],
        project_root: Path,
        defines: Mapping[str, str] | None = None,
    ):
        unknown = set(stages) - set(STAGES)
        if unknown:
            raise ValueError(f"unknown shader stages {sorted(unknown)}")
        self.ctx = ctx
        self.name = name
        self.stages = dict(stages)
        self.project_root = project_root
        self.defines = dict(defines or {})
        self.program: moderngl.Program | None = None
        self.error: SandboxError | None = None
        self.generation = 0
        self.compiles = 0
        self._good_files: frozenset[Path] = frozenset()
        self._tried_files: frozenset[Path] = frozenset(p.resolve() for p in stages.values())
        self._good_text: tuple[str, ...] = ()
        self._stages = StageCompiler.of(ctx)

    @property
    def files(self) -> frozenset[Path]:
        """Every file this slot depends on: those of the last good build and of the last try."""
        return self._good_files | self._tried_files

    def uses(self, path: Path) -> bool:
        return path.resolve() in self.files

    @property
    def problems(self) -> list[Problem]:
        if self.error is None:
            return []
        if isinstance(self.error, ShaderCompileError):
            return list(self.error.problems)
        return [self.error.problem]

    def reload(self) -> bool:
        """Rebuild from disk. True when a new program is now in use."""
        sources: dict[str, ExpandedSource] = {}
        try:
            for stage, path in self.stages.items():
                sources[stage] = expand(path, self.project_root, self.defines)
        except SandboxError as exc:
            # Keep watching what was read so far (and a missing include's candidates), so the
            # save that fixes the problem triggers the rebuild.
            tried = self._files_of(sources) | {p.resolve() for p in self.stages.values()}
            if isinstance(exc, IncludeError):
                tried |= exc.paths
            self._tried_files = frozenset(tried)
            self.error = exc
            return False
        self._tried_files = self._files_of(sources)
        texts = tuple(sources[stage].text for stage in self.stages)
        if self.program is not None and texts == self._good_text:
            self.error = None  # same program text as the one running: nothing to compile
            return False
        self.compiles += 1
        if self._stages is not None and (log := self._stages.first_error(sources)) is not None:
            self.error = _compile_error(log, sources)
            return False
        try:
            program = self.ctx.program(**{stage: src.text for stage, src in sources.items()})
        except moderngl.Error as exc:
            # moderngl leaves GL_INVALID_OPERATION pending after a failed build; reading the
            # flag clears it, so it is not blamed on whatever GL call comes next.
            _ = self.ctx.error
            self.error = _compile_error(str(exc), sources)
            return False
        if self.program is not None:
            self.program.release()
        self.program = program
        self._good_files = self._tried_files
        self._good_text = texts
        self.error = None
        self.generation += 1
        return True

    def set_uniforms(self, values: Mapping[str, Any]) -> None:
        """Write uniforms by name; those the compiler removed (or never existed) are skipped."""
        if self.program is None:
            return
        for name, value in values.items():
            member = self.program.get(name, None)
            if isinstance(member, moderngl.Uniform):
                member.value = value

    def release(self) -> None:
        if self.program is not None:
            self.program.release()
            self.program = None

    @staticmethod
    def _files_of(sources: Mapping[str, ExpandedSource]) -> frozenset[Path]:
        files: set[Path] = set()
        for src in sources.values():
            files |= src.includes()
        return frozenset(files)


# GL enums of the stage pre-check; moderngl compiles stages in this order.
_SHADER_TYPES = {"vertex_shader": 0x8B31, "fragment_shader": 0x8B30, "geometry_shader": 0x8DD9}
_COMPILE_STATUS, _INFO_LOG_LENGTH = 0x8B81, 0x8B84


class StageCompiler:
    """Compiles shader stages one at a time with the context's own GL entry points.

    `ctx.program` (moderngl 5.13) leaks its GL program and every stage it compiled before one
    that fails to compile (it does clean up after a failed link): one program and up to two
    shaders per broken save. Compiling each stage alone first finds that error without
    creating a program. A stage that compiles here is compiled again by moderngl, which the
    driver's shader cache makes nearly free (~3 ms per stage on llvmpipe for a new text).
    """

    def __init__(self, load: Any):
        u, i, pointer = ctypes.c_uint, ctypes.c_int, ctypes.POINTER

        def function(name: str, result: Any, *args: Any) -> Any:
            address = load(name)
            if not address:
                raise LookupError(name)
            return ctypes.CFUNCTYPE(result, *args)(address)

        self._create = function("glCreateShader", u, u)
        self._source = function("glShaderSource", None, u, i, pointer(ctypes.c_char_p), pointer(i))
        self._compile = function("glCompileShader", None, u)
        self._get = function("glGetShaderiv", None, u, u, pointer(i))
        self._info = function("glGetShaderInfoLog", None, u, i, pointer(i), ctypes.c_char_p)
        self._delete = function("glDeleteShader", None, u)

    @classmethod
    def of(cls, ctx: moderngl.Context) -> StageCompiler | None:
        """The compiler for `ctx`, through moderngl's loader; None where it has none."""
        loader = getattr(getattr(ctx, "mglo", None), "_context", None)
        load = getattr(loader, "load_opengl_function", None)
        try:
            return cls(load) if load is not None else None
        except LookupError:
            return None

    def first_error(self, sources: Mapping[str, ExpandedSource]) -> str | None:
        """The log of the first stage (in moderngl's order) that does not compile, in
        moderngl's format (`GLSL Compiler failed`, stage, underline, log); None if all do."""
        for stage in _SHADER_TYPES:
            if stage in sources and (log := self.error_log(stage, sources[stage].text)):
                return f"GLSL Compiler failed\n\n{stage}\n{'=' * len(stage)}\n{log}\n"
        return None

    def error_log(self, stage: str, text: str) -> str | None:
        """The driver's log if `text` does not compile as `stage`, else None."""
        shader = self._create(_SHADER_TYPES[stage])
        try:
            source = (ctypes.c_char_p * 1)(text.encode("utf-8"))
            self._source(shader, 1, source, None)
            self._compile(shader)
            status, length = ctypes.c_int(), ctypes.c_int()
            self._get(shader, _COMPILE_STATUS, ctypes.byref(status))
            if status.value:
                return None
            self._get(shader, _INFO_LOG_LENGTH, ctypes.byref(length))
            log = ctypes.create_string_buffer(max(length.value, 1))
            self._info(shader, len(log), None, log)
            return log.value.decode("utf-8", "replace") or "compile failed"
        finally:
            self._delete(shader)


def _compile_error(log: str, sources: Mapping[str, ExpandedSource]) -> ShaderCompileError:
    """Map a moderngl compile/link log onto original files, stage by stage."""
    return ShaderCompileError(parse_log(log, {stage: s.files for stage, s in sources.items()}), log)


_ERROR_VERTEX = {
    2: "in vec2 in_position; void main() { gl_Position = vec4(in_position, 0.0, 1.0); }",
    3: """in vec3 in_position; uniform mat4 u_model; uniform mat4 u_view; uniform mat4 u_proj;
void main() { gl_Position = u_proj * u_view * u_model * vec4(in_position, 1.0); }""",
}
_ERROR_FRAGMENT = """out vec4 f_color;
void main() {
    // Diagonal magenta/black stripes: impossible to mistake for a real picture.
    float stripe = step(0.5, fract((gl_FragCoord.x + gl_FragCoord.y) / 16.0));
    f_color = vec4(mix(vec3(1.0, 0.0, 1.0), vec3(0.05), stripe), 1.0);
}"""


def error_program(ctx: moderngl.Context, position_size: int) -> moderngl.Program:
    """The stand-in for a program that never compiled; reads `in_position` (vec2 or vec3)."""
    return ctx.program(
        vertex_shader="#version 330\n" + _ERROR_VERTEX[position_size],
        fragment_shader="#version 330\n" + _ERROR_FRAGMENT,
    )
