"""The project's own docs: everything the README points to is in the project."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LINK_RE = re.compile(r"\]\(([^)#\s]+)[^)]*\)")  # markdown links and images: ](target)
PATH_RE = re.compile(r"`(\.\./[^`]+|[\w./-]+\.md)`")  # file names quoted as code


def local_targets(markdown: Path) -> list[str]:
    text = markdown.read_text()
    found = [t for t in LINK_RE.findall(text) if "://" not in t]
    return found + PATH_RE.findall(text)


def test_every_file_the_readme_and_docs_name_is_in_the_project():
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in local_targets(page):
            resolved = (page.parent / target).resolve()
            assert resolved.is_relative_to(ROOT), (
                f"{page.name} points outside the project: {target}"
            )
            assert resolved.exists(), f"{page.name} points to a missing file: {target}"


def test_the_intro_page_describes_the_scenes_that_exist():
    page = (ROOT / "docs" / "intro.md").read_text()
    assert "docs/intro.md" in (ROOT / "README.md").read_text()
    for scene in sorted((ROOT / "scenes").glob("*.toml")):
        spec = tomllib.loads(scene.read_text())["scene"]
        span = f"({spec['start']:g}–{spec['end']:g} s, `{scene.name}`)"
        assert span in page, f"docs/intro.md lacks {scene.name} as {span}"
