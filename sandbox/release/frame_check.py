"""The release's frame check: a frame of each scene drawn with the programs the sandbox
compiles and again with the minified text the intro compiles (its interface names read back
to the sandbox's, so the engine can set its uniforms), compared pixel for pixel. The minifier
claims identical pictures (tests/gl/test_minify_pixels.py); here that claim is checked on the
person's own project, so a minifier fault is a build error naming the scene and the programs,
never an intro that draws something else. The bake passes are swapped too, and each texture
they bake is compared before the frames (baked at most BAKE_WIDTH wide for the check: a
renaming fault shows at any size, and it bakes twice)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sandbox.core.errors import SandboxError
from sandbox.gl.offscreen import Offscreen
from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.glsl import units as glsl_units
from sandbox.release.glsl.minify import join_tokens, tokens
from sandbox.release.shader_check import Stage

Programs = Sequence[tuple[str, Stage, Stage]]  # (name, vertex, fragment)
SIZE = (128, 72)  # enough pixels to see a wrong term anywhere; cheap on a software renderer
BAKE_WIDTH = 256  # the textures' width while checking (each pass's resolution at most)


def with_interface_names(text: str, interface: Mapping[str, str]) -> str:
    """Minified `text` with the release's interface names (old -> new) back to the old ones."""
    back = {new: old for old, new in interface.items()}
    units = glsl_rename.apply(glsl_units.parse(text, tokens), back)
    return glsl_units.write(units, lambda code: join_tokens(code, False))


def compare_frames(
    engine, objects: Programs, bakes: Programs, interface: Mapping[str, str]
) -> None:
    """SandboxError naming the first bake pass whose texture, or else the first scene whose
    frame (at its middle), differs once the object programs `objects` and the bake passes
    `bakes` (name, vertex, fragment) are swapped for their minified text."""
    resolutions = {f"{name}.resolution" for name, _, _ in bakes}
    resolutions &= {spec.id for spec in engine.registry}
    widths = {pid: engine.registry.get(pid) for pid in resolutions}
    try:
        for pid, width in widths.items():  # a fault shows at any size: bake small, twice
            engine.registry.set(pid, min(int(width), BAKE_WIDTH))
        _compare(engine, objects, bakes, interface)
    finally:
        for pid, width in widths.items():
            engine.registry.set(pid, width)


def _compare(engine, objects: Programs, bakes: Programs, interface: Mapping[str, str]) -> None:
    scenes = engine.timeline.scenes if engine.timeline else ()
    times = [(scene.name, (scene.start + scene.end) / 2) for scene in scenes]
    before = [_frame(engine, t) for _, t in times]  # the first bakes every texture
    textures = {name: engine.bakes.read(name) for name, _, _ in bakes}
    slots = [(name, engine.renderer.programs.slots[name], v, f) for name, v, f in objects]
    slots += [(f"bake {name}", engine.bakes.slot(name), v, f) for name, v, f in bakes]
    kept = []
    try:
        for _, slot, vertex, fragment in slots:
            minified = engine.ctx.program(
                vertex_shader=with_interface_names(vertex.minified, interface),
                fragment_shader=with_interface_names(fragment.minified, interface),
            )
            kept.append((slot, slot.adopt(minified)))
        engine.bakes.invalidate_all()  # re-baked with the minified passes (same text: kept)
        after = [_frame(engine, t) for _, t in times]
        baked = {name: engine.bakes.read(name) for name, _, _ in bakes}
    finally:
        for slot, program in kept:
            slot.adopt(program).release()
        engine.bakes.invalidate_all()
    for (name, _, fragment), old in zip(bakes, textures.values(), strict=True):
        _same(old, baked[name], f"bake pass {name} ({fragment.label}) bakes its texture")
    names = ", ".join(n for n, _, _ in objects)
    for (scene, t), old, new in zip(times, before, after, strict=True):
        _same(old, new, f"the programs {names} draw scene {scene} (t={t:g} s)")


def _same(old: np.ndarray, new: np.ndarray, what: str) -> None:
    differ = np.any(old != new, axis=-1)
    if differ.any():
        worst = int(np.abs(old.astype(int) - new.astype(int)).max())
        raise SandboxError(
            f"minified, {what} differently from the sandbox: {int(differ.sum())} of "
            f"{differ.size} pixels differ (by up to {worst}/255); a minifier fault"
        )


def _frame(engine, t: float) -> np.ndarray:
    target = Offscreen(engine.ctx, SIZE)
    try:
        target.use()
        engine.render(t, SIZE)
        return target.read()
    finally:
        target.release()
