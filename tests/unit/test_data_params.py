"""The release's parameter table without ids: the player's core/params.c, compiled here with the
table data_params.py writes for a few parameters, finds each value by its id's hash (the same
hash in Python and C); a missing id stops it with the id's name; in the checked build an id the
table lacks but whose 16-bit hash it has is caught, not answered with another's value."""

from __future__ import annotations

import subprocess
from pathlib import Path
from types import SimpleNamespace

import pytest

from sandbox.core.params import ParamSpec
from sandbox.release import data_params
from sandbox.release.compile import PLAYER_DIR, WARNINGS

PARAMS = [
    ParamSpec("earth.fraction", "float", 0.3),
    ParamSpec("ships.sides", "int", 7),
    ParamSpec("light.color", "color", (1.0, 0.9, 0.8)),
    ParamSpec("flare.glare", "float", 0.25),
]
DRIVER = r"""
#include <stdio.h>
#include "core/params.h"
int main(int argc, char **argv) {
    for (int i = 1; i < argc; i++) {
        const double *v = param_values(argv[i]);
        printf("%s %.17g %.17g %.17g\n", argv[i], v[0], v[1], v[2]);
    }
    return 0;
}
"""


def inputs(specs) -> SimpleNamespace:
    rows = [SimpleNamespace(spec=s, value=s.default) for s in specs]
    return SimpleNamespace(export=SimpleNamespace(params=sorted(rows, key=lambda r: r.spec.id)))


def build(tmp_path: Path, checked: bool) -> Path:
    (tmp_path / "data_params.c").write_text(
        '#include "data/data.h"\n' + data_params.part(inputs(PARAMS)).source
    )
    (tmp_path / "driver.c").write_text(DRIVER)
    out = tmp_path / ("checked" if checked else "size")
    command = [
        "gcc",
        *WARNINGS,
        "-Os",
        f"-I{PLAYER_DIR}",
        *(["-DINTRO_CHECKED"] if checked else []),
    ]
    sources = [tmp_path / "driver.c", tmp_path / "data_params.c", PLAYER_DIR / "core/params.c"]
    subprocess.run([*command, *map(str, sources), "-o", str(out)], check=True)
    return out


@pytest.mark.parametrize("checked", [False, True], ids=["size build", "checked build"])
def test_every_value_is_found_by_its_id(tmp_path, checked):
    player = build(tmp_path, checked)
    ids = [p.id for p in PARAMS]
    result = subprocess.run([str(player), *ids], capture_output=True, text=True, check=True)
    lines = dict(line.split(" ", 1) for line in result.stdout.splitlines())
    assert lines["earth.fraction"] == "0.29999999999999999 0 0"  # float64, exactly
    assert lines["ships.sides"] == "7 0 0"
    assert lines["light.color"] == "1 0.90000000000000002 0.80000000000000004"
    source = data_params.part(inputs(PARAMS)).source
    assert "earth.fraction" in source.split("#ifdef INTRO_CHECKED")[1]  # ids: checked only


def test_a_missing_id_is_named(tmp_path):
    result = subprocess.run([str(build(tmp_path, False)), "earth.fractoin"], capture_output=True,
                            text=True)  # fmt: skip
    assert result.returncode == 3
    assert result.stderr == "intro: parameter earth.fractoin is not in this build\n"


def test_the_checked_build_catches_an_id_that_only_shares_a_hash(tmp_path):
    salt = data_params.salt_for([p.id for p in PARAMS])
    target = data_params.id_hash("flare.glare", salt)
    impostor = next(f"x{n}" for n in range(10**7) if data_params.id_hash(f"x{n}", salt) == target)
    size = subprocess.run([str(build(tmp_path, False)), impostor], capture_output=True, text=True)
    assert size.returncode == 0  # the size build cannot tell: it has no ids...
    checked = subprocess.run([str(build(tmp_path, True)), impostor], capture_output=True,
                             text=True)  # fmt: skip
    assert checked.returncode == 3 and impostor in checked.stderr  # ...the tests' build can


def test_salt_gives_distinct_hashes_and_python_matches_fnv_1a():
    assert data_params.id_hash("", 0) == (0x811C9DC5 >> 16 ^ 0x811C9DC5) & 0xFFFF
    ids = [f"group{i}.name{i}" for i in range(400)]
    salt = data_params.salt_for(ids)
    assert len({data_params.id_hash(i, salt) for i in ids}) == len(ids)
