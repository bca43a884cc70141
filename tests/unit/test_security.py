"""Files are data: scenes and presets never execute code, and `#include` never reads outside the
project folder, whatever the name looks like. Every refusal is a ShaderSourceError at the line."""

from __future__ import annotations

import builtins
import contextlib
import io
import os
import pickle
import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from sandbox.core.errors import PresetError, SceneError, ShaderSourceError
from sandbox.core.params import ParamSpec, Registry
from sandbox.files.presets import load_preset
from sandbox.files.scenes import load_scene, validate_scenes
from sandbox.gl.source import expand

SECRET = "TOP-SECRET-OUTSIDE-THE-PROJECT"


@contextlib.contextmanager
def recording_opens() -> Iterator[list[Path]]:
    """Every file opened inside the block (pathlib and builtins both end in io.open)."""
    paths: list[Path] = []
    real_open = io.open

    def recording_open(file, *args, **kwargs):
        if isinstance(file, (str, bytes, os.PathLike)):
            paths.append(Path(os.fsdecode(file)).resolve())
        return real_open(file, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(io, "open", recording_open)
        patch.setattr(builtins, "open", recording_open)
        yield paths


@contextlib.contextmanager
def recording_code_execution() -> Iterator[list[str]]:
    """Every call inside the block that would run code or a program, or import a module.

    Only the loading itself runs inside (pytest's own reporting needs compile and imports)."""
    calls: list[str] = []

    def trap(name: str):
        def called(*args, **kwargs):
            calls.append(name)
            raise AssertionError(f"{name} called while loading a data file")

        return called

    real_import = builtins.__import__

    def recording_import(name, *args, **kwargs):
        calls.append(f"import {name}")
        return real_import(name, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        for owner, name in [
            (builtins, "eval"),
            (builtins, "exec"),
            (builtins, "compile"),
            (os, "system"),
            (os, "popen"),
            (os, "execv"),
            (subprocess, "Popen"),
            (pickle, "loads"),
        ]:
            patch.setattr(owner, name, trap(f"{owner.__name__}.{name}"))
        patch.setattr(builtins, "__import__", recording_import)
        yield calls


def raised(kind: type[Exception], call: Callable[..., object], *args: object) -> Exception:
    """The `kind` error that `call(*args)` raises, caught here: an exception leaving a block
    with the recorders on would show pytest's and contextlib's own imports."""
    try:
        call(*args)
    except kind as exc:
        return exc
    raise AssertionError(f"{call.__name__} did not raise {kind.__name__}")


def payloads(canary: Path) -> list[str]:
    """Strings that some loader somewhere would run; the canary file appears if one does."""
    command = f"touch {canary}"
    return [
        f"__import__('os').system('{command}')",
        f"!!python/object/apply:os.system ['{command}']",
        f"${{{command}}}",
        f"$({command})",
        f"`{command}`",
        f"{{{{ ''.__class__.__mro__[1].__subclasses__() }}}} {command}",
        f"eval(compile('open(\"{canary}\", \"w\")', 'x', 'exec'))",
    ]


SCENE = """[scene]
name = {p}
start = 0
end = 10

[[objects]]
type = "planet"
id = "mars"
texture = {p}

[[objects]]
type = {p}
id = {p}

[[events]]
start = {p}
target = {p}
action = {p}
easing = {p}
params = [{p}]
{p} = {p}
"""


def toml_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def test_scene_files_are_data(tmp_path: Path) -> None:
    canary = tmp_path / "canary"
    for i, payload in enumerate(payloads(canary)):
        path = tmp_path / f"{i:02}_scene.toml"
        path.write_text(SCENE.format(p=toml_string(payload)), encoding="utf-8")
        with recording_opens() as opened, recording_code_execution() as calls:
            error = raised(SceneError, load_scene, path)
        assert calls == []  # not even an import: loading runs no code at all
        assert opened == [path.resolve()]
        assert str(error).startswith(str(path))
    assert not canary.exists()


def test_a_path_like_texture_name_is_only_a_name(tmp_path: Path) -> None:
    # The one free-text field a renderer looks up; it is a key into the baked textures, never a
    # path, so loading the scene must not touch the file it names.
    path = tmp_path / "01.toml"
    outside = tmp_path.parent / "outside.txt"
    outside.write_text(SECRET)
    path.write_text(
        SCENE.split("[[objects]]\ntype = {p}")[0]
        .format(p=f'"{outside}"')
        .replace(f'texture = "{outside}"', 'texture = "../../outside.txt"')
    )
    with recording_opens() as opened:
        (planet,) = load_scene(path).objects
    assert planet.props["texture"] == "../../outside.txt"
    assert opened == [path.resolve()]


def test_preset_files_are_data(tmp_path: Path) -> None:
    registry = Registry()
    registry.declare(ParamSpec("earth.fraction", "float", 0.5, 0.0, 1.0))
    canary = tmp_path / "canary"
    for i, payload in enumerate(payloads(canary)):
        path = tmp_path / f"{i:02}_preset.toml"
        value = toml_string(payload)
        path.write_text(f"schema = 1\n[earth]\nfraction = {value}\n[x]\n{value} = {value}\n")
        with recording_opens() as opened, recording_code_execution() as calls:
            error = raised(PresetError, load_preset, path, registry)
        assert calls == []
        assert opened == [path.resolve()]
        assert str(error).startswith(f"{path}:3: earth.fraction: expected a number")
        path.write_text(f"schema = 1\n[x]\n{value} = {value}\n")
        with recording_code_execution() as calls:
            unknown = load_preset(path, registry).unknown
        assert calls == []
        assert unknown == {f"x.{payload}": payload}  # kept, as text
    assert not canary.exists()


# -- #include -------------------------------------------------------------------------------------


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A project folder with a secret file next to it, outside."""
    root = tmp_path / "project"
    (root / "shaders/lib").mkdir(parents=True)
    (root / "shaders/lib/ok.glsl").write_text("float ok;\n")
    (tmp_path / "secret.glsl").write_text(f"// {SECRET}\n")
    return root


def include(project: Path, name: str) -> Path:
    root = project / "shaders/r.frag"
    root.write_text(f'#version 330\nfloat a;\n#include "{name}"\n', encoding="utf-8")
    return root


def assert_refused(project: Path, root: Path, fragment: str) -> None:
    with recording_opens() as opened, pytest.raises(ShaderSourceError, match=fragment) as info:
        expand(root, project)
    error = info.value
    assert (error.path, error.line) == (str(root.resolve()), 3)
    assert str(error).startswith(f"{root.resolve()}:3: ")
    assert SECRET not in str(error)
    outside = [p for p in opened if not p.is_relative_to(project.resolve())]
    assert outside == [], f"read outside the project: {outside}"


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("../../secret.glsl", "resolves outside the project"),
        ("../../../../../../../../etc/passwd", "resolves outside the project"),
        ("lib/../../../secret.glsl", "resolves outside the project"),
        ("/etc/passwd", "absolute #include path"),
        ("//etc/passwd", "malformed"),  # `//` starts a comment, even in quotes
        ("%2e%2e/%2e%2e/secret.glsl", "not found"),  # no URL decoding: just a strange name
        ("..%2f..%2fsecret.glsl", "not found"),
        ("..\\..\\secret.glsl", "not found"),  # a backslash is part of a POSIX file name
        ("....//....//secret.glsl", "malformed"),
        ("~/secret.glsl", "not found"),  # no home expansion
        ("file:///etc/passwd", "malformed"),
        ("lib/ok.glsl/../../../secret.glsl", "cannot be resolved|outside|not found"),
        ("a" * 5000, "cannot be resolved: File name too long"),
        ("/".join(["a" * 250] * 20), "cannot be resolved: File name too long"),
        ("lib/" + "x" * 300 + ".glsl", "cannot be resolved: File name too long"),
    ],
)
def test_include_cannot_leave_the_project(project: Path, name: str, fragment: str) -> None:
    assert_refused(project, include(project, name), fragment)


def test_symlinked_folder_leading_out_is_refused(project: Path, tmp_path: Path) -> None:
    (project / "shaders/out").symlink_to(tmp_path, target_is_directory=True)
    root = include(project, "out/secret.glsl")
    assert_refused(project, root, "resolves outside the project")


def test_symlink_chain_leading_out_is_refused(project: Path, tmp_path: Path) -> None:
    (project / "shaders/lib/hop").symlink_to(project / "shaders/lib/hop2")
    (project / "shaders/lib/hop2").symlink_to(tmp_path / "secret.glsl")
    assert_refused(project, include(project, "lib/hop"), "resolves outside the project")


def test_symlink_loop_is_a_clean_error(project: Path) -> None:
    (project / "shaders/lib/loop").symlink_to(project / "shaders/lib/loop2")
    (project / "shaders/lib/loop2").symlink_to(project / "shaders/lib/loop")
    assert_refused(project, include(project, "lib/loop"), "cannot be resolved")


def test_nul_in_an_include_line_is_a_clean_error(project: Path) -> None:
    root = project / "shaders/r.frag"
    root.write_bytes(b'#version 330\nfloat a;\n#include "lib/ok.glsl\x00../../secret.glsl"\n')
    with recording_opens() as opened, pytest.raises(ShaderSourceError, match="NUL") as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(root.resolve()), 3)
    assert opened == [root.resolve()]


def test_a_fifo_or_a_folder_is_refused_without_hanging(project: Path) -> None:
    os.mkfifo(project / "shaders/lib/pipe.glsl")  # opening it for reading would block forever
    for name, fragment in [("lib/pipe.glsl", "not a regular file"), ("lib", "not a regular file")]:
        with pytest.raises(ShaderSourceError, match=fragment) as info:
            expand(include(project, name), project)
        assert info.value.line == 3


def test_inside_the_project_but_outside_shaders_is_allowed(project: Path) -> None:
    # The rule is the project folder, not shaders/: a shared file may live beside shaders/.
    (project / "common.glsl").write_text("float common;\n")
    src = expand(include(project, "../common.glsl"), project)
    assert "float common;" in src.text


def test_a_root_shader_that_links_out_of_the_project_is_refused_unread(
    project: Path, tmp_path: Path
) -> None:
    """A bake pass or object program whose own file is a symlink out: refused as an #include
    leading out is, before it is read."""
    (tmp_path / "evil.frag").write_text(f"#version 330\n// {SECRET}\nvoid main() {{}}\n")
    link = project / "shaders/textures/evil.glsl"
    link.parent.mkdir()
    link.symlink_to(tmp_path / "evil.frag")
    with recording_opens() as opened, pytest.raises(ShaderSourceError, match="outside") as info:
        expand(link, project)
    assert info.value.path == str(link) and SECRET not in str(info.value)
    assert opened == []
    (project / "shaders/lib/pass.glsl").write_text("#version 330\nfloat ok;\n")
    inside = project / "shaders/textures/inside.glsl"
    inside.symlink_to(project / "shaders/lib/pass.glsl")  # a link within the project is fine
    assert "float ok;" in expand(inside, project).text


def test_a_scene_file_that_links_out_of_the_project_is_refused_unread(tmp_path: Path) -> None:
    scenes = tmp_path / "project" / "scenes"
    scenes.mkdir(parents=True)
    good = '[scene]\nname = "ok"\nstart = 0.0\nend = 1.0\n'
    (scenes / "01_ok.toml").write_text(good)
    (tmp_path / "elsewhere.toml").write_text(good.replace("ok", SECRET).replace("0.0", "1.0", 1))
    (scenes / "02_link.toml").symlink_to(tmp_path / "elsewhere.toml")
    with recording_opens() as opened:
        problems = validate_scenes(scenes)
    assert [(p.path, p.line) for p in problems] == [(str(scenes / "02_link.toml"), 0)]
    assert "outside the project" in problems[0].message and SECRET not in problems[0].message
    assert tmp_path / "elsewhere.toml" not in opened


def test_a_scene_folder_that_links_out_of_the_project_is_refused(tmp_path: Path) -> None:
    (tmp_path / "shared").mkdir()
    (tmp_path / "shared" / "01.toml").write_text('[scene]\nname = "a"\nstart = 0.0\nend = 1.0\n')
    (tmp_path / "project").mkdir()
    (tmp_path / "project" / "scenes").symlink_to(tmp_path / "shared", target_is_directory=True)
    problems = validate_scenes(tmp_path / "project" / "scenes")
    assert len(problems) == 1 and "outside the project" in problems[0].message
