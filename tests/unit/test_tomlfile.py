"""Key → line mapping of TOML data files."""

import pytest

from sandbox.core.errors import SceneError
from sandbox.core.tomlfile import KeyLines, parse_toml

TEXT = """schema = 1
[earth]
fraction = 0.4
"a.b" = 3
[[events]]
start = 1
params = [
  1, 2,
  3]
end = 2
[[events]]
start = 2
note = '''
multi = line
'''
after = 1
"""


def test_lines_of_keys_tables_and_arrays_of_tables():
    lines = KeyLines(TEXT)
    assert lines.line("earth", "fraction") == 3
    assert lines.line("earth", "a.b") == 4
    assert lines.line("events", 0, "params") == 7
    assert lines.line("events", 0, "end") == 10
    assert lines.line("events", 1, "start") == 12
    assert lines.line("events", 1, "after") == 16
    assert lines.line("events", 1, "missing") == 11
    assert lines.line("nothing") == 0


def test_syntax_errors_carry_the_line():
    with pytest.raises(SceneError) as info:
        parse_toml("a = 1\nb = = 2\n", "s.toml", SceneError)
    assert info.value.line == 2 and info.value.path == "s.toml"
