"""What the shader objects and the post chain cost: frame time with each on and off, side by
side, and the packed bytes each adds to the release.

Frames of the bundled intro where they show: the asteroid belt around Mars (scene 2), the
nebula in deep space (scene 3), the sunrise with the bloom on the sun. Each configuration turns
effects off through the scene files' own objects (a project copy per configuration: `opacity =
0` on the object, which the renderer skips), is drawn by its own engine, waits for the GPU
(`ctx.finish()`), and the configurations take turns frame by frame (medians), so a busy machine
slows all alike. `--release` also builds the intro without each effect (its scene entry
removed) and reports the packed size against the full one: the bytes each adds.

    python bench/bench_shader_objects.py [--frames 5] [--size 1280x720] [--release] [--json]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from benchlib import interleaved, parse_size

from sandbox.core.project import PROJECT_FOLDERS, bundled_project_dir, open_project
from sandbox.engine.engine import Engine
from sandbox.gl.context import headless_context, renderer_name
from sandbox.gl.offscreen import Offscreen

MOMENTS = ((24.0, "the belt around Mars"), (47.0, "the nebula"), (14.0, "bloom on the sun"))
# Configuration → the object ids it turns off (every scene file's).
CONFIGS = {
    "all on": (),
    "belt off": ("belt",),
    "nebula off": ("nebula",),
    "post chain off": ("bloom", "grade"),
    "all off": ("belt", "nebula", "bloom", "grade"),
}


def project_without(ids: tuple[str, ...], folder: Path, remove: bool = False) -> Path:
    """A copy of the bundled intro with the objects `ids` faded out (or their tables removed)."""
    root = folder / ("_".join(ids) or "all")
    for name in PROJECT_FOLDERS:
        source = bundled_project_dir() / name
        if source.is_dir():
            shutil.copytree(source, root / name)
    for scene in (root / "scenes").glob("*.toml"):
        text = scene.read_text()
        for object_id in ids:
            table = re.compile(rf'\[\[objects\]\]\nid = "{object_id}"\n(?:(?!\[\[).*\n?)*')
            if remove:
                text = table.sub("", text)
            else:
                text = table.sub(lambda m: m.group(0).rstrip("\n") + "\nopacity = 0.0\n\n", text)
        scene.write_text(text)
    return root


def bench(frames: int, size: tuple[int, int]) -> tuple[list[dict], str]:
    ctx = headless_context()
    target = Offscreen(ctx, size)
    engines: dict[str, Engine] = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, ids in CONFIGS.items():
            engine = Engine(ctx, open_project(project_without(ids, Path(folder))))
            engine.load()
            engines[name] = engine
        rows = []
        for t, label in MOMENTS:

            def frame(engine: Engine, t: float = t) -> Callable[[], None]:
                def draw() -> None:
                    target.use()
                    engine.render(t, size)
                    ctx.finish()

                return draw

            configs = {name: frame(engine) for name, engine in engines.items()}
            rows.append({"time": t, "shows": label, **interleaved(configs, frames)})
    gpu = renderer_name(ctx)
    for engine in engines.values():
        engine.release()
    target.release()
    ctx.release()
    return rows, gpu


def release_bytes() -> dict[str, int]:
    """The packed intro's size with every effect, and without each (its entries removed)."""
    from sandbox.release.build import build_release

    sizes = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, ids in CONFIGS.items():
            project = project_without(ids, Path(folder), remove=True)
            out = Path(folder) / f"out_{name}"
            sizes[name] = build_release(out, project, progress=lambda _: None).total
    return sizes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--release", action="store_true", help="also the bytes each adds")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    size = parse_size(args.size)
    rows, gpu = bench(args.frames, size)
    sizes = release_bytes() if args.release else None
    if args.json:
        print(json.dumps({"gpu": gpu, "rows": rows, "release": sizes}, indent=2))
        return
    print(f"GPU: {gpu}, {size[0]}x{size[1]}, median of {args.frames} frames (ms, GPU waited for)")
    print()
    names = list(CONFIGS)
    print("| t (s) | shows | " + " | ".join(names) + " |")
    print("|---:|---|" + "---:|" * len(names))
    for row in rows:
        print(f"| {row['time']:g} | {row['shows']} | " + " | ".join(f"{row[n]:.1f}" for n in names)
              + " |")  # fmt: skip
    if sizes:
        print()
        print("| release | packed bytes | the effect adds |")
        print("|---|---:|---:|")
        full = sizes["all on"]
        for name, total in sizes.items():
            added = "" if name == "all on" else f"{full - total:+,}"
            print(f"| {name.replace(' off', ' removed')} | {total:,} | {added} |")


if __name__ == "__main__":
    main()
