"""Careless and hostile projects meet `sandbox check` (and so `sandbox release`, which refuses
what check lists, before compiling): each problem is a `path:line: message` line, never a
traceback or a compiler error from a deleted temporary file.

Scene names with control characters, a planet's texture that is not baked, bake passes, scenes
and music that are symlinks out of the project, a song whose end-of-track delta makes it last
days, and a tall bake pass whose preset width would make it taller than the texture limit.
"""

from __future__ import annotations

from pathlib import Path

import mido
import pytest

from sandbox.cli import main
from sandbox.core.project import new_project, open_project
from sandbox.engine.engine import Engine
from sandbox.gl.context import headless_context
from sandbox.gl.textures import BakeTarget

pytestmark = pytest.mark.gl

PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")
FAST = [f"--set={name}.resolution=64" for name in PASSES]


def line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().split("\n"), 1) if needle in line)


def replace_line(path: Path, start: str, new: str) -> int:
    """Replace the first line starting with `start`; its line number."""
    lines = path.read_text().split("\n")
    index = next(i for i, line in enumerate(lines) if line.startswith(start))
    lines[index] = new
    path.write_text("\n".join(lines))
    return index + 1


def check(root: Path, capsys, *extra: str, sets: list[str] = FAST) -> tuple[int, str]:
    status = main(["check", str(root), *sets, *extra])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return status, captured.err


def long_song(path: Path) -> Path:
    """One note, then an end-of-track delta of 0x0FFFFFFF ticks (the largest a MIDI delta
    holds): 279,621 s at 120 BPM and 480 ticks per beat."""
    midi = mido.MidiFile(ticks_per_beat=480)
    track = mido.MidiTrack()
    midi.tracks.append(track)
    track += [
        mido.Message("note_on", note=60, velocity=100, time=0),
        mido.Message("note_off", note=60, velocity=0, time=480),
        mido.MetaMessage("end_of_track", time=0x0FFFFFFF),
    ]
    midi.save(path)
    return path


def test_scene_names_with_control_characters_are_refused_at_their_line(tmp_path, capsys):
    root = new_project(tmp_path / "intro").root
    first, second = sorted((root / "scenes").glob("*.toml"))[:2]
    line_cr = replace_line(first, "name = ", r'name = "a\rb"')
    line_nul = replace_line(second, "name = ", r'name = "a\u0000b"')
    status, err = check(root, capsys)
    assert status == 1
    assert f"{first}:{line_cr}: name: control character U+000D" in err
    assert f"{second}:{line_nul}: name: control character U+0000" in err
    assert main(["release", str(root), *FAST, "--out", str(tmp_path / "dist")]) == 1
    err = capsys.readouterr().err
    assert f"{first}:{line_cr}:" in err and "nothing was compiled" in err
    assert not (tmp_path / "dist" / "intro").exists()


def test_a_texture_that_is_not_baked_is_refused_and_a_new_pass_answers_it(tmp_path, capsys):
    root = new_project(tmp_path / "intro").root
    scene = root / "scenes" / "01_sunrise.toml"
    line = replace_line(scene, 'texture = "mars"', 'texture = "mars??!"')
    status, err = check(root, capsys)
    assert status == 1
    assert f"{scene}:{line}: texture: no baked texture 'mars??!' for planet 'mars'" in err
    # In the window: the problem goes when a pass of that name appears (and comes back).
    engine = Engine(headless_context(), open_project(root), overrides=[s[6:] for s in FAST])
    engine.load()
    assert [p.line for p in engine.problems()] == [line]
    replace_line(scene, 'texture = "mars??!"', 'texture = "dust"')
    engine.files_changed({scene})
    assert "'dust'" in engine.problems()[0].message
    dust = root / "shaders" / "textures" / "dust.glsl"
    dust.write_text(
        (root / "shaders" / "textures" / "mars.glsl").read_text().replace("mars.", "dust.")
    )
    engine.files_changed({dust})
    assert engine.problems() == []
    dust.unlink()
    engine.files_changed({dust})
    assert "'dust'" in engine.problems()[0].message
    engine.release()


def test_files_that_link_out_of_the_project_are_refused_unembedded(tmp_path, capsys):
    root = new_project(tmp_path / "intro").root
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    links = [
        root / "shaders" / "textures" / "stars.glsl",
        root / "shaders" / "objects" / "ship.frag",
        root / "scenes" / "02_departure.toml",
        root / "music" / "theme.mid",
    ]
    for link in links:
        target = outside / link.name
        link.rename(target)
        link.symlink_to(target)
    unlinked = [s for s in FAST if "stars" not in s]  # the stars pass is refused: no parameters
    status, err = check(root, capsys, sets=unlinked)
    assert status == 1
    for link in links:
        assert f"{link}: this file is a link to {outside / link.name}, outside the project" in err
    assert main(["release", str(root), *unlinked, "--out", str(tmp_path / "dist")]) == 1
    assert "nothing was compiled" in capsys.readouterr().err


def test_a_song_that_lasts_days_is_refused_with_its_length(tmp_path, capsys):
    root = new_project(tmp_path / "intro").root
    midi = long_song(root / "music" / "theme.mid")
    status, err = check(root, capsys)
    assert status == 1
    assert f"{midi}: the song lasts 279,621 s (track 0 ends at tick 268,435,935)" in err
    assert "limit of 600 s" in err
    out = tmp_path / "theme.wav"
    assert main(["audio", "--midi", str(midi), "--out", str(out)]) == 2  # no MemoryError
    assert "the song lasts 279,621 s" in capsys.readouterr().err and not out.exists()
    assert main(["release", str(root), *FAST, "--out", str(tmp_path / "dist")]) == 1
    assert f"{midi}: the song lasts" in capsys.readouterr().err


def test_a_tall_pass_cannot_be_made_wider_than_the_texture_limit_allows(tmp_path, capsys):
    root = new_project(tmp_path / "intro").root
    sun = root / "shaders" / "textures" / "sun.glsl"
    replace_line(sun, "// @texture", "// @texture 64x4096")
    preset = root / "presets" / "default.toml"
    status, err = check(root, capsys, "--set=sun.resolution=64")
    assert status == 1  # the preset's own width, 512, would make it 512x32768
    line = line_of(preset, "resolution = 512")
    assert f"{preset}:{line}: sun.resolution: 512 is outside 64..64" in err
    replace_line(preset, "resolution = 512", "")
    status, err = check(root, capsys)
    assert status == 0, err
    engine = Engine(headless_context(), open_project(root))
    engine.load()
    assert engine.bakes.size_of("sun") == (64, 4096)
    engine.release()


def test_a_texture_the_driver_cannot_make_is_a_problem_of_its_pass(tmp_path, capsys, monkeypatch):
    import moderngl

    real = BakeTarget.ensure

    def refuse_sun(self, size, fmt="rgba8"):
        if size[0] == 64 and size[1] == 64:  # the sun pass at FAST: 64x64
            raise moderngl.Error("GL_OUT_OF_MEMORY (as a driver says it)")
        return real(self, size, fmt)

    root = new_project(tmp_path / "intro").root
    monkeypatch.setattr(BakeTarget, "ensure", refuse_sun)
    status, err = check(root, capsys)
    assert status == 1
    sun = root / "shaders" / "textures" / "sun.glsl"
    assert f"{sun}: cannot make its 64x64 texture: GL_OUT_OF_MEMORY" in err
