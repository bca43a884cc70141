"""Soak: reload cycles alternating good and broken files while the intro loops, with accounting.

Headless (EGL), on a copy of the bundled project. Each cycle saves one file, routes it through
the engine (directly, or with `--watcher` through the real `ChangeWatcher`), advances the
playback time (looping the intro), draws a frame, then checks:
- problems: a broken save must show a problem located in the saved file, a good one none;
- the picture: a frame at fixed reference times must equal the one drawn before the first
  cycle (a good save changes nothing visible; a broken one keeps the last good program or
  timeline);
- `ctx.error` stays GL_NO_ERROR.

Ten cycles make one round: (a) texture pass shaders/textures/earth.glsl broken → good, (b) the
library shaders/lib/noise.glsl broken → good (it reaches four passes and the planet program),
(c) object shader shaders/objects/planet.frag broken → good, (d) scene scenes/02_*.toml broken
TOML → good → invalid action → good. Good saves alternate between two texts (the original and
one with a harmless extra line) so that every good save compiles, swaps and re-bakes; broken
ones are syntax errors (GLSL, TOML) and an unknown scene action.

GL objects are counted by asking the driver, through the context's own function loader:
`glIs{Buffer,Texture,Framebuffer,Renderbuffer,VertexArray,Program,Shader,Sampler,Query}` for
every object name from 1 up to the name the driver would hand out next (a name made and deleted
at once; Mesa's program and VAO names only ever grow) and on until 1024 unused names in a row
(for drivers that reuse the lowest free name). That sees objects no wrapper shows (moderngl's own,
e.g. those a failed build leaves behind), unlike `ctx.objects`, which only lists wrappers
garbage-collected under `gc_mode="context_gc"`. Live moderngl wrappers (in `gc.get_objects()`,
not released) are counted beside it. Memory is VmRSS from /proc/self/status. Counts are taken
after warm-up and at the end (and every `--sample-every` cycles); a leak shows as growth between
them. At the end the engine is released and what is left is counted (should be nothing).

    python bench/soak.py [--cycles 1000] [--warmup 50] [--watcher] [--json]
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import json
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path

import moderngl
import numpy as np

from sandbox.core.errors import Problem
from sandbox.core.project import Project, new_project
from sandbox.engine.engine import Engine
from sandbox.files.watch import ChangeWatcher
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen

EARTH = "shaders/textures/earth.glsl"
NOISE = "shaders/lib/noise.glsl"
PLANET = "shaders/objects/planet.frag"
SCENE_GLOB = "scenes/02_*.toml"
# Reference times: Mars and the departing fleets (scene 2, the one the soak edits), the nebula
# of deep space (scene 3), the missiles of the finale and the exploding Earth (scene 4). Drawn
# at every cycle, they also make every lazily built GL object (a vertex array per particle
# kind, the nebula pass's) exist before the warm-up count.
REFERENCE_TIMES = (30.0, 47.0, 58.0, 66.0)
GL_KINDS = (
    "Buffer",
    "Texture",
    "Framebuffer",
    "Renderbuffer",
    "VertexArray",
    "Program",
    "Shader",
    "Sampler",
    "Query",
)
WRAPPER_KINDS = (
    moderngl.Buffer,
    moderngl.Texture,
    moderngl.Framebuffer,
    moderngl.Renderbuffer,
    moderngl.VertexArray,
    moderngl.Program,
    moderngl.Sampler,
    moderngl.Query,
    moderngl.Scope,
)
# Kinds with glGen*/glDelete* (programs and shaders share glCreateProgram's namespace).
GL_PLURALS = {"Buffer": "Buffers", "Texture": "Textures", "Framebuffer": "Framebuffers",
              "Renderbuffer": "Renderbuffers", "VertexArray": "VertexArrays",
              "Sampler": "Samplers", "Query": "Queries"}  # fmt: skip
GEN = ("Gen", "Delete")
FREE_RUN = 1024  # unused names in a row after which no higher name is probed


class GLCensus:
    """Live GL objects by kind, as the driver sees them (see the module docstring)."""

    def __init__(self, ctx: moderngl.Context):
        loader = ctx.mglo._context.load_opengl_function  # the loader moderngl itself uses

        def load(name: str, result: object, *args: object):
            address = loader(name)
            if not address:
                raise RuntimeError(f"the GL driver has no {name}")
            return ctypes.CFUNCTYPE(result, *args)(address)

        uint, names = ctypes.c_uint, ctypes.POINTER(ctypes.c_uint)
        self._probes = {kind: load(f"glIs{kind}", ctypes.c_ubyte, uint) for kind in GL_KINDS}
        self._generators = {
            kind: tuple(load(f"gl{verb}{plural}", None, ctypes.c_int, names) for verb in GEN)
            for kind, plural in GL_PLURALS.items()
        }
        self._create_program = load("glCreateProgram", uint)
        self._delete_program = load("glDeleteProgram", None, uint)
        self._use_program = load("glUseProgram", None, uint)

    def count(self) -> dict[str, int]:
        # A deleted program lives on while it is current: unbind it first (harmless, moderngl
        # binds the program at every draw).
        self._use_program(0)
        counts: dict[str, int] = {}
        for kind, probe in self._probes.items():
            # Drivers hand out names in increasing order or reuse the lowest free one: probe
            # up to the next name the driver would give, and on past the last live one.
            ceiling = self._next_name(kind)
            found, name, last = 0, 1, 0
            while name <= ceiling or name <= last + FREE_RUN:
                if probe(name):
                    found, last = found + 1, name
                name += 1
            counts[kind] = found
        return counts

    def _next_name(self, kind: str) -> int:
        if kind in ("Program", "Shader"):  # one namespace for both
            name = self._create_program()
            self._delete_program(name)
            return name
        generate, delete = self._generators[kind]
        value = ctypes.c_uint()
        generate(1, ctypes.byref(value))
        delete(1, ctypes.byref(value))
        return value.value


def live_wrappers() -> dict[str, int]:
    """moderngl wrapper objects alive in Python and not released, by class name."""
    counts = {kind.__name__: 0 for kind in WRAPPER_KINDS}
    for obj in gc.get_objects():
        if isinstance(obj, WRAPPER_KINDS) and not isinstance(obj.mglo, moderngl.InvalidObject):
            counts[type(obj).__name__] += 1
    return counts


def rss_kib() -> int:
    """Resident set size of this process (VmRSS), KiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


@dataclass(frozen=True)
class Snapshot:
    """What is alive after a cycle."""

    cycle: int
    gl: dict[str, int]
    wrappers: dict[str, int]
    rss_kib: int
    python_objects: int  # tracked by the garbage collector, the soak's records left out


@dataclass(frozen=True)
class Step:
    """One save of a cycle: which file gets which text, and whether the text is broken."""

    label: str
    path: Path
    text: str
    broken: bool
    error_line: int = 0  # the line a broken shader's error is on (0: not checked)


@dataclass
class CycleRecord:
    index: int  # 1-based
    label: str
    path: str
    error_line: int
    broken: bool
    seconds: float  # the whole cycle, reference pictures included
    reload_seconds: float  # save → routed → rebuilt → frame drawn (GPU finished)
    problems: list[str]
    expected_problem: bool  # broken: a problem in the saved file; good: none at all
    picture_diff: int  # largest channel difference against the reference pictures
    gl_error: str


@dataclass
class SoakReport:
    renderer: str
    cycles: int
    warmup: int
    watcher: bool
    baseline_problems: list[str]
    references: list[np.ndarray]  # the pictures at REFERENCE_TIMES before the first cycle
    records: list[CycleRecord] = field(default_factory=list)
    snapshots: list[Snapshot] = field(default_factory=list)
    after_release: dict[str, int] = field(default_factory=dict)  # left by the soak, by kind

    def snapshot(self, cycle: int) -> Snapshot:
        return next(s for s in self.snapshots if s.cycle == cycle)

    @property
    def failures(self) -> list[CycleRecord]:
        return [
            r
            for r in self.records
            if not r.expected_problem or r.picture_diff > 0 or r.gl_error != "GL_NO_ERROR"
        ]


def plan(project: Project) -> Callable[[int], Step]:
    """The save of cycle `index` (0-based): ten kinds in turn, see the module docstring."""
    root = project.root
    scene = sorted(root.glob(SCENE_GLOB))[0]
    originals = {path: path.read_text() for path in (root / EARTH, root / NOISE, root / PLANET)}
    scene_text = scene.read_text()

    def shader(path: Path, broken: bool, variant: int) -> Step:
        text = originals[path]
        line = 0
        if broken:
            text += "\nfloat soak_broken = ;\n"  # a syntax error on the file's last line
            line = text.count("\n", 0, text.index("float soak_broken")) + 1
        elif variant:
            # Per file: a library is included next to the files that include it.
            text += f"\nconst float SOAK_VARIANT_{path.stem.upper()} = 1.0;\n"
        return Step(f"{path.name} {'broken' if broken else 'good'}", path, text, broken, line)

    def scene_step(kind: str, variant: int) -> Step:
        text = scene_text + ("\n# soak variant\n" if variant else "")
        if kind == "toml":
            text = scene_text + "\n[[objects]\n"
        elif kind == "action":
            text = scene_text + (
                '\n[[events]]\nstart = 1.0\nend = 2.0\ntarget = "mars"\naction = "soak_warp"\n'
            )
        broken = kind != "good"
        label = f"{scene.name} {'good' if not broken else 'broken ' + kind}"
        return Step(label, scene, text, broken)

    def step(index: int) -> Step:
        variant = (index // 10 + 1) % 2  # round 0 saves the changed text, round 1 the original
        kind = index % 10
        if kind < 6:
            path = root / (EARTH, NOISE, PLANET)[kind // 2]
            return shader(path, kind % 2 == 0, variant)
        return scene_step(("toml", "good", "action", "good")[kind - 6], variant)

    return step


def _located_in(problems: list[Problem], path: Path, line: int) -> bool:
    """Whether a problem points at `path` (and at `line`, unless it is 0)."""
    return any(
        p.path and Path(p.path).resolve() == path.resolve() and line in (0, p.line)
        for p in problems
    )


def run_soak(
    cycles: int,
    *,
    warmup: int = 50,
    resolution: int = 64,
    size: tuple[int, int] = (160, 90),
    step_s: float = 0.9,
    watcher: bool = False,
    sample_every: int = 0,
    progress: Callable[[CycleRecord], None] | None = None,
    ctx: moderngl.Context | None = None,
) -> SoakReport:
    """Run `cycles` reload cycles; counts are taken after cycle `warmup`, at the end and every
    `sample_every` cycles (0: never in between). Texture passes render at `resolution` wide.
    Without `ctx` the soak makes (and releases) its own headless context."""
    own_context = ctx is None
    with tempfile.TemporaryDirectory() as temp:
        project = new_project(Path(temp) / "intro")
        ctx = ctx or headless_context()
        passes = sorted(p.stem for p in (project.shaders / "textures").glob("*.glsl"))
        census = GLCensus(ctx)
        # A shared context (the test suite's) may hold other tests' objects: count only ours.
        before = census.count()
        engine = Engine(ctx, project, overrides=[f"{n}.resolution={resolution}" for n in passes])
        engine.load()
        frame = Offscreen(ctx, size, samples=1)
        still = Offscreen(ctx, size, samples=1)
        references = [_draw(engine, still, t, size) for t in REFERENCE_TIMES]
        baseline = [str(p) for p in engine.problems()]
        report = SoakReport(renderer_name(ctx), cycles, warmup, watcher, baseline, references)
        step_of = plan(project)
        samples = {warmup, cycles} | (
            set(range(sample_every, cycles + 1, sample_every)) if sample_every else set()
        )
        with _routing(project, watcher) as saved:
            for index in range(cycles):
                step = step_of(index)
                started = time.perf_counter()
                step.path.write_text(step.text)
                engine.files_changed(saved(step.path))
                playback = (index * step_s) % engine.duration
                _draw(engine, frame, playback, size, read=False)
                while engine.renderer.programs.queued:  # the rest of the save, one a frame
                    _draw(engine, frame, playback, size, read=False)
                ctx.finish()
                reloaded = time.perf_counter() - started
                problems = engine.problems()
                if step.broken:
                    expected = _located_in(problems, step.path, step.error_line)
                else:
                    expected = not problems
                picture = max(
                    int(np.abs(_draw(engine, still, t, size).astype(np.int16) - ref).max())
                    for t, ref in zip(REFERENCE_TIMES, references, strict=True)
                )
                record = CycleRecord(
                    index + 1,
                    step.label,
                    str(step.path),
                    step.error_line,
                    step.broken,
                    time.perf_counter() - started,
                    reloaded,
                    [str(p) for p in problems],
                    expected,
                    picture,
                    ctx.error,
                )
                report.records.append(record)
                if progress is not None:
                    progress(record)
                if index + 1 in samples:
                    report.snapshots.append(_snapshot(index + 1, census, report))
        frame.release()
        still.release()
        engine.release()
        gc.collect()
        report.after_release = {k: n - before.get(k, 0) for k, n in census.count().items()}
        if own_context:
            ctx.release()
    return report


def _draw(
    engine: Engine, target: Offscreen, t: float, size: tuple[int, int], read: bool = True
) -> np.ndarray:
    target.use()
    engine.render(t, size)
    return target.read() if read else np.empty(0)


def _snapshot(cycle: int, census: GLCensus, report: SoakReport) -> Snapshot:
    gc.collect()
    # The soak's own records grow by design: leave them out of the Python object count.
    own = [*report.snapshots, *(x for r in report.records for x in (r, r.problems))]
    python_objects = len(gc.get_objects()) - sum(map(gc.is_tracked, own))
    return Snapshot(cycle, census.count(), live_wrappers(), rss_kib(), python_objects)


@contextmanager
def _routing(project: Project, use_watcher: bool) -> Iterator[Callable[[Path], set[Path]]]:
    """`saved(path)` → the changed paths to hand to the engine: `{path}` directly, or what
    the real watcher reports once it has seen the save."""
    if not use_watcher:
        yield lambda path: {path}
        return
    with ChangeWatcher(project.watched_folders()) as watcher:
        yield lambda path: _wait_for(watcher, path)


def _wait_for(watcher: ChangeWatcher, path: Path, timeout_s: float = 5.0) -> set[Path]:
    """Poll the watcher (every 2 ms, as the frame loop does) until it reports `path`."""
    deadline = time.monotonic() + timeout_s
    target = path.resolve()
    seen: set[Path] = set()
    while target not in {p.resolve() for p in seen}:
        if time.monotonic() > deadline:
            raise RuntimeError(f"the watcher did not report {path} within {timeout_s} s")
        seen |= watcher.poll()
        time.sleep(0.002)
    return seen


def summary(report: SoakReport) -> dict:
    """Figures for the table and for --json."""
    seconds = sorted(r.seconds for r in report.records)
    reloads = sorted(r.reload_seconds for r in report.records)
    first, last = report.snapshot(report.warmup), report.snapshot(report.cycles)
    after = [s for s in report.snapshots if s.cycle >= report.warmup]
    return {
        "renderer": report.renderer,
        "cycles": report.cycles,
        "watcher": report.watcher,
        "warmup_cycle": report.warmup,
        "gl_warmup": first.gl,
        "gl_end": last.gl,
        "wrappers_warmup": first.wrappers,
        "wrappers_end": last.wrappers,
        "rss_kib_warmup": first.rss_kib,
        "rss_kib_end": last.rss_kib,
        "rss_kib_max_after_warmup": max(s.rss_kib for s in after),
        "python_objects_warmup": first.python_objects,
        "python_objects_end": last.python_objects,
        "gl_after_release": report.after_release,
        "cycle_ms_median": 1000 * statistics.median(seconds),
        "cycle_ms_p95": 1000 * seconds[max(0, round(0.95 * len(seconds)) - 1)],
        "cycle_ms_max": 1000 * seconds[-1],
        "reload_ms_median": 1000 * statistics.median(reloads),
        "reload_ms_p95": 1000 * reloads[max(0, round(0.95 * len(reloads)) - 1)],
        "broken_cycles": sum(r.broken for r in report.records),
        "broken_with_problem": sum(r.broken and r.expected_problem for r in report.records),
        "good_cycles": sum(not r.broken for r in report.records),
        "good_without_problems": sum(not r.broken and r.expected_problem for r in report.records),
        "picture_mismatches": sum(r.picture_diff > 0 for r in report.records),
        "gl_errors": sum(r.gl_error != "GL_NO_ERROR" for r in report.records),
        "baseline_problems": report.baseline_problems,
        "failures": [asdict(r) for r in report.failures[:10]],
        "series": [asdict(s) for s in report.snapshots],
    }


def print_table(figures: dict) -> None:
    print(f"renderer: {figures['renderer']}")
    route = "ChangeWatcher" if figures["watcher"] else "engine.files_changed"
    print(f"cycles: {figures['cycles']} (saves via {route}), warm-up: {figures['warmup_cycle']}")
    print("| what | after warm-up | at the end |")
    print("|---|---:|---:|")
    for kind in GL_KINDS:
        print(f"| GL {kind} | {figures['gl_warmup'][kind]} | {figures['gl_end'][kind]} |")
    for kind, count in figures["wrappers_warmup"].items():
        print(f"| moderngl.{kind} wrappers | {count} | {figures['wrappers_end'][kind]} |")
    print(
        f"| RSS | {figures['rss_kib_warmup'] / 1024:.1f} MiB"
        f" | {figures['rss_kib_end'] / 1024:.1f} MiB |"
    )
    print(
        f"| Python objects | {figures['python_objects_warmup']} | {figures['python_objects_end']} |"
    )
    print(f"RSS max after warm-up: {figures['rss_kib_max_after_warmup'] / 1024:.1f} MiB")
    print(f"GL objects left after releasing the engine: {figures['gl_after_release']}")
    print(
        f"time per cycle: median {figures['cycle_ms_median']:.0f} ms,"
        f" p95 {figures['cycle_ms_p95']:.0f} ms, max {figures['cycle_ms_max']:.0f} ms"
    )
    print(
        f"save → frame: median {figures['reload_ms_median']:.0f} ms,"
        f" p95 {figures['reload_ms_p95']:.0f} ms"
    )
    print(
        f"broken cycles showing a problem in the saved file: {figures['broken_with_problem']}"
        f"/{figures['broken_cycles']}"
    )
    print(
        f"good cycles with no problem: {figures['good_without_problems']}/{figures['good_cycles']}"
    )
    print(
        f"reference pictures changed: {figures['picture_mismatches']},"
        f" GL errors: {figures['gl_errors']}"
    )
    if figures["baseline_problems"]:
        print(f"problems before the first cycle: {figures['baseline_problems']}")
    for failure in figures["failures"]:
        print(f"FAILED cycle {failure['index']} ({failure['label']}): {failure}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cycles", type=int, default=1000)
    parser.add_argument("--warmup", type=int, default=50)
    parser.add_argument("--resolution", type=int, default=64, help="texture width of every pass")
    parser.add_argument("--step", type=float, default=0.9, help="playback seconds per cycle")
    parser.add_argument("--sample-every", type=int, default=100)
    parser.add_argument("--watcher", action="store_true", help="route saves via ChangeWatcher")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    if not 0 < args.warmup <= args.cycles:
        parser.error("--warmup must be between 1 and --cycles")
    report = run_soak(
        args.cycles,
        warmup=args.warmup,
        resolution=args.resolution,
        step_s=args.step,
        watcher=args.watcher,
        sample_every=args.sample_every,
    )
    figures = summary(report)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        print_table(figures)
    return 0 if not report.failures and not report.baseline_problems else 1


if __name__ == "__main__":
    sys.exit(main())
