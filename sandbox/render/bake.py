"""The bake cache: procedural textures rendered once into FBO textures, re-baked only when needed.

Every `<project>/shaders/textures/<name>.glsl` is one bake pass producing the texture `<name>`:
a fragment shader run over a fullscreen quad (vertex shader `shaders/lib/fullscreen.vert`,
which passes `in vec2 v_uv` in [0, 1]), writing `out vec4` (any name). A pass file declares,
in comments:

- `// @texture 2048x1024` (optionally followed by `rgba16f`; default `rgba8`): the default size.
  The width becomes the parameter `<name>.resolution` (64..4096); the height keeps the aspect.
  Without the line a pass is 512x512.
- `// @alpha data`: alpha holds data (a mask), not opacity; previews then show RGB alone.
- `uniform float u_x; // @param ...` (see `sandbox.gl.annotations`): its parameters, ids in the
  namespace `<name>`. Every pass must declare `<name>.seed` (an int); a missing seed is a
  problem reported by `problems()`, the pass still bakes.
- `uniform sampler2D u_stars; // @input stars`: the pass samples the texture of pass `stars`.
  Inputs are baked first; when an input re-bakes, every pass reading it re-bakes too. A missing
  input or a cycle is a problem; the sampler then reads nothing (black).

- `uniform float u_level; // @level fraction`: the cache sets `u_level` to the value of the
  pass's field above which the share `<name>.fraction` of the sphere's area lies, so a
  threshold at `u_level` covers exactly that share whatever the seed. A pass with `@level`
  must also declare `uniform int u_measure;`. The cache measures with the pass's own program
  (one compile per save): it draws it once with `u_measure = 1` into a 256x128 target of
  the pass's own format (llvmpipe compiles a program again for each target format), where
  the shader writes `level_field(field)` (shaders/lib/level.glsl: a field in [0, 1] split
  over red and green, field = (round(255 red) + green) / 255) and returns. The cache weights
  rows by cos(latitude) and takes the quantile; then it bakes with `u_measure = 0` and the
  levels set. The field must not depend on the level's parameter: moving the fraction
  re-bakes the pass without re-measuring; any other change of the pass re-measures.

The cache sets `uniform vec2 u_resolution` (target size in texels) for every pass that has it.

When does a pass re-bake (in `update()`)? When its program was rebuilt because its file or a
file it includes changed (`files_changed()` marks exactly those passes), when one of its own
parameters' registry revision moved (resolution included), or when an input re-baked. So
setting `earth.fraction` re-bakes Earth alone. A pass that never compiled bakes the magenta
error pattern; a pass that breaks later keeps its last good texture, with the error in
`problems()`.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import moderngl
import numpy as np

from sandbox.core.errors import Problem, SandboxError
from sandbox.core.params import ParamSpec, Registry
from sandbox.core.project import Project, outside, outside_message
from sandbox.gl.annotations import parse_annotations
from sandbox.gl.programs import ProgramSlot, error_program
from sandbox.gl.textures import FORMATS, BakeTarget, fullscreen_quad
from sandbox.gl.timings import FrameTimer

VERTEX_SHADER = "lib/fullscreen.vert"
PASS_FOLDER = "textures"
MIN_RESOLUTION = 64
MAX_RESOLUTION = 4096
DEFAULT_SIZE = (512, 512)

_TEXTURE = re.compile(r"^\s*//\s*@texture\b(.*)$")
_TEXTURE_ARGS = re.compile(r"^\s*(\d+)x(\d+)(?:\s+(\w+))?\s*$")
_ALPHA = re.compile(r"^\s*//\s*@alpha\s+(opacity|data)\s*$")
_INPUT = re.compile(r"//\s*@input\b(.*)$")
_SAMPLER = re.compile(r"^\s*uniform\s+sampler2D\s+(\w+)\s*;")
_LEVEL = re.compile(r"//\s*@level\b(.*)$")
_FLOAT_UNIFORM = re.compile(r"^\s*uniform\s+float\s+(\w+)\s*;")
MEASURE_SIZE = (256, 128)
MEASURE_UNIFORM = "u_measure"  # int: 1 while the cache measures the @level field
_MEASURE_DECLARATION = re.compile(rf"^\s*uniform\s+int\s+{MEASURE_UNIFORM}\s*;", re.MULTILINE)
_PASS_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_LEVEL_ID = re.compile(r"^[a-z][a-z0-9_]*\.[a-z][a-z0-9_]*$")  # `pass.param`: two parts


@dataclass(frozen=True)
class PassInfo:
    """What a pass file declares: default size, format, parameters and input passes."""

    name: str
    path: Path
    size: tuple[int, int]
    format: str
    params: tuple[ParamSpec, ...]
    inputs: dict[str, str] = field(default_factory=dict)  # sampler uniform → pass name
    levels: dict[str, str] = field(default_factory=dict)  # float uniform → share parameter id
    alpha: str = "opacity"  # or "data": alpha is a mask, not coverage

    @property
    def aspect(self) -> float:
        """Height over width."""
        return self.size[1] / self.size[0]

    @property
    def max_width(self) -> int:
        """The widest the target may be with neither side over MAX_RESOLUTION (a tall pass,
        `@texture 64x4096`, may not be as wide as a square one)."""
        return max(1, min(MAX_RESOLUTION, math.floor(MAX_RESOLUTION / self.aspect)))

    @property
    def resolution_spec(self) -> ParamSpec:
        widest = self.max_width
        lowest = min(MIN_RESOLUTION, widest)
        return ParamSpec(
            id=f"{self.name}.resolution",
            type="int",
            default=min(max(self.size[0], lowest), widest),
            min=lowest,
            max=widest,
            label="Resolution (width)",
            kind="bake",
            origin=str(self.path),
        )

    def target_size(self, width: int) -> tuple[int, int]:
        return width, max(1, round(width * self.aspect))


def parse_pass(text: str, path: Path) -> PassInfo:
    """Read a pass file's declarations; raise SandboxError (`path:line`) on a bad one."""
    name = path.stem
    if not _PASS_NAME.match(name):
        raise SandboxError(
            f"bake pass file name {path.name!r}: use lower-case letters, digits and _", path
        )
    size, fmt = DEFAULT_SIZE, "rgba8"
    inputs: dict[str, str] = {}
    levels: dict[str, str] = {}
    alpha = "opacity"
    for number, line in enumerate(text.splitlines(), start=1):
        if found := _ALPHA.match(line):
            alpha = found.group(1)
        if found := _TEXTURE.match(line):
            size, fmt = _texture_args(found.group(1), path, number, line)
        if found := _INPUT.search(line):
            sampler = _SAMPLER.match(line)
            source = found.group(1).strip()
            if not sampler or not _PASS_NAME.match(source):
                raise SandboxError(
                    "@input must follow `uniform sampler2D u_name;` and name one pass",
                    path,
                    number,
                    line.strip(),
                )
            inputs[sampler.group(1)] = source
        if found := _LEVEL.search(line):
            uniform = _FLOAT_UNIFORM.match(line)
            share = f"{name}.{found.group(1).strip()}"
            if not uniform or not _LEVEL_ID.match(share):
                raise SandboxError(
                    "@level must follow `uniform float u_name;` and name one parameter",
                    path,
                    number,
                    line.strip(),
                )
            levels[uniform.group(1)] = share
    if levels and not _MEASURE_DECLARATION.search(text):
        raise SandboxError(
            f"@level needs `uniform int {MEASURE_UNIFORM};` (1 while the cache measures the "
            "field: write it to red and return)",
            path,
        )
    params = parse_annotations(text, path, name, "bake")
    declared = {spec.id for spec in params}
    for share in levels.values():
        if share not in declared:
            raise SandboxError(f"@level {share}: the pass declares no such parameter", path)
    return PassInfo(name, path, size, fmt, tuple(params), inputs, levels, alpha)


def _texture_args(args: str, path: Path, number: int, line: str) -> tuple[tuple[int, int], str]:
    found = _TEXTURE_ARGS.match(args)
    if not found:
        raise SandboxError("@texture expects WIDTHxHEIGHT [rgba8|rgba16f]", path, number, line)
    width, height, fmt = int(found.group(1)), int(found.group(2)), found.group(3) or "rgba8"
    if fmt not in FORMATS:
        raise SandboxError(f"@texture format {fmt!r}: use one of {list(FORMATS)}", path, number)
    if not (0 < width <= MAX_RESOLUTION and 0 < height <= MAX_RESOLUTION):
        raise SandboxError(f"@texture size must be 1..{MAX_RESOLUTION}", path, number, line)
    return (width, height), fmt


@dataclass
class _Pass:
    info: PassInfo
    slot: ProgramSlot
    target: BakeTarget
    error: SandboxError | None = None  # the last parse error of its file
    bake_error: Problem | None = None  # the driver could not make its target
    reload_pending: bool = True
    serial: int = 0  # the cache's bake serial when this pass last baked (0: never)
    seen: dict[str, int] = field(default_factory=dict)  # param id → revision at last bake
    input_serials: dict[str, int] = field(default_factory=dict)
    vao: moderngl.VertexArray | None = None
    vao_generation: int = -1
    measure: _Measure | None = None


@dataclass
class _Measure:
    """The @level measurement of a pass: its float target and the field it measured."""

    target: BakeTarget
    seen: dict[str, int] | None = None  # revisions of the parameters it was measured with
    values: np.ndarray | None = None  # the field, sorted
    cumulative: np.ndarray | None = None  # area share at or below each value


class BakeCache:
    """Every bake pass of a project, its texture, and what needs re-baking.

    `textures` is a live dict, kept up to date in place: `textures[name]` is the pass's
    `moderngl.Texture` (mipmapped, repeat in u, clamp in v) once it baked. Look it up by name
    when drawing, since a resize replaces the object. `bakes[name]` counts the bakes of each
    pass. All methods run on the GL thread.
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        project: Project,
        registry: Registry | None = None,
        timer: FrameTimer | None = None,
    ):
        self.ctx = ctx
        self.project = project
        self.registry = registry if registry is not None else Registry()
        self.timer = timer or FrameTimer()  # each bake is its section `bake <name>`
        self.folder = (project.shaders / PASS_FOLDER).resolve()
        self.vertex = project.shaders / VERTEX_SHADER
        self.bakes: Counter[str] = Counter()
        self._passes: dict[str, _Pass] = {}
        self._serial = 0
        self._quad = fullscreen_quad(ctx)
        self._error_program: moderngl.Program | None = None
        self._error_vao: moderngl.VertexArray | None = None
        self._graph_problems: list[Problem] = []
        self.textures: dict[str, moderngl.Texture] = {}
        self.discover()

    @property
    def names(self) -> list[str]:
        """Pass names in bake order (inputs first)."""
        return self._order()

    @property
    def passes(self) -> dict[str, PassInfo]:
        """What each pass declares, by name."""
        return {name: item.info for name, item in sorted(self._passes.items())}

    def info(self, name: str) -> PassInfo:
        return self._get(name).info

    def slot(self, name: str) -> ProgramSlot:
        """The program slot of pass `name` (the release swaps in its minified program)."""
        return self._get(name).slot

    def size_of(self, name: str) -> tuple[int, int]:
        """The (width, height) texture `name` has, or will have at its next bake."""
        info = self._get(name).info
        return info.target_size(int(self.registry.values.get(f"{name}.resolution", info.size[0])))

    def discover(self) -> list[str]:
        """Scan the pass folder: add new pass files, drop deleted ones, re-read every file's
        declarations into the registry. Returns the pass names, sorted."""
        on_disk = {path.stem: path for path in self.folder.glob("*.glsl")}
        for name in set(self._passes) - set(on_disk):
            self._remove(name)
        for name, path in sorted(on_disk.items()):
            if name in self._passes:
                self._parse(self._passes[name])
            else:
                self._add(path)
        return sorted(self._passes)

    def invalidate_all(self) -> None:
        """Rebuild every program and re-bake every pass at the next `update()`."""
        for item in self._passes.values():
            item.reload_pending = True
            item.serial = 0

    def files_changed(self, paths: Iterable[Path]) -> set[str]:
        """Note changed files; returns the passes whose program must be rebuilt.

        A pass file that appeared is added, one that was deleted is removed (with its
        parameters), a changed pass file has its annotations re-read into the registry.
        """
        changed = {Path(p).resolve() for p in paths}
        for path in sorted(changed):
            if path.parent == self.folder and path.suffix == ".glsl":
                known = path.stem in self._passes
                if path.is_file() and not known:
                    self._add(path)
                elif not path.is_file() and known:
                    self._remove(path.stem)
        marked: set[str] = set()
        for name, item in self._passes.items():
            own = item.info.path.resolve()
            if own in changed:
                self._parse(item)
            if own in changed or changed & item.slot.files:
                item.reload_pending = True
                marked.add(name)
        return marked

    def update(self) -> list[str]:
        """Rebuild what changed and re-bake what is dirty, inputs first; returns those baked."""
        baked: list[str] = []
        for name in self._order():
            item = self._passes[name]
            rebuilt = self._rebuild(item)
            if rebuilt or item.serial == 0 or self._stale(item):
                with self.timer.section(f"bake {name}"):
                    self._bake(item)
                baked.append(name)
        return baked

    def compile(self) -> None:
        """Rebuild what changed without baking: what `problems()` reports, and all a release
        needs (it bakes in the player), without seconds of rendering."""
        for name in self._order():
            self._rebuild(self._passes[name])

    def _rebuild(self, item: _Pass) -> bool:
        """Recompile `item`'s program if a change is pending; True when it was rebuilt."""
        if not item.reload_pending:
            return False
        item.reload_pending = False
        rebuilt = item.slot.reload()
        if rebuilt and item.measure is not None:
            item.measure.seen = None
        return rebuilt

    def read(self, name: str) -> np.ndarray:
        """The texture `name` as an image: (height, width, 4) uint8, first row at v = 1."""
        return self._get(name).target.read()

    def problems(self) -> list[Problem]:
        """Parse, compile, seed and input problems of every pass, in bake order."""
        order = self._order()
        out = list(self._graph_problems)
        for name in order:
            item = self._passes[name]
            if item.error is not None:
                out.append(item.error.problem)
            if item.bake_error is not None:
                out.append(item.bake_error)
            out += item.slot.problems
            program = item.slot.program
            unused = program is not None and program.get(MEASURE_UNIFORM, None) is None
            if item.info.levels and unused:
                out.append(
                    Problem(
                        str(item.info.path),
                        0,
                        f"@level: {MEASURE_UNIFORM} is unused, so the level is measured on the "
                        "colour, not the field: write the field to red when it is 1",
                    )
                )
            if f"{name}.seed" not in self._owned(name) and item.error is None:
                out.append(
                    Problem(
                        str(item.info.path),
                        0,
                        f"bake pass {name} declares no seed: add "
                        "`uniform int u_seed; // @param 0..99999 = 1`",
                    )
                )
        return out

    def release(self) -> None:
        self.textures.clear()
        for name in list(self._passes):
            item = self._passes.pop(name)
            self._release_pass(item)
        self._quad.release()
        if self._error_vao is not None:
            self._error_vao.release()
        if self._error_program is not None:
            self._error_program.release()

    # --- passes -------------------------------------------------------------------------------

    def _add(self, path: Path) -> None:
        stages = {"vertex_shader": self.vertex, "fragment_shader": path}
        slot = ProgramSlot(self.ctx, f"texture:{path.stem}", stages, self.project.root)
        empty = PassInfo(path.stem, path, DEFAULT_SIZE, "rgba8", ())
        item = _Pass(empty, slot, BakeTarget(self.ctx))
        self._passes[path.stem] = item
        self._parse(item)

    def _remove(self, name: str) -> None:
        self.textures.pop(name, None)
        self._release_pass(self._passes.pop(name))
        self.registry.release_owner(_owner(name))

    def _release_pass(self, item: _Pass) -> None:
        if item.vao is not None:
            item.vao.release()
        item.slot.release()
        item.target.release()
        self._release_measure(item)

    def _release_measure(self, item: _Pass) -> None:
        if item.measure is not None:
            item.measure.target.release()
            item.measure = None

    def _parse(self, item: _Pass) -> None:
        """Re-read a pass file's declarations and bring the registry in line with them."""
        name = item.info.path.stem
        real = outside(item.info.path, self.project.root)
        if real is not None:  # not even read: its lines would show in messages
            item.error = SandboxError(outside_message(real), item.info.path)
            return
        try:
            text = item.info.path.read_text(encoding="utf-8")
            info = parse_pass(text, item.info.path)
        except (OSError, UnicodeDecodeError) as exc:
            item.error = SandboxError(f"cannot read bake pass: {exc}", item.info.path)
            return
        except SandboxError as exc:
            item.error = exc
            return
        errors = self.registry.claim(_owner(name), (info.resolution_spec, *info.params))
        item.error = errors[-1] if errors else None
        item.info = info
        if info.levels and item.measure is None:
            item.measure = _Measure(BakeTarget(self.ctx))
        elif not info.levels:
            self._release_measure(item)

    def _owned(self, name: str) -> set[str]:
        """The parameter ids pass `name` declares."""
        return self.registry.owned_by(_owner(name))

    def _get(self, name: str) -> _Pass:
        try:
            return self._passes[name]
        except KeyError:
            raise SandboxError(f"no texture {name!r} (known: {sorted(self._passes)})") from None

    # --- baking -------------------------------------------------------------------------------

    def _stale(self, item: _Pass) -> bool:
        name = item.info.name
        for param_id in self._owned(name):
            if self.registry.revision(param_id) != item.seen.get(param_id):
                return True
        return any(
            source in self._passes and self._passes[source].serial != item.input_serials.get(source)
            for source in item.info.inputs.values()
        )

    def _bake(self, item: _Pass) -> None:
        info = item.info
        width = self.registry.values.get(f"{info.name}.resolution", info.size[0])
        size = info.target_size(int(width))
        try:
            if item.target.ensure(size, info.format):
                self.textures[info.name] = item.target.texture  # type: ignore[assignment]
        except moderngl.Error as exc:  # the driver's limits or memory: say so, draw without it
            item.bake_error = Problem(
                str(info.path), 0, f"cannot make its {size[0]}x{size[1]} texture: {exc}"
            )
            item.target.release()
            self.textures.pop(info.name, None)
            self._mark_baked(item)  # tried: again only when its parameters change
            return
        item.bake_error = None
        inputs: list[tuple[int, moderngl.Texture]] = []
        if item.slot.program is not None:
            uniforms: dict[str, object] = {"u_resolution": item.target.size}
            for param_id in self._owned(info.name):
                spec = self.registry.spec(param_id)
                if spec.uniform:
                    uniforms[spec.uniform] = self.registry.values[param_id]
            for unit, (sampler, source) in enumerate(sorted(info.inputs.items())):
                texture = self._passes[source].target.texture if source in self._passes else None
                if texture is not None:
                    inputs.append((unit, texture))
                uniforms[sampler] = unit
            if info.levels:
                uniforms.update(self._levels(item, uniforms, inputs))
                uniforms[MEASURE_UNIFORM] = 0
            item.slot.set_uniforms(uniforms)
        item.target.render(self._vao(item), inputs)
        self._mark_baked(item)
        self.bakes[info.name] += 1

    def _mark_baked(self, item: _Pass) -> None:
        """Note the revisions and input serials this bake used (what `_stale` compares)."""
        self._serial += 1
        item.serial = self._serial
        item.seen = {pid: self.registry.revision(pid) for pid in self._owned(item.info.name)}
        item.input_serials = {
            source: self._passes[source].serial
            for source in item.info.inputs.values()
            if source in self._passes
        }

    def _levels(
        self,
        item: _Pass,
        uniforms: dict[str, object],
        inputs: list[tuple[int, moderngl.Texture]],
    ) -> dict[str, float]:
        """Values of the @level uniforms: quantiles of the measured field by sphere area.

        Measures (when the pass's other parameters or program changed) by drawing the pass's
        own program with `u_measure = 1` into the small float target."""
        measure = item.measure
        assert measure is not None
        shares = set(item.info.levels.values())
        seen = {
            pid: self.registry.revision(pid)
            for pid in self._owned(item.info.name)
            if pid not in shares
        }
        if measure.seen != seen:
            measure.target.ensure(MEASURE_SIZE, item.info.format)
            item.slot.set_uniforms({**uniforms, "u_resolution": MEASURE_SIZE, MEASURE_UNIFORM: 1})
            measure.target.render(self._vao(item), inputs)
            measure.values, measure.cumulative = _distribution(_unpack_field(measure.target))
            measure.seen = seen
        assert measure.values is not None and measure.cumulative is not None
        return {
            uniform: float(
                np.interp(
                    1.0 - float(self.registry.values[share]), measure.cumulative, measure.values
                )
            )
            for uniform, share in item.info.levels.items()
        }

    def _vao(self, item: _Pass) -> moderngl.VertexArray:
        """The quad's VAO for the pass's current program (or the error pattern)."""
        if item.slot.program is None:
            if self._error_vao is None:
                self._error_program = error_program(self.ctx, 2)
                self._error_vao = self._make_vao(self._error_program)
            return self._error_vao
        if item.vao is None or item.vao_generation != item.slot.generation:
            if item.vao is not None:
                item.vao.release()
            item.vao = self._make_vao(item.slot.program)
            item.vao_generation = item.slot.generation
        return item.vao

    def _make_vao(self, program: moderngl.Program) -> moderngl.VertexArray:
        return self.ctx.vertex_array(program, [(self._quad, "2f", "in_position")])

    def _order(self) -> list[str]:
        """Passes sorted so that inputs come first; records missing inputs and cycles."""
        problems: list[Problem] = []
        order: list[str] = []
        state: dict[str, int] = {}  # 1: visiting, 2: done

        def visit(name: str, chain: tuple[str, ...]) -> None:
            if state.get(name) == 2:
                return
            if state.get(name) == 1:
                cycle = " → ".join((*chain[chain.index(name) :], name))
                problems.append(Problem(str(self._passes[name].info.path), 0, f"cycle: {cycle}"))
                return
            state[name] = 1
            item = self._passes[name]
            for source in item.info.inputs.values():
                if source in self._passes:
                    visit(source, (*chain, name))
                else:
                    problems.append(
                        Problem(str(item.info.path), 0, f"@input {source}: no such bake pass")
                    )
            state[name] = 2
            order.append(name)

        for name in sorted(self._passes):
            visit(name, ())
        self._graph_problems = problems
        return order


def _unpack_field(target: BakeTarget) -> np.ndarray:
    """The field a measuring draw wrote with `level_field` (shaders/lib/level.glsl)."""
    pixels = target.read_floats()
    return (np.round(pixels[..., 0] * 255.0) + pixels[..., 1]) / 255.0


def _distribution(field: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sorted values of an equirectangular field and the sphere-area share at or below each."""
    height = field.shape[0]
    latitude = (0.5 - (np.arange(height) + 0.5) / height) * np.pi  # row 0 is the top
    weights = np.broadcast_to(np.cos(latitude)[:, None], field.shape).ravel()
    order = np.argsort(field.ravel(), kind="stable")
    cumulative = np.cumsum(weights[order])
    # Midpoints: a value's own texel counts half below, half above it.
    cumulative = (cumulative - 0.5 * weights[order]) / cumulative[-1]
    return field.ravel()[order], cumulative


def _owner(name: str) -> str:
    """How the registry names the owner of a pass's parameters."""
    return f"bake pass {name}"
