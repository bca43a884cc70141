"""The release's C literals read back exactly: generated strings (trigraphs, quotes, backslashes,
CR, every control byte, any Unicode) are written with `c_string` into a C file, compiled with the
release's own warnings (`-std=c11 -Wall -Wextra -Werror`) and printed back byte for byte by the
program; numbers likewise with `c_double` and `c_floats`. NUL and non-finite numbers are refused.
"""

from __future__ import annotations

import math
import struct
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sandbox.release.c_literal import CLiteralError, c_bytes, c_double, c_floats, c_string
from sandbox.release.compile import WARNINGS, find_gcc

# Fragments that mean something to a C compiler inside a string literal, mixed into the text.
NASTY = ["??!", "??(", "??/", "??=", "???", "?", "\\", '"', "\r", "\n", "\r\n", "\t", "\x1b"]
NASTY += ["\x7f", "\x01", "\\x41", "\\0", "*/", "/*", "é", "\u2028", "\U0001f680", "%s", "1"]
TEXTS = st.lists(
    st.text(st.characters(blacklist_characters="\0", blacklist_categories=("Cs",)), max_size=40)
    | st.lists(st.sampled_from(NASTY), max_size=12).map("".join),
    min_size=60,
    max_size=60,
)
BUILDS = settings(
    max_examples=4,  # one compile each: 240 strings in all
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

PRINTER = """
#include <stdio.h>
#include <string.h>
%s
int main(void) {
    for (unsigned i = 0; i < sizeof(texts) / sizeof(texts[0]); ++i) {
        for (const unsigned char *p = (const unsigned char *)texts[i]; *p; ++p) printf("%%02x", *p);
        printf("\\n");
    }
    for (unsigned i = 0; i < sizeof doubles / sizeof *doubles; ++i) printf("%%a\\n", doubles[i]);
    for (unsigned i = 0; i < sizeof floats / sizeof *floats; ++i) printf("%%a\\n", floats[i]);
    for (unsigned i = 0; i < blob_size; ++i) printf("%%02x", blob[i]);
    printf("\\n");
    return 0;
}
"""


def compiled_output(tmp_path: Path, source: str) -> list[str]:
    c_file = tmp_path / "literals.c"
    c_file.write_text(source)
    program = tmp_path / "literals"
    command = [find_gcc(), *WARNINGS, "-Wtrigraphs", str(c_file), "-o", str(program)]
    built = subprocess.run(command, capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    return subprocess.run([str(program)], capture_output=True, text=True, check=True).stdout.split(
        "\n"
    )


@given(texts=TEXTS, numbers=st.lists(st.floats(allow_nan=False, allow_infinity=False), max_size=8))
@BUILDS
def test_strings_and_numbers_read_back_exactly_in_c(tmp_path, texts, numbers):
    floats = [struct.unpack("f", struct.pack("f", n))[0] for n in numbers if abs(n) < 3e38]
    blob = "".join(texts).encode("utf-8", "surrogatepass")[:100]
    source = PRINTER % (
        "static const char *const texts[] = {\n" + ",\n".join(map(c_string, texts)) + "};\n"
        f"static const double doubles[] = {{{','.join(map(c_double, numbers)) or '0'}}};\n"
        f"static const float floats[] = {{{c_floats(floats)}}};\n" + c_bytes("blob", blob)
    )
    out = compiled_output(tmp_path, source)
    assert out[: len(texts)] == [t.encode("utf-8").hex() for t in texts]
    rest = out[len(texts) :]
    assert [float.fromhex(v) for v in rest[: len(numbers) or 1]] == (numbers or [0.0])
    rest = rest[len(numbers) or 1 :]
    assert [float.fromhex(v) for v in rest[: len(floats) or 1]] == (floats or [0.0])
    assert rest[len(floats) or 1] == blob.hex()


def test_every_dangerous_character_is_escaped():
    literal = c_string('a??!b\rc"d\\e?\x01\x7f\né')
    assert literal == '"a\\?\\?!b\\rc\\"d\\\\e\\?\\001\\177\\n"\n"\\303\\251"'


@pytest.mark.parametrize("text", ["\0", "name\0tail", "a\n\0"])
def test_a_nul_is_refused(text):
    with pytest.raises(CLiteralError, match="NUL"):
        c_string(text)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_numbers_that_are_not_finite_are_refused(value):
    with pytest.raises(CLiteralError, match="finite"):
        c_double(value)
    with pytest.raises(CLiteralError, match="finite"):
        c_floats([1.0, value])
