"""The render part of the release's C data (declared in the player's data/render.h).

Every program the sandbox compiles — the object programs of the scene renderer and one bake
pass per texture — as the text the driver gets from the sandbox (`expand` with the slot's
defines), minified without folding uniforms (the minifier draws pixel-identical pictures that
way), plus which parameter drives which uniform, the passes in bake order with their sizes,
formats, inputs and @level uniforms, and the renderer's constants.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.core.params import Registry
from sandbox.gl import offscreen
from sandbox.gl.programs import Expander
from sandbox.gl.source import expand
from sandbox.release.c_constants import check_limit
from sandbox.release.c_literal import c_string
from sandbox.release.compile import PLAYER_DIR
from sandbox.release.data_params import param_order
from sandbox.release.glsl.minify import minify
from sandbox.release.glsl.rename import NameClash
from sandbox.release.names import release_names
from sandbox.release.part import DataPart
from sandbox.release.shader_check import Stage, check_program
from sandbox.render import bake, frame, planets
from sandbox.render.shader_objects import CASTER, GL_SAMPLER_2D

UNIFORM_TYPES = {
    "float": "UNIFORM_FLOAT",
    "int": "UNIFORM_INT",
    "bool": "UNIFORM_INT",
    "vec2": "UNIFORM_VEC2",
    "vec3": "UNIFORM_VEC3",
    "color": "UNIFORM_VEC3",
    "vec4": "UNIFORM_VEC4",
}
FORMATS = {"rgba8": "FORMAT_RGBA8", "rgba16f": "FORMAT_RGBA16F", "rgba32f": "FORMAT_RGBA32F"}


class _Writer:
    """C definitions collected in order, with a count of the bytes of data they hold."""

    def __init__(self, root: Path, params: dict[str, int] | None = None) -> None:
        self.names = release_names(root, PLAYER_DIR)  # short names, one spelling everywhere
        self.params = params or {}  # parameter id -> its place in intro_params[] (data_params)
        self.lines: list[str] = []
        self.size = 0
        self.items: list[tuple[str, bytes]] = []  # each shader's text, for the size profile
        self.last: Stage | None = None  # the stage `shader` wrote last
        self.programs: list[tuple[str, Stage, Stage]] = []  # to check once written

    def shader(self, path: Path, root: Path, defines: dict[str, str] | None = None,
               expander: Expander = expand) -> str:  # fmt: skip
        """A C string literal of the minified, expanded shader (what the sandbox compiles)."""
        names = self.names
        label = path.relative_to(root).as_posix() + (f" [{', '.join(defines)}]" if defines else "")
        try:
            source = expander(path, root, defines or {}).text
            text = minify(
                source,
                names=names.preferred,
                interface=names.interface,
            )
        except NameClash as clash:
            raise SandboxError(
                f"the minifier cannot keep the meaning of {label}: {clash}", path
            ) from clash
        self.size += len(text) + 1
        self.items.append((label, text.encode()))
        self.last = Stage(label, path, source, text)
        return c_string(text)

    def uniforms(self, name: str, pairs: Iterable[tuple[str, str]], registry: Registry) -> str:
        """A ParamUniform table `name` for (uniform, parameter id) pairs; its initializer. A
        parameter is written as its place in intro_params[], so the release holds no ids."""
        rows = [
            f"{{{c_string(uniform)}, {self.param(param, name)}, "
            f"{UNIFORM_TYPES[registry.spec(param).type]}}}"
            for uniform, param in pairs
        ]
        if not rows:
            return "{0, 0}"
        self.size += sum(len(u) + 9 for u, _ in pairs)
        self.lines.append(
            f"static const ParamUniform {name}[] = {{\n  " + ",\n  ".join(rows) + "\n};"
        )
        return f"{{{name}, {len(rows)}}}"

    def param(self, param: str, where: str) -> int:
        """The place of the parameter `param` in intro_params[] (SandboxError naming `where`)."""
        if param not in self.params:
            raise SandboxError(f"{where}: parameter {param} is not in the release's table")
        return self.params[param]

    def strings(self, name: str, items: list[str]) -> str:
        if not items:
            return "0"
        self.size += sum(len(i) + 1 for i in items)
        self.lines.append(
            f"static const char *const {name}[] = {{{', '.join(map(c_string, items))}}};"
        )
        return name

    def ints(self, name: str, items: list[int]) -> str:
        if not items:
            return "0"
        self.size += 4 * len(items)
        self.lines.append(f"static const int {name}[] = {{{', '.join(map(str, items))}}};")
        return name


Programs = list[tuple[str, Stage, Stage]]  # (name, vertex, fragment) as the intro has them


def minified_programs(inputs) -> tuple[Programs, Programs, dict[str, str]]:
    """The object programs and the bake passes (by pass name) as the intro compiles them,
    and the release's interface names: what sandbox/release/frame_check.py draws with."""
    engine = inputs.engine
    root = engine.project.root
    out = _Writer(root)
    for name, slot in engine.renderer.programs.slots.items():
        _object_program(out, name, slot, root)
    out.shader(engine.bakes.vertex, root)
    vertex = out.last
    bakes = []
    for name in engine.bakes.names:
        out.shader(engine.bakes.info(name).path, root)
        bakes.append((name, vertex, out.last))
    return out.programs, bakes, out.names.interface


def _object_program(out: _Writer, name: str, slot, root: Path) -> tuple[str, str]:
    """The C literals of an object program's two stages (both kept in `out.programs`)."""
    vertex = out.shader(slot.stages["vertex_shader"], root, slot.defines, slot.expander)
    vertex_stage = out.last
    fragment = out.shader(slot.stages["fragment_shader"], root, slot.defines, slot.expander)
    out.programs.append((name, vertex_stage, out.last))
    return vertex, fragment


def part(inputs) -> DataPart:
    """Programs, bake passes, uniform tables and constants of the loaded engine."""
    engine = inputs.engine
    registry = engine.registry
    root = engine.project.root
    _, order = param_order(inputs.export.params)
    out = _Writer(root, {p.spec.id: i for i, p in enumerate(order)})

    programs = []
    objects = engine.renderer.programs
    slots = list(objects.slots)
    for index, (name, slot) in enumerate(objects.slots.items()):
        vertex, fragment = _object_program(out, name, slot, root)
        pairs = [(s.uniform, s.id) for s in objects.params.specs(name) if s.uniform]
        params = out.uniforms(f"program_params_{index}", pairs, registry)
        caster = name + CASTER  # a shader object's shadow-map program, if it casts
        caster_index = slots.index(caster) if caster in slots else -1
        row = f"  {{{c_string(name)},\n{vertex},\n{fragment},\n  {params}, {caster_index}}}"
        programs.append(row)

    order = engine.bakes.names
    check_limit("MAX_PASSES", len(order), "bake passes")
    _check_shader_objects(engine)
    passes = []
    bake_fragments = []
    for name in order:
        info = engine.bakes.info(name)
        params = [(s.uniform, s.id) for s in info.params if s.uniform]
        uniforms = out.uniforms(f"bake_uniforms_{name}", params, registry)
        samplers = sorted(info.inputs.items())
        check_limit("MAX_INPUTS", len(samplers), f"@input samplers in one pass ({name})")
        levels = sorted(info.levels.items())
        fragment = out.shader(info.path, root)
        bake_fragments.append((name, out.last))
        resolution = out.param(f"{name}.resolution", f"bake pass {name}")
        passes.append(
            f"  {{{c_string(name)},\n{fragment},\n"
            f"  {info.size[0]}, {info.size[1]}, {resolution}, {FORMATS[info.format]}, {uniforms},\n"
            f"  {out.strings(f'bake_samplers_{name}', [s for s, _ in samplers])}, "
            f"{out.ints(f'bake_inputs_{name}', [order.index(p) for _, p in samplers])}, "
            f"{len(samplers)},\n"
            f"  {out.strings(f'bake_levels_{name}', [u for u, _ in levels])}, "
            f"{out.ints(f'bake_shares_{name}', [out.param(p, name) for _, p in levels])}, "
            f"{len(levels)}}}"
        )

    materials = []
    for name in planets.MATERIALS:
        pairs = [(s.uniform, s.id) for s in planets.PLANET_PARAMS if s.group == name and s.uniform]
        atmosphere = out.param(f"{name}.atmosphere", f"material {name}")
        materials.append(f"  {{{atmosphere}, {out.uniforms(f'material_{name}', pairs, registry)}}}")
    vertex = out.shader(engine.bakes.vertex, root)
    out.programs += [(f"bake {name}", out.last, stage) for name, stage in bake_fragments]
    for name, vertex_stage, fragment_stage in out.programs:
        check_program(engine.ctx, name, vertex_stage, fragment_stage, out.names.interface)

    source = "\n".join(out.lines) + "\n"
    source += "const ProgramSource render_programs[] = {\n" + ",\n".join(programs) + "\n};\n"
    source += f"const int render_program_count = {len(programs)};\n"
    source += f"const char bake_vertex[] =\n{vertex};\n"
    source += "const BakePass bake_passes[] = {\n" + ",\n".join(passes) + "\n};\n"
    source += f"const int bake_pass_count = {len(passes)};\n"
    source += "const Material planet_materials[] = {\n" + ",\n".join(materials) + "\n};\n"
    source += f"const int planet_material_count = {len(materials)};\n"
    source += _music_clock(engine.song, out)
    constants = (
        frame.NEAR,
        frame.FAR,
        frame.SUN_DISTANCE,
        planets.ATMOSPHERE_SHELL,
        planets.ATMOSPHERE_DEPTH,
    )
    source += (
        "const RenderConstants render_constants = {"
        + ", ".join(f"{v:.17g}" for v in constants)
        + f", {planets.STACKS}, {planets.SLICES}, {bake.MEASURE_SIZE[0]}, {bake.MEASURE_SIZE[1]}, "
        + f"{c_string(bake.MEASURE_UNIFORM)}, {offscreen.DEFAULT_SAMPLES}}};\n"
    )
    return DataPart("render", source, out.size, tuple(out.items))


def _music_clock(song, out: _Writer) -> str:
    """The tempo map's tables for render/music.c (empty without a song)."""
    tempo, meter = song.tempo_map.tables() if song is not None else ([], [])
    ticks_per_beat = song.tempo_map.ticks_per_beat if song is not None else 1
    out.size += 8 * (3 * len(tempo) + 4 * len(meter) + 1)

    def rows(items: list[tuple[float, ...]]) -> str:
        return ",\n".join("  {" + ", ".join(repr(v) for v in row) + "}" for row in items) or "  {0}"

    return (
        f"const TempoRow music_tempo[] = {{\n{rows(tempo)}\n}};\n"
        f"const int music_tempo_count = {len(tempo)};\n"
        f"const MeterRow music_meter[] = {{\n{rows(meter)}\n}};\n"
        f"const int music_meter_count = {len(meter)};\n"
        f"const double music_ticks_per_beat = {float(ticks_per_beat)!r};\n"
    )


def _check_shader_objects(engine) -> None:
    """What the player's render/objects.c holds: sphere details and samplers per program."""
    shaders = [
        decl
        for scene in (engine.timeline.scenes if engine.timeline else ())
        for decl in scene.objects
        if decl.type == "shader"
    ]
    spheres = {d.props["segments"] for d in shaders if d.props["mesh"] == "sphere"}
    check_limit("MAX_SPHERES", len(spheres), "sphere details (segments) of shader objects")
    for name in engine.renderer.shaders.slots:
        program = engine.renderer.programs.slots[name].program
        members = [program[m] for m in program] if program is not None else []
        samplers = [m for m in members if getattr(m, "gl_type", None) == GL_SAMPLER_2D]
        check_limit("MAX_SAMPLERS", len(samplers), f"sampler2D uniforms in {name}")
