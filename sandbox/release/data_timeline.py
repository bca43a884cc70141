"""The timeline part of the release's C data (declared in the player's data_timeline.h)."""

from __future__ import annotations

from sandbox.release.data import DataPart


def part(inputs) -> DataPart:
    """Scaffolding: to be filled by the timeline work."""
    return DataPart("timeline", "", 0)
