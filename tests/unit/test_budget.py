"""Budget pieces without GL: the size table's arithmetic and text, the link map and the size
profile of a small program linked here, gcc's errors explained. The real build is measured in
tests/player/test_release.py."""

import subprocess
from pathlib import Path

import pytest

from sandbox.release import cm, elf
from sandbox.release.compile import STRIP_SECTIONS, explain_compiler_error, strip_elf
from sandbox.release.linkmap import read_map
from sandbox.release.part import DataPart
from sandbox.release.profile import CODE, ELF, Item, definitions, profile
from sandbox.release.sizes import LIMIT, SizeRow, SizeTable, format_detail, format_table

STUB = 3_000


def table(payload: int, limit: int = LIMIT) -> SizeTable:
    rows = (SizeRow("code + ELF", 50_000, payload - 3_000), SizeRow("params", 4_000, 3_000))
    items = (Item("code", "play()", "app/play.c", 900, 4000.0), Item("params", "x", "", 10, 8.0))
    return SizeTable(rows, 54_000, payload, STUB, "context mixing", limit, items)


def test_limit_is_64_kib_and_the_table_adds_up():
    assert LIMIT == 65_536
    sizes = table(30_000)
    assert sizes.total == 30_000 + STUB == sum(r.packed for r in sizes.rows) + STUB
    assert sizes.headroom == LIMIT - sizes.total and not sizes.over_limit
    text = format_table(sizes)
    assert "of 65,536" in text and f"headroom {sizes.headroom:,}" in text and "params" in text
    assert "stub" in text
    over = table(70_000)
    assert over.over_limit and over.fraction > 1.0
    assert "OVER THE LIMIT by" in format_table(over)


def test_table_survives_json():
    sizes = table(30_000, limit=1234)
    assert SizeTable.from_json(sizes.to_json()) == sizes


def test_detail_lists_the_top_items_with_their_share_and_the_rest():
    text = format_detail(table(30_000), top=1)
    lines = text.splitlines()
    assert "play() (app/play.c)" in lines[2] and "500" in lines[2] and "1.7%" in lines[2]
    assert "1 more items" in lines[3]
    assert lines[-1].startswith("by part: code 500, params 1")


PLAYER = r"""
#include <stdio.h>
extern const char greeting[];
__attribute__((noinline)) static int twice(int x) { return 2 * x; }
int main(int argc, char **argv) { (void)argv; printf("%s %d\n", greeting, twice(argc)); return 0; }
"""


@pytest.fixture
def linked(tmp_path) -> tuple[Path, Path]:
    """A small program linked as the release links (sections per function and datum, a map)
    from a 'player' object and a 'data' object, and stripped."""
    player = tmp_path / "player"
    player.mkdir()
    (player / "prog.c").write_text(PLAYER)
    (tmp_path / "data_text.c").write_text('const char greeting[] = "a greeting that is data";\n')
    flags = ["gcc", "-Os", "-ffunction-sections", "-fdata-sections"]
    code = tmp_path / "player-code-test"
    subprocess.run([*flags, "-c", str(player / "prog.c"), "-o", str(code)], check=True)
    subprocess.run(
        [*flags, "-c", str(tmp_path / "data_text.c"), "-o", str(tmp_path / "data_text.o")],
        check=True,
    )
    out = tmp_path / "prog"
    link = [
        *flags,
        "-Wl,--gc-sections",
        f"-Wl,-Map={out}.map",
        str(code),
        str(tmp_path / "data_text.o"),
    ]
    subprocess.run([*link, "-o", str(out)], check=True)
    strip_elf(out, tmp_path / "prog.s")  # as the release strips: section headers gone too
    return out, tmp_path / "prog.s"


def test_link_map_names_each_function_and_datum(linked):
    sections = read_map(Path(f"{linked[0]}.map"))
    names = {s.name for s in sections}
    assert {".text.twice", ".text.startup.main", ".rodata.greeting"} <= names
    twice = next(s for s in sections if s.name == ".text.twice")
    assert twice.size > 0 and "player-code-test" in twice.file


def test_profile_gives_every_byte_an_owner_and_splits_the_coded_bits(linked, tmp_path):
    full, stripped = linked
    blob = stripped.read_bytes()
    coded = cm.encode(blob, cm.code_range(blob), tmp_path)
    layout = elf.sections(full.read_bytes())
    found = profile(blob, layout, read_map(Path(f"{full}.map")), [DataPart("text", "", 0)],
                    coded, tmp_path / "player")  # fmt: skip
    by_name = {(i.group, i.name): i for i in found.items}
    assert by_name[(CODE, "twice()")].where == "prog.c"
    assert by_name[(CODE, "main()")].raw > 0
    assert by_name[("text", "greeting")].raw == len("a greeting that is data") + 1
    assert any(group == ELF and "dynamic linking" in name for group, name in by_name)
    assert sum(i.raw for i in found.items) == len(blob)
    assert sum(i.bits for i in found.items) == pytest.approx(coded.bits(0, len(blob)), rel=1e-6)
    assert [i.bits for i in found.items] == sorted((i.bits for i in found.items), reverse=True)


def test_definitions_skip_prototypes_and_join_static_twins(tmp_path):
    (tmp_path / "a.c").write_text("int play(int w); /* elsewhere */\nstatic int oom(void) {}\n")
    (tmp_path / "b.c").write_text(
        "int play(int w) {\n}\nstatic int oom(void) {}\n"
        "__attribute__((noinline)) static void add_copy(int x) {}\nstatic const int K[] = {1};\n"
    )
    found = definitions(tmp_path)
    assert found["play"] == "b.c" and found["oom"] == "a.c|b.c"
    assert found["add_copy"] == "b.c" and found["K"] == "b.c"


@pytest.mark.parametrize(
    "stderr, package",
    [
        ("a.c:3:10: fatal error: alsa/asoundlib.h: No such file or directory", "libasound2-dev"),
        ("a.c:1:10: fatal error: EGL/egl.h: No such file or directory", "libegl-dev"),
        ("a.c:1:10: fatal error: X11/Xlib.h: No such file or directory", "libx11-dev"),
        ("a.c:1:10: fatal error: GL/glcorearb.h: No such file or directory", "libgl-dev"),
        ("a.c:1:10: fatal error: stdio.h: No such file or directory", "libc6-dev"),
        ("/usr/bin/ld: cannot find -lasound: No such file or directory", "libasound2-dev"),
        ("/usr/bin/ld: cannot find -lX11", "libx11-dev"),
    ],
)
def test_missing_header_or_library_names_the_debian_package(stderr, package):
    message = explain_compiler_error(stderr)
    assert f"install the Debian package {package}" in message.splitlines()[0]
    assert stderr in message


def test_other_compiler_errors_are_passed_on():
    message = explain_compiler_error("a.c:5:1: error: expected ';'")
    assert message.startswith("the player did not compile") and "expected ';'" in message


def test_stripping_drops_the_section_headers_and_keeps_every_segment(linked):
    full, stripped = linked
    blob = stripped.read_bytes()
    assert elf.sections(blob) == [] and len(blob) == elf.segments_end(blob)
    result = subprocess.run([str(stripped)], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout == "a greeting that is data 2\n"
    for section in elf.sections(full.read_bytes()):  # every loaded byte where it was
        kept = section.name not in STRIP_SECTIONS and section.kind != elf.SHT_NOBITS
        if section.flags & elf.SHF_ALLOC and kept:
            start, end = section.offset, section.offset + section.size
            assert blob[start:end] == full.read_bytes()[start:end], section.name


def test_the_panels_profile_rows_name_each_item_with_its_share():
    from sandbox.live.ui.budget_meter import profile_rows

    rows = profile_rows(table(30_000), top=1)
    assert rows == [("500", "code: play() (app/play.c), 1.7%, 900 B in ELF")]
