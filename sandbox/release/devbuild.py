"""`python -m sandbox.release.devbuild OUT [--checked] [PROJECT] [--set ID=V]...`: the player's
executable without packing, for the parity tests and for working on the C code."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sandbox.release.build import player_names
from sandbox.release.compile import PLAYER_DIR, compile_player
from sandbox.release.data import generate_parts, write_data
from sandbox.release.inputs import load_inputs


def build_unpacked(
    out: Path,
    project: str | None = None,
    preset: str | None = None,
    sets=(),
    checked=False,
    player_dir: Path = PLAYER_DIR,
) -> Path:
    """Generate the data for `project` and compile the player (the C files of `player_dir`) to
    `out`, making its folder if needed."""
    out.parent.mkdir(parents=True, exist_ok=True)
    inputs = load_inputs(project, preset, sets)
    data_c = write_data(generate_parts(inputs), out.parent)
    names, salt = player_names(inputs, player_dir)
    return compile_player(data_c, out, checked, player_dir, names, salt)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sandbox.release.devbuild")
    parser.add_argument("out")
    parser.add_argument("project", nargs="?")
    parser.add_argument("--preset")
    parser.add_argument("--set", action="append", default=[])
    parser.add_argument("--checked", action="store_true")
    parser.add_argument("--player-dir", type=Path, default=PLAYER_DIR, help="C sources to build")
    args = parser.parse_args(argv)
    path = build_unpacked(
        Path(args.out), args.project, args.preset, args.set, args.checked, args.player_dir
    )
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
