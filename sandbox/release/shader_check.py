"""The release's check of every minified program it writes: compiled and linked by the GL
driver, with the same active inputs and uniforms as the unminified program (under the
release's interface names), so that a minifier fault is a build error naming the shader and
never an intro that fails at start or draws something else."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import moderngl

from sandbox.core.errors import SandboxError


@dataclass(frozen=True)
class Stage:
    """One stage of a program as the release writes it."""

    label: str  # the shader as a person names it (path and defines)
    path: Path
    original: str  # the text the sandbox compiles
    minified: str  # the text the intro compiles


def check_program(
    ctx: moderngl.Context,
    name: str,
    vertex: Stage,
    fragment: Stage,
    interface: Mapping[str, str],
) -> None:
    """SandboxError naming the shader unless the minified program `name` compiles, links and
    has the active members of the original (renamed by `interface`)."""
    where = f"{vertex.label} + {fragment.label}"
    try:
        original = ctx.program(vertex_shader=vertex.original, fragment_shader=fragment.original)
    except moderngl.Error as error:
        raise SandboxError(f"program {name} ({where}) does not compile: {_first(error)}",
                           fragment.path) from error  # fmt: skip
    try:
        try:
            minified = ctx.program(vertex_shader=vertex.minified, fragment_shader=fragment.minified)
        except moderngl.Error as error:
            raise SandboxError(
                f"the minifier broke program {name} ({where}): the minified text does not "
                f"compile or link ({_first(error)})",
                fragment.path,
            ) from error
        want = {interface.get(member, member) for member in original}
        got = set(minified)
        minified.release()
    finally:
        original.release()
    if want != got:
        missing, extra = sorted(want - got), sorted(got - want)
        raise SandboxError(
            f"the minifier broke program {name} ({where}): its inputs and uniforms differ from "
            f"the original's (missing {', '.join(missing) or 'none'}; extra "
            f"{', '.join(extra) or 'none'})",
            fragment.path,
        )


def _first(error: Exception) -> str:
    """The driver's first error line (moderngl's message leads with a banner)."""
    lines = [line.strip() for line in str(error).splitlines() if "error" in line.lower()]
    return lines[0] if lines else " ".join(str(error).split())
