"""Regenerate the README's images from the bundled project and its default preset.

    python tools/make_docs_images.py [--out docs]

Writes `docs/textures.png` (every baked texture, labelled: `sandbox.render.texture_sheet`) and
`docs/intro_strip.png` (stills of the intro, three per scene, each labelled with its time and
scene name). Stills are rendered at 4x the tile size and scaled down, which smooths the
stars and the ships' edges more than multisampling alone.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from PIL import Image, ImageDraw

from sandbox.core.project import open_project
from sandbox.engine.engine import Engine
from sandbox.gl.context import headless_context
from sandbox.gl.offscreen import Offscreen
from sandbox.render.texture_sheet import contact_sheet

TILE = (320, 180)
SUPERSAMPLE = 4
COLUMNS = 4
SHEET_TILE_WIDTH = 320  # the texture sheet: two tiles per row
# Three moments per scene, in play order: (seconds, scene name).
STILLS = (
    (4.0, "sunrise"), (12.0, "sunrise"), (15.5, "sunrise"),
    (23.0, "departure"), (29.0, "departure"), (35.0, "departure"),
    (41.5, "deep space"), (46.0, "deep space"), (52.0, "deep space"),
    (58.8, "earth: missiles"), (60.0, "earth explodes"), (64.0, "earth: debris"),
)  # fmt: skip
LABEL = (255, 230, 120)
SHADOW = (0, 0, 0)


def render_strip(engine: Engine, offscreen: Offscreen) -> Image.Image:
    """The stills side by side, COLUMNS per row, each TILE big and labelled."""
    big = (TILE[0] * SUPERSAMPLE, TILE[1] * SUPERSAMPLE)
    rows = (len(STILLS) + COLUMNS - 1) // COLUMNS
    strip = Image.new("RGB", (COLUMNS * TILE[0], rows * TILE[1]))
    for i, (t, name) in enumerate(STILLS):
        offscreen.use()
        engine.render(t, big)
        tile = Image.fromarray(offscreen.read()).resize(TILE, Image.Resampling.LANCZOS)
        draw = ImageDraw.Draw(tile)
        text = f"{t:g} s  {name}"
        draw.text((7, 6), text, fill=SHADOW)
        draw.text((6, 5), text, fill=LABEL)
        strip.paste(tile, ((i % COLUMNS) * TILE[0], (i // COLUMNS) * TILE[1]))
    return strip


def texture_sheet(engine: Engine) -> Image.Image:
    """Every baked texture of the engine's project, on one labelled sheet."""
    cache = engine.bakes
    cache.update()
    images = {name: Image.fromarray(cache.read(name), "RGBA") for name in cache.names}
    data_alpha = {name for name, info in cache.passes.items() if info.alpha == "data"}
    return contact_sheet(images, SHEET_TILE_WIDTH, data_alpha)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs"), help="output folder (docs/)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    ctx = headless_context()
    engine = Engine(ctx, open_project())
    engine.load()
    problems = engine.problems()
    if problems:
        raise SystemExit("\n".join(str(p) for p in problems))
    texture_sheet(engine).save(args.out / "textures.png", optimize=True)
    offscreen = Offscreen(ctx, (TILE[0] * SUPERSAMPLE, TILE[1] * SUPERSAMPLE))
    # A 256-colour palette keeps the strip small enough for a README (< 400 KB).
    strip = render_strip(engine, offscreen).quantize(256, dither=Image.Dither.FLOYDSTEINBERG)
    strip.save(args.out / "intro_strip.png", optimize=True)
    for name in ("textures.png", "intro_strip.png"):
        path = args.out / name
        print(f"{path}  {path.stat().st_size // 1024} KiB")


if __name__ == "__main__":
    main()
