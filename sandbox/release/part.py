"""One part of the release's generated C data (`sandbox/release/data_*.py` each make one)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DataPart:
    """One part of the generated data: its C source and how many bytes of data it holds;
    `items` names pieces of its literals by their bytes (a shader's text), for the size
    profile (sandbox/release/profile.py)."""

    name: str
    source: str
    data_bytes: int
    items: tuple[tuple[str, bytes], ...] = ()
