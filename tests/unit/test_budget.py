"""Budget pieces without GL: the size table's arithmetic and text, the packer's dropper and
LZMA stream, the per-part bytes read from an object file, gcc's errors explained. The real
build is measured in tests/player/test_release.py."""

import lzma
import subprocess

import pytest

from sandbox.release.c_literal import c_bytes
from sandbox.release.compile import explain_compiler_error
from sandbox.release.pack import DROPPER, lzma_alone, pack, smallest_stream, xz_x86
from sandbox.release.part import DataPart
from sandbox.release.sizes import (
    LIMIT,
    SizeRow,
    SizeTable,
    format_table,
    object_data,
    part_bytes,
)


def table(payload: int, limit: int = LIMIT) -> SizeTable:
    rows = (SizeRow("code + ELF", 50_000, payload - 3_000), SizeRow("params", 4_000, 3_000))
    return SizeTable(rows, 54_000, payload, len(DROPPER), "lzma1 preset 9e, lc=1 lp=0 pb=0", limit)


def test_limit_is_64_kib_and_the_table_adds_up():
    assert LIMIT == 65_536
    sizes = table(30_000)
    assert sizes.total == 30_000 + len(DROPPER) == sum(r.packed for r in sizes.rows) + len(DROPPER)
    assert sizes.headroom == LIMIT - sizes.total and not sizes.over_limit
    text = format_table(sizes)
    assert "of 65,536" in text and f"headroom {sizes.headroom:,}" in text and "params" in text
    over = table(70_000)
    assert over.over_limit and over.fraction > 1.0
    assert "OVER THE LIMIT by" in format_table(over)


def test_table_survives_json():
    sizes = table(30_000, limit=1234)
    assert SizeTable.from_json(sizes.to_json()) == sizes


def test_dropper_is_a_shebang_and_one_line_that_runs_the_payload():
    lines = DROPPER.decode().splitlines()
    assert lines[0] == "#!/bin/sh" and len(lines) == 2
    assert 'sed 1,2d "$0"|xzcat' in lines[1] and '"$@"' in lines[1] and "exit $r" in lines[1]


def test_packed_file_runs_and_passes_arguments_and_status(tmp_path):
    program = tmp_path / "prog"
    program.write_text('#!/bin/sh\necho "args: $*"\nexit 7\n')
    packed = pack(program, tmp_path / "packed")
    assert packed.total == (tmp_path / "packed").stat().st_size
    result = subprocess.run([str(tmp_path / "packed"), "a", "b c"], capture_output=True, text=True)
    assert result.returncode == 7 and result.stdout == "args: a b c\n"


def test_smallest_stream_is_the_best_of_the_grid_and_round_trips():
    data = bytes(range(256)) * 40 + b"float noise(vec3 p) { return p.x; }" * 50
    stream, options = smallest_stream(data)
    assert lzma.decompress(stream) == data  # what xzcat reads: .lzma or .xz
    # liblzma's default bits (lc=3 lp=0 pb=2) are in the grid, in both formats.
    assert len(stream) <= min(len(lzma_alone(data, 3, 2)), len(xz_x86(data, 3, 2)))
    assert "lc=" in options and len(stream) < len(data) / 10


def test_both_formats_unpack_with_xzcat(tmp_path):
    data = bytes(range(256)) * 20
    for stream in (lzma_alone(data, 1, 0), xz_x86(data, 1, 0)):
        (tmp_path / "s").write_bytes(stream)
        assert subprocess.run(["xzcat", str(tmp_path / "s")], capture_output=True).stdout == data


def test_part_bytes_are_what_its_definitions_put_into_an_object(tmp_path):
    blob = bytes(range(200))
    part = DataPart("audio", c_bytes("intro_midi", blob), len(blob))
    raw = part_bytes(part)
    assert blob in raw and len(raw) < len(blob) + 16  # the bytes and their size word
    assert part_bytes(DataPart("empty", "", 0)) == b""


def test_object_data_skips_code(tmp_path):
    source = tmp_path / "f.c"
    source.write_text('int f(int x) { return x * 3; }\nconst char t[] = "marker-text";\n')
    obj = tmp_path / "f.o"
    subprocess.run(["gcc", "-Os", "-c", str(source), "-o", str(obj)], check=True)
    assert object_data(obj).rstrip(b"\0") == b"marker-text"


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
