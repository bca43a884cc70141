"""Program slots: compile into a new program, swap only on success, keep the last good one.

A slot is what render code holds instead of a `moderngl.Program`. When a reload fails, the
previous program keeps drawing and the slot keeps the error (file, line, message, offending line)
for the console. A slot that never compiled has no program; render code then draws with
`error_program`, a loud magenta pattern, instead of crashing.
"""

from __future__ import annotations

import ctypes
import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import moderngl

from sandbox.core.errors import Problem, SandboxError, ShaderCompileError
from sandbox.gl.errors import parse_log
from sandbox.gl.raw import context_loader, gl_function
from sandbox.gl.source import ExpandedSource, IncludeError, expand

STAGES = ("vertex_shader", "geometry_shader", "fragment_shader")
# How a stage file becomes the driver's text: (path, project root, defines) → ExpandedSource.
Expander = Callable[[Path, Path, Mapping[str, str]], ExpandedSource]


_GENERATIONS = itertools.count(1)  # every swap of every slot its own number


@dataclass(frozen=True)
class Prepared:
    """A slot's stage sources as read from disk, ready to compile."""

    sources: Mapping[str, ExpandedSource]
    files: frozenset[Path]  # every file they were read from

    @property
    def stage_texts(self) -> dict[str, str]:
        """The driver's text of each stage, by moderngl's stage name."""
        return {stage: source.text for stage, source in self.sources.items()}

    @property
    def texts(self) -> tuple[str, ...]:
        return tuple(source.text for source in self.sources.values())


class ProgramSlot:
    """One named GL program built from shader files on disk.

    `generation` is new with every successful swap, and unique across all slots: caches of
    objects that belong to a program (VAOs) key on the slot's name and it, never on GL ids,
    which GL reuses, so a slot made again under the same name never meets the VAOs of the
    released program it replaces.
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        name: str,
        stages: Mapping[str, Path],
        project_root: Path,
        defines: Mapping[str, str] | None = None,
        expander: Expander = expand,
    ):
        """`expander` reads a stage file (default: `expand`, includes and defines; a
        Shadertoy-style fragment shader is wrapped by sandbox.gl.shadertoy.expand_stage)."""
        unknown = set(stages) - set(STAGES)
        if unknown:
            raise ValueError(f"unknown shader stages {sorted(unknown)}")
        self.ctx = ctx
        self.name = name
        self.stages = dict(stages)
        self.project_root = project_root
        self.defines = dict(defines or {})
        self.expander = expander
        self.program: moderngl.Program | None = None
        self.error: SandboxError | None = None
        self.generation = 0
        self.compiles = 0
        self._good_files: frozenset[Path] = frozenset()
        self._tried_files: frozenset[Path] = frozenset(p.resolve() for p in stages.values())
        self._good_text: tuple[str, ...] = ()
        self._leaks = LeakGuard.of(ctx)

    @property
    def files(self) -> frozenset[Path]:
        """Every file this slot depends on: those of the last good build and of the last try."""
        return self._good_files | self._tried_files

    @property
    def built_files(self) -> frozenset[Path]:
        """The files of the program drawing now (empty until one compiled)."""
        return self._good_files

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
        prepared = self.prepare()
        return prepared is not None and self.build(prepared)

    def prepare(self) -> Prepared | None:
        """Read and expand the stage files: what `build` compiles, or None when there is
        nothing to compile (a file could not be read, the error is in `error` now; or the text
        is the one drawing now). A background build compiles the same texts first."""
        sources: dict[str, ExpandedSource] = {}
        try:
            for stage, path in self.stages.items():
                sources[stage] = self.expander(path, self.project_root, self.defines)
        except SandboxError as exc:
            # Keep watching what was read so far (and a missing include's candidates), so the
            # save that fixes the problem triggers the rebuild.
            tried = self._files_of(sources) | {p.resolve() for p in self.stages.values()}
            if isinstance(exc, IncludeError):
                tried |= exc.paths
            self._tried_files = frozenset(tried)
            self.error = exc
            return None
        self._tried_files = self._files_of(sources)
        prepared = Prepared(sources, self._tried_files)
        if self.program is not None and prepared.texts == self._good_text:
            self.error = None  # same program text as the one running: nothing to compile
            return None
        return prepared

    def build(self, prepared: Prepared) -> bool:
        """Compile `prepared` and draw with it from now on; on a compile error the last good
        program stays and `error` says where. True when the new program is in use."""
        self.compiles += 1
        stages = prepared.stage_texts
        try:
            if self._leaks is not None:
                program = self._leaks.program(self.ctx, stages)
            else:
                program = self.ctx.program(**stages)
        except moderngl.Error as exc:
            self.error = _compile_error(str(exc), prepared.sources)
            return False
        if self.program is not None:
            self.program.release()
        self.program = program
        self._good_files = prepared.files
        self._good_text = prepared.texts
        self.error = None
        self.generation = next(_GENERATIONS)
        return True

    def adopt(self, program: moderngl.Program) -> moderngl.Program | None:
        """Draw with `program` from now on, under a new generation; returns the program it
        replaces, which the caller keeps (the release's frame check swaps minified programs
        in and back)."""
        previous, self.program = self.program, program
        self.generation = next(_GENERATIONS)
        return previous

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


# GL enums of the leak guard.
_LINK_STATUS, _DELETE_STATUS = 0x8B82, 0x8B80
# More program names than this between the guard's probes: the driver does not hand out names
# in order, so nothing is freed rather than guessing.
_MAX_NAMES_BETWEEN_PROBES = 64


class LeakGuard:
    """Builds programs with `ctx.program` and frees what it leaks when a stage fails to compile.

    `ctx.program` (moderngl 5.13) creates the GL program, then compiles and attaches the stages
    in order; when one fails to compile it returns without deleting the program or the stages
    already attached (it does clean up after a failed link): one program and up to two shaders
    per broken save. moderngl cannot adopt a program linked elsewhere, and compiling each stage
    alone first to find the error would make the driver compile every save twice. So the build
    runs between two probe programs made right before and right after it: a driver hands out
    program names in order (ascending, or the lowest free one, which is also above the first
    probe since nothing is freed in between), so the program moderngl left behind is a
    program named between the probes that is not linked. It is deleted with its shaders.
    """

    def __init__(self, load: Any):
        u, i, pointer = ctypes.c_uint, ctypes.c_int, ctypes.POINTER

        def function(name: str, result: Any, *args: Any) -> Any:
            return gl_function(load, name, result, *args)

        self._create = function("glCreateProgram", u)
        self._delete = function("glDeleteProgram", None, u)
        self._is_program = function("glIsProgram", ctypes.c_ubyte, u)
        self._get = function("glGetProgramiv", None, u, u, pointer(i))
        self._attached = function("glGetAttachedShaders", None, u, i, pointer(i), pointer(u))
        self._delete_shader = function("glDeleteShader", None, u)

    @classmethod
    def of(cls, ctx: moderngl.Context) -> LeakGuard | None:
        """The guard for `ctx`, through moderngl's loader; None where it has none."""
        load = context_loader(ctx)
        try:
            return cls(load) if load is not None else None
        except LookupError:
            return None

    def program(self, ctx: moderngl.Context, stages: Mapping[str, str]) -> moderngl.Program:
        """`ctx.program(**stages)`; on a failed build, its leak is freed before the raise."""
        before = self._create()
        try:
            return ctx.program(**stages)
        except moderngl.Error:
            # moderngl leaves GL_INVALID_OPERATION pending after a failed build; reading the
            # flag clears it, so it is not blamed on whatever GL call comes next.
            _ = ctx.error
            after = self._create()
            self._free_unlinked(before, after)
            self._delete(after)
            raise
        finally:
            self._delete(before)

    def _free_unlinked(self, before: int, after: int) -> None:
        if not 0 < after - before <= _MAX_NAMES_BETWEEN_PROBES:
            return
        status = ctypes.c_int()
        for name in range(before + 1, after):
            if not self._is_program(name):
                continue
            self._get(name, _LINK_STATUS, ctypes.byref(status))
            linked = status.value
            self._get(name, _DELETE_STATUS, ctypes.byref(status))
            if linked or status.value:
                continue
            shaders, count = (ctypes.c_uint * 8)(), ctypes.c_int()
            self._attached(name, len(shaders), ctypes.byref(count), shaders)
            self._delete(name)
            for shader in shaders[: count.value]:
                self._delete_shader(shader)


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
