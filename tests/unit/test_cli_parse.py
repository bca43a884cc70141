"""Command-line parsing: the default command, sizes and seeds, help text."""

import pytest

from sandbox import cli, commands
from sandbox.commands import parse_seeds
from sandbox.errors import SandboxError


@pytest.fixture
def dispatched(monkeypatch):
    seen = []
    monkeypatch.setattr(commands, "run", lambda args: seen.append(args) or 0)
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
    for shortcut in ("space", "F1", "F5", "Ctrl+S", "Ctrl+Z/Y", "Esc", "Home/End"):
        assert shortcut in out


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
