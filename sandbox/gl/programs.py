"""Program slots: compile into a new program, swap only on success, keep the last good one.

A slot is what render code holds instead of a `moderngl.Program`. When a reload fails, the
previous program keeps drawing and the slot keeps the error (file, line, message, offending line)
for the console. A slot that never compiled has no program; render code then draws with
`error_program`, a loud magenta pattern, instead of crashing.
"""

from __future__ import annotations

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
        try:
            self.compiles += 1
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
