"""Project folders: the bundled intro, copies of it, and telling an installed copy apart."""

from pathlib import Path

import pytest

import sandbox
from sandbox.core.errors import SandboxError
from sandbox.core.project import Project, bundled_project_dir, new_project, open_project


def test_the_installed_copy_of_the_bundled_intro_is_recognised(tmp_path):
    installed = Path(sandbox.__file__).resolve().parent / "default_project"
    assert Project(installed).is_installed_copy
    assert not new_project(tmp_path / "mine").is_installed_copy


def test_open_project_defaults_to_the_bundled_intro():
    assert open_project().root == bundled_project_dir().resolve()


def test_open_project_refuses_a_folder_without_shaders(tmp_path):
    with pytest.raises(SandboxError, match="no shaders/ folder"):
        open_project(tmp_path)
