"""Command-line parsing: the default command, sizes and seeds, help text."""

import subprocess
import sys

import pytest

from sandbox import cli
from sandbox.cli.commands import parse_seeds
from sandbox.core.errors import SandboxError
from sandbox.live import shortcuts


@pytest.fixture
def dispatched(monkeypatch):
    seen = []
    monkeypatch.setattr(cli, "run", lambda args: seen.append(args) or 0)
    return seen


def test_plain_sandbox_and_a_project_folder_open_the_live_window(dispatched, tmp_path):
    assert cli.main([]) == 0
    assert cli.main([str(tmp_path), "--size", "640x360"]) == 0
    assert [a.command for a in dispatched] == ["live", "live"]
    assert dispatched[1].project == str(tmp_path) and dispatched[1].size == (640, 360)


def test_bad_size_is_a_usage_error(dispatched, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["still", "--size", "big"])
    assert info.value.code == 2
    assert "expected WxH" in capsys.readouterr().err


def test_help_lists_the_window_shortcuts(capsys):
    with pytest.raises(SystemExit):
        cli.main(["live", "--help"])
    out = capsys.readouterr().out
    for shortcut in shortcuts.SHORTCUTS:
        assert f"{shortcut.label:<12} {shortcut.does}" in out, shortcut.label


@pytest.mark.parametrize(
    ("text", "seeds"),
    [("1-4", [1, 2, 3, 4]), ("3,7,42", [3, 7, 42]), ("1-2,9", [1, 2, 9])],
)
def test_parse_seeds(text, seeds):
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["x", "5-1", "1-1000"])
def test_parse_seeds_errors(text):
    with pytest.raises(SandboxError):
        parse_seeds(text)


def sandbox_help(cwd, *words: str) -> str:
    """`python -m sandbox WORDS... --help` run in `cwd`: the usage line says which command ran."""
    result = subprocess.run(
        [sys.executable, "-m", "sandbox", *words, "--help"],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.splitlines()[0]


@pytest.mark.parametrize("name", ["play", "check", "release"])
def test_a_folder_named_like_a_command_does_not_hijack_it(tmp_path, name):
    (tmp_path / name).mkdir()
    assert sandbox_help(tmp_path, name).startswith(f"usage: sandbox {name} ")
    # Spelled as a path, the folder is a project again (the live window on it).
    assert sandbox_help(tmp_path, f"./{name}").startswith("usage: sandbox live ")


def test_every_command_has_a_handler_and_every_handler_a_command():
    parser = cli.build_parser()
    choices = next(a for a in parser._actions if a.dest == "command").choices
    assert set(choices) == set(cli.HANDLERS)
