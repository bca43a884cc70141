"""A labelled contact sheet of generated ships, and one ship as a Wavefront OBJ file.

`render_ship_grid` draws each seed's ship with the project's ship shaders (the same program and
instancing path as the fleets), lit, in a three-quarter view fitted to its bounding sphere, on
a dark background, with the seed written in its cell, so a person can pick seeds.
"""

from __future__ import annotations

from math import ceil, radians, sin, sqrt
from pathlib import Path

import moderngl
import numpy as np
from PIL import Image, ImageDraw, ImageFont
from pyglm import glm

from sandbox.core.atomic import write_atomic
from sandbox.core.errors import SandboxError
from sandbox.core.params import Registry
from sandbox.core.project import Project, bundled_project_dir
from sandbox.procgen.mesh import Mesh
from sandbox.procgen.ships import PART_NAMES, SHIP_PARAMS, generate_ship, ship_spec_from_params
from sandbox.render.fleets import INSTANCE_FLOATS, FleetRenderer
from sandbox.render.frame import Frame, Programs
from sandbox.timeline.formations import SHIP_BASIS

BACKGROUND = (0.06, 0.07, 0.09)
LABEL_COLOUR = (200, 205, 215)
VIEW_DIRECTION = (1.0, 0.75, 1.4)  # from the ship towards the camera: front-right, above
LIGHT_DIRECTION = (-0.4, 0.9, 0.6)
FOV = 35.0


def _ship_registry(registry: Registry) -> Registry:
    for spec in SHIP_PARAMS:
        if spec.id not in registry.specs:
            registry.declare(spec)
    return registry


def ship_mesh(registry: Registry, seed: int) -> Mesh:
    """The generator's mesh for `seed` with the registry's ship parameters."""
    return generate_ship(ship_spec_from_params(registry.group("ships"), seed=seed))


def _frame(radius: float, aspect: float) -> Frame:
    direction = glm.normalize(glm.vec3(*VIEW_DIRECTION))
    distance = radius / sin(radians(FOV) / 2) * 1.05
    eye = direction * distance
    return Frame(
        view=glm.lookAt(eye, glm.vec3(0), glm.vec3(0, 1, 0)),
        proj=glm.perspective(glm.radians(FOV), aspect, distance * 0.05, distance * 3),
        camera_pos=tuple(eye),
        light_dir=tuple(glm.normalize(glm.vec3(*LIGHT_DIRECTION))),
        light_color=(1.0, 0.97, 0.92),
        ambient_light=(0.12, 0.12, 0.14),
        time=0.0,
    )


def _instance(mesh: Mesh) -> tuple[np.ndarray, float]:
    """One instance centring the ship in the fleets' frame (nose +z), and its bounding radius."""
    centre = (mesh.positions.min(axis=0) + mesh.positions.max(axis=0)) / 2
    radius = float(np.linalg.norm(mesh.positions - centre, axis=1).max())
    model = np.eye(4)
    model[:3, :3] = SHIP_BASIS
    model[:3, 3] = -SHIP_BASIS @ centre
    data = np.zeros((1, INSTANCE_FLOATS), dtype=np.float32)
    data[0, :16] = model.T.reshape(16)  # column-major for GL
    data[0, 16] = 0.5  # no colour variation: the scheme itself
    data[0, 17] = 1.0
    return data, radius


def render_ship_grid(
    ctx: moderngl.Context,
    registry: Registry,
    seeds: list[int],
    cell: int,
    project: Project | None = None,
) -> Image.Image:
    """A grid image, `cell` pixels per ship, of the ships for `seeds`, each labelled.

    Raises SandboxError when the ship shaders do not compile or a seed cannot be generated.
    """
    if not seeds:
        raise SandboxError("no seeds to render")
    if cell < 16:
        raise SandboxError(f"cell size {cell} is too small (at least 16 pixels)")
    registry = _ship_registry(registry)
    root = project.root if project is not None else bundled_project_dir()
    programs = Programs(ctx, root, registry)  # ship.frag's @param lines: colours, material
    fleets = FleetRenderer(ctx, programs, registry)
    programs.reload("ship")
    slot = programs.slots["ship"]
    if slot.program is None:
        raise slot.error or SandboxError("ship shaders did not compile")
    previous = ctx.fbo or ctx.detect_framebuffer()
    samples = 4 if ctx.max_samples >= 4 else 0
    colour = ctx.renderbuffer((cell, cell), 4, samples=samples)
    depth = ctx.depth_renderbuffer((cell, cell), samples=samples)
    target = ctx.framebuffer([colour], depth)
    resolved = ctx.simple_framebuffer((cell, cell)) if samples else target
    cols = ceil(sqrt(len(seeds)))
    rows = ceil(len(seeds) / cols)
    sheet = Image.new("RGB", (cols * cell, rows * cell), tuple(int(c * 255) for c in BACKGROUND))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=max(10, cell // 14))
    try:
        for index, seed in enumerate(seeds):
            mesh = ship_mesh(registry, seed)
            data, radius = _instance(mesh)
            target.use()
            ctx.viewport = (0, 0, cell, cell)
            ctx.clear(*BACKGROUND, 1.0, depth=1.0)
            ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            fleets.draw_groups(_frame(radius, 1.0), {seed: data})
            if fleets.problems:
                raise SandboxError(f"seed {seed}: {fleets.problems[0].message}")
            if samples:
                ctx.copy_framebuffer(resolved, target)
            pixels = np.frombuffer(resolved.read(components=3), dtype=np.uint8)
            image = Image.fromarray(pixels.reshape(cell, cell, 3)[::-1])
            x, y = (index % cols) * cell, (index // cols) * cell
            sheet.paste(image, (x, y))
            margin = cell // 24
            draw.text((x + margin, y + margin), f"seed {seed}", fill=LABEL_COLOUR, font=font)
    finally:
        previous.use()
        for obj in {target, resolved, colour, depth}:
            obj.release()
        fleets.release()
        programs.release()
    return sheet


def ship_obj_text(mesh: Mesh, name: str) -> str:
    """Wavefront OBJ text of a mesh: v/vt/vn per vertex, faces grouped by ship part."""
    lines = [f"# {name}: generated by intro-sandbox", f"o {name}"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.positions]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in mesh.uvs]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.normals]
    group = None
    for a, b, c in mesh.indices + 1:  # OBJ indices are 1-based
        if mesh.part is not None and mesh.part[a - 1] != group:
            group = mesh.part[a - 1]
            lines.append(f"g {PART_NAMES[group] if group < len(PART_NAMES) else group}")
        lines.append(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}")
    return "\n".join(lines) + "\n"


def write_ship_obj(registry: Registry, seed: int, path: Path | str) -> Path:
    """Write the ship for `seed` (generator axes: nose +y) as an OBJ file; returns the path."""
    mesh = ship_mesh(_ship_registry(registry), seed)
    target = Path(path)
    write_atomic(target, ship_obj_text(mesh, f"ship_{seed}"))
    return target
