"""Where a project's files live: the bundled default intro or a person's own copy of it."""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from sandbox.core.errors import SandboxError

# The soundtrack's name inside music/ (every project has exactly one).
MUSIC_FILE = "theme.mid"

PROJECT_FOLDERS = ("shaders", "scenes", "presets", "music", "midi")
DEFAULT_PRESET = "default.toml"


@dataclass(frozen=True)
class Project:
    """A project folder: `shaders/`, `scenes/`, `presets/` and `music/` under one root."""

    root: Path

    @property
    def shaders(self) -> Path:
        return self.root / "shaders"

    @property
    def scenes(self) -> Path:
        return self.root / "scenes"

    @property
    def presets(self) -> Path:
        return self.root / "presets"

    @property
    def music(self) -> Path:
        return self.root / "music"

    @property
    def music_file(self) -> Path:
        """The soundtrack: the one MIDI file the intro plays."""
        return self.music / MUSIC_FILE

    @property
    def midi(self) -> Path:
        """The controllers' mappings (`sandbox.files.midi_map`); the folder may not exist yet."""
        return self.root / "midi"

    @property
    def midi_mappings(self) -> Path:
        return self.midi / "mappings.toml"

    @property
    def default_preset(self) -> Path:
        return self.presets / DEFAULT_PRESET

    @property
    def cache(self) -> Path:
        """Per-project cache (rendered audio and the like); never committed."""
        return self.root / ".sandbox"

    @property
    def is_installed_copy(self) -> bool:
        """True for the bundled intro inside an installed package: a reinstall replaces it,
        so work saved there is not safe (`sandbox new DIR` makes a copy of one's own)."""
        return self.root == (Path(__file__).resolve().parents[1] / "default_project")

    def watched_folders(self) -> list[Path]:
        return [self.root / name for name in PROJECT_FOLDERS if (self.root / name).is_dir()]

    def relative(self, path: Path | str) -> str:
        """`path` relative to the project root when inside it, for short messages."""
        try:
            return str(Path(path).resolve().relative_to(self.root))
        except ValueError:
            return str(path)


def outside(path: Path, root: Path) -> Path | None:
    """Where `path` really is (symlinks followed) when that is outside the folder `root`, else
    None. The project's files go into the release: one that is a link out of the project
    would carry any file of the machine into it, so such a file is refused, as an `#include`
    leading out of the project is."""
    real = Path(path).resolve()
    return None if real.is_relative_to(Path(root).resolve()) else real


def outside_message(real: Path) -> str:
    return f"this file is a link to {real}, outside the project: copy the file in instead"


def bundled_project_dir() -> Path:
    """The default intro shipped with the package.

    A wheel carries it at `sandbox/default_project/`; a source checkout or editable install
    has it at the top of the repository, next to the package.
    """
    package = Path(__file__).resolve().parents[1]
    installed = package / "default_project"
    return installed if installed.is_dir() else package.parent


def open_project(folder: str | Path | None = None) -> Project:
    """The project in `folder`, or the bundled default intro when no folder is given."""
    root = Path(folder).expanduser() if folder is not None else bundled_project_dir()
    if not root.is_dir():
        raise SandboxError("project folder not found", root)
    if not (root / "shaders").is_dir():
        raise SandboxError("not a sandbox project: it has no shaders/ folder", root)
    return Project(root.resolve())


def new_project(destination: str | Path) -> Project:
    """Copy the bundled default intro into `destination` (which must not exist or be empty)."""
    dest = Path(destination).expanduser()
    if dest.exists() and (not dest.is_dir() or any(dest.iterdir())):
        raise SandboxError("already exists and is not an empty folder", dest)
    source = bundled_project_dir()
    dest.mkdir(parents=True, exist_ok=True)
    for name in PROJECT_FOLDERS:
        if (source / name).is_dir():
            shutil.copytree(source / name, dest / name, ignore=shutil.ignore_patterns(".*"))
    return Project(dest.resolve())
