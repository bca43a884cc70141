"""Write every baked texture as a PNG, plus one labelled contact sheet of them all."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from sandbox.core.errors import SandboxError
from sandbox.render.bake import BakeCache

SHEET_NAME = "contact_sheet.png"
TILE_WIDTH = 512
LABEL_HEIGHT = 22
GAP = 8
COLUMNS = 2
BACKGROUND = (24, 24, 28)
# Alpha-only textures (clouds, sun) are shown over a checkerboard so that their shape reads.
CHECKER = ((70, 70, 80), (100, 100, 112))


def write_textures(cache: BakeCache, out_dir: Path, tile_width: int = TILE_WIDTH) -> list[Path]:
    """Bake what is dirty, write `<name>.png` for every texture and `contact_sheet.png`.

    Returns the written paths, the contact sheet last. PNGs keep their alpha channel.
    """
    cache.update()
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SandboxError(f"cannot create the output folder: {exc.strerror}", out_dir) from None
    written: list[Path] = []
    images: dict[str, Image.Image] = {}
    data_alpha = {name for name, info in cache.passes.items() if info.alpha == "data"}
    for name in cache.names:
        image = Image.fromarray(cache.read(name), "RGBA")
        path = out_dir / f"{name}.png"
        image.save(path)
        written.append(path)
        images[name] = image
    sheet = contact_sheet(images, tile_width, data_alpha)
    sheet_path = out_dir / SHEET_NAME
    sheet.save(sheet_path, optimize=True)
    written.append(sheet_path)
    return written


def contact_sheet(
    images: dict[str, Image.Image],
    tile_width: int = TILE_WIDTH,
    data_alpha: set[str] | frozenset[str] = frozenset(),
) -> Image.Image:
    """The images side by side, `COLUMNS` per row, each scaled to `tile_width` and labelled.

    Images named in `data_alpha` keep data in alpha (a mask): they are shown as RGB alone.
    """
    tiles = [(name, _tile(image, tile_width, name in data_alpha)) for name, image in images.items()]
    rows = [tiles[i : i + COLUMNS] for i in range(0, len(tiles), COLUMNS)]
    heights = [max(t.height for _, t in row) + LABEL_HEIGHT for row in rows]
    width = COLUMNS * tile_width + (COLUMNS + 1) * GAP
    sheet = Image.new("RGB", (width, sum(heights) + (len(rows) + 1) * GAP), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    y = GAP
    for row, row_height in zip(rows, heights, strict=True):
        for column, (name, tile) in enumerate(row):
            x = GAP + column * (tile_width + GAP)
            source = images[name]
            draw.text(
                (x + 2, y + 4), f"{name}  {source.width}x{source.height}", fill=(230, 230, 230)
            )
            sheet.paste(tile, (x, y + LABEL_HEIGHT))
        y += row_height + GAP
    return sheet


def _tile(image: Image.Image, width: int, opaque: bool) -> Image.Image:
    height = max(1, round(image.height * width / image.width))
    if image.width == image.height:
        height = width // 2  # square textures (the sun) share the rows of 2:1 sphere maps
        width = height
    if opaque or np.asarray(image)[..., 3].min() == 255:
        # Drop alpha first: resampling RGBA weights colour by alpha, blackening a masked RGB.
        return image.convert("RGB").resize((width, height), Image.LANCZOS)
    scaled = image.resize((width, height), Image.LANCZOS)
    return Image.alpha_composite(_checkerboard(scaled.size), scaled).convert("RGB")


def _checkerboard(size: tuple[int, int], cell: int = 16) -> Image.Image:
    ys, xs = np.mgrid[0 : size[1], 0 : size[0]]
    odd = ((xs // cell + ys // cell) % 2).astype(bool)
    rgb = np.where(odd[..., None], CHECKER[1], CHECKER[0]).astype(np.uint8)
    return Image.fromarray(np.dstack([rgb, np.full(size[::-1], 255, np.uint8)]), "RGBA")
