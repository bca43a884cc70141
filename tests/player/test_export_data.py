"""`sandbox export`'s `intro_data.c` is what the release compiles: the player's sources build
with it (the release's names applied to them) into a player that plays the same intro."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.cli import main
from sandbox.core.project import open_project
from sandbox.release.compile import PLAYER_DIR, compile_renamed
from sandbox.release.names import release_names
from tests.player.conftest import run_player

pytestmark = pytest.mark.gl


def without_line_directive(text: str) -> str:
    """The C text after its leading `#line` (which names where the file was written)."""
    first, _, rest = text.partition("\n")
    assert first.startswith("#line 1 ")
    return rest


def test_the_exported_data_builds_the_release_player(checked_player, tmp_path, capsys):
    out = tmp_path / "export"
    assert main(["export", "--out", str(out)]) == 0
    exported = out / "intro_data.c"
    # The release's data as the checked player was compiled with it (devbuild writes it there).
    released = Path(checked_player).parent / "intro_data.c"
    assert without_line_directive(exported.read_text()) == without_line_directive(
        released.read_text()
    )

    names = release_names(open_project().root, PLAYER_DIR)
    player = compile_renamed([exported], tmp_path / "build" / "intro", True, PLAYER_DIR, names)
    for t in (0.0, 7.25, 31.5, 60.0):
        state = run_player(player, "--state", repr(t)).stdout
        assert state.count("\n") > 50
        assert state == run_player(checked_player, "--state", repr(t)).stdout, t
