"""`python -m sandbox.release.c_generated`: rewrite the player's generated C files.

They are checked in, so the player's sources read as plain C and its code does not depend on
a project's data (the release compiles it once per source hash); tests/unit/test_c_generated.py
fails while one differs from what its generator writes now."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from sandbox.release import c_constants, c_kinds
from sandbox.release.player_tree import PLAYER_DIR

PLAYER = PLAYER_DIR
FILES: dict[Path, Callable[[], str]] = {
    PLAYER / "timeline/kinds.h": c_kinds.header,
    PLAYER / "timeline/kinds.c": c_kinds.source,
    PLAYER / "render/constants.h": c_constants.header,
}


def main() -> int:
    """Rewrite the generated files that changed; prints their paths."""
    for path, generate in FILES.items():
        text = generate()
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
