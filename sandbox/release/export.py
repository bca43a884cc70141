"""`sandbox export`: what the player reads, without compiling it.

`DIR/intro_data.c` is the release's generated C data (sandbox/release/data.py: the same parts,
with the release's short names applied as sandbox/release/names.py applies them), so the
player's C sources compile with it as they do in `sandbox release`: with the same names applied
to them (sandbox.release.compile.compile_renamed). `DIR/intro_params.json` holds the parameters,
the calendar and the scenes for other tools (sandbox/release/json_export.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from sandbox.core.atomic import write_atomic
from sandbox.release.build import player_names
from sandbox.release.compile import PLAYER_DIR
from sandbox.release.data import DATA_FILE, data_source, generate_parts
from sandbox.release.inputs import ReleaseInputs, load_inputs
from sandbox.release.json_export import export_json
from sandbox.release.names import rewrite_c

JSON_FILE = "intro_params.json"
EXPORT_FILES = (DATA_FILE, JSON_FILE)


def player_data(inputs: ReleaseInputs, path: Path, player_dir: Path = PLAYER_DIR) -> str:
    """The text of `intro_data.c` (to be written at `path`, which its `#line` names) as the
    release compiles it for the player in `player_dir`."""
    names, _salt = player_names(inputs, player_dir)
    return rewrite_c(data_source(generate_parts(inputs)), path, names.interface)


def write_export(inputs: ReleaseInputs, out_dir: Path) -> list[Path]:
    """Write `intro_data.c` and `intro_params.json` of `inputs` into `out_dir` (created when
    missing), each atomically; returns their paths. Both are made before either is written."""
    data_path, json_path = out_dir / DATA_FILE, out_dir / JSON_FILE
    engine = inputs.engine
    source = engine.project.relative(engine.preset_path)
    texts = {
        data_path: player_data(inputs, data_path),
        json_path: export_json(inputs.export, source),
    }
    for path, text in texts.items():
        write_atomic(path, text)
    return list(texts)


def export_project(
    out_dir: Path,
    project: str | Path | None = None,
    preset: str | Path | None = None,
    sets: Sequence[str] = (),
    progress: Callable[[str], None] = print,
) -> list[Path]:
    """Load and check the project with its preset and `--set` overrides, then `write_export`;
    a project with problems raises ProjectRefused before anything is written."""
    progress("loading and checking the project…")
    inputs = load_inputs(project, preset, sets)
    progress("writing the data (parameters, calendar, music, shaders)…")
    return write_export(inputs, out_dir)
