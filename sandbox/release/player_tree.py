"""Where the C player's sources are: sandbox/player/, in folders that mirror the Python
packages (platform/, data/, core/, procgen/, audio/, timeline/, gl/, render/, app/; the
order is docs/architecture.md's, and tests/unit/test_player_includes.py holds it)."""

from __future__ import annotations

from pathlib import Path

PLAYER_DIR = Path(__file__).resolve().parent.parent / "player"


def player_files(player_dir: Path, pattern: str) -> list[Path]:
    """The player's files matching `pattern` (`*.c`, `*.h`, `*.[ch]`) in all its folders,
    in a fixed order."""
    return sorted(player_dir.rglob(pattern))
