"""The release's frame check: a frame of each scene drawn with the programs the sandbox
compiles and again with the minified text the intro compiles (its interface names read back
to the sandbox's, so the engine can set its uniforms), compared pixel for pixel. The minifier
claims identical pictures (tests/gl/test_minify_pixels.py); here that claim is checked on the
person's own project, so a minifier fault is a build error naming the scene and the programs,
never an intro that draws something else. Bake passes keep the sandbox's textures here: their
minified text is compiled and linked by sandbox/release/shader_check.py."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sandbox.core.errors import SandboxError
from sandbox.gl.offscreen import Offscreen
from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.glsl import units as glsl_units
from sandbox.release.glsl.minify import join_tokens, tokens
from sandbox.release.shader_check import Stage

SIZE = (128, 72)  # enough pixels to see a wrong term anywhere; cheap on a software renderer


def with_interface_names(text: str, interface: Mapping[str, str]) -> str:
    """Minified `text` with the release's interface names (old -> new) back to the old ones."""
    back = {new: old for old, new in interface.items()}
    units = glsl_rename.apply(glsl_units.parse(text, tokens), back)
    return glsl_units.write(units, lambda code: join_tokens(code, False))


def compare_frames(
    engine, programs: Sequence[tuple[str, Stage, Stage]], interface: Mapping[str, str]
) -> None:
    """SandboxError naming the first scene whose frame (at its middle) differs once the object
    programs `programs` (name, vertex, fragment) are swapped for their minified text."""
    scenes = engine.timeline.scenes if engine.timeline else ()
    times = [(scene.name, (scene.start + scene.end) / 2) for scene in scenes]
    before = [_frame(engine, t) for _, t in times]
    slots = engine.renderer.programs.slots
    kept = {}
    try:
        for name, vertex, fragment in programs:
            minified = engine.ctx.program(
                vertex_shader=with_interface_names(vertex.minified, interface),
                fragment_shader=with_interface_names(fragment.minified, interface),
            )
            kept[name] = slots[name].program
            _swap(slots[name], minified)
        after = [_frame(engine, t) for _, t in times]
    finally:
        for name, program in kept.items():
            slots[name].program.release()
            _swap(slots[name], program)
    for (scene, t), old, new in zip(times, before, after, strict=True):
        differ = np.any(old != new, axis=2)
        if differ.any():
            worst = int(np.abs(old.astype(int) - new.astype(int)).max())
            raise SandboxError(
                f"the minified programs draw scene {scene} (t={t:g} s) differently from the "
                f"sandbox: {int(differ.sum())} of {differ.size} pixels differ (by up to "
                f"{worst}/255); a minifier fault, programs {', '.join(n for n, _, _ in programs)}"
            )


def _swap(slot, program) -> None:
    slot.program = program
    slot.generation += 1  # VAOs and uniform caches keyed on it are rebuilt


def _frame(engine, t: float) -> np.ndarray:
    target = Offscreen(engine.ctx, SIZE)
    try:
        target.use()
        engine.render(t, SIZE)
        return target.read()
    finally:
        target.release()
