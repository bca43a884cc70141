"""For the keys tests: a project copy without the bundled intro's animation of a parameter,
removed through the edit layer (so the tests key it from a clean slate)."""

from __future__ import annotations

from pathlib import Path

from sandbox.audio.midi import load_midi
from sandbox.files.key_edit import remove_keys
from sandbox.files.scenes import scene_files


def without_keys(root: Path, *param_ids: str) -> None:
    """Remove every key of `param_ids` from the scene files of the project at `root`."""
    midi = root / "music" / "theme.mid"
    tempo = load_midi(midi).tempo_map if midi.exists() else None
    for path in scene_files(root / "scenes"):
        text = path.read_text(encoding="utf-8")
        for param_id in param_ids:
            text = remove_keys(text, path, param_id, None, tempo).text
        path.write_text(text, encoding="utf-8")
