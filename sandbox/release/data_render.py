"""The render part of the release's C data (declared in the player's data_render.h)."""

from __future__ import annotations

from sandbox.release.data import DataPart


def part(inputs) -> DataPart:
    """Scaffolding: to be filled by the render work."""
    return DataPart("render", "", 0)
