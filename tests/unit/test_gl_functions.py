"""gl_functions.h, generated from the player's sources: every GL function they call and only
those (comments and strings aside), each mapped to its pointer; the header compiles with
glcorearb.h's types for the whole player."""

from __future__ import annotations

import subprocess

from sandbox.release.compile import PLAYER_DIR
from sandbox.release.gl_functions import HEADER, gl_calls, header_text, write_header


def test_calls_are_found_outside_comments_and_strings(tmp_path):
    (tmp_path / "a.c").write_text(
        "/* glFromAComment(1) */ void f(void) { glClear(1); glBindBuffer (2, 3); }\n"
        '// glLineComment(x)\nconst char *s = "glInAString(";\n'
    )
    (tmp_path / "b.h").write_text("#define DRAW() glDrawArrays(0, 0, 3)\n")
    assert gl_calls(sorted(tmp_path.glob("*"))) == ["glBindBuffer", "glClear", "glDrawArrays"]


def test_header_maps_each_function_to_its_pointer():
    text = header_text(["glBindBuffer", "glClear"])
    assert "#define GL_FUNCTION_COUNT 2" in text
    assert '#define GL_FUNCTION_NAMES "glBindBuffer\\0glClear\\0"' in text
    assert "#define glClear ((PFNGLCLEARPROC)gl_functions[1])" in text


def test_the_players_header_covers_every_call_and_compiles(tmp_path):
    folder = write_header(PLAYER_DIR, tmp_path / "generated")
    text = (folder / HEADER).read_text()
    for name in ("glUseProgram", "glDrawArrays", "glBindFramebuffer", "glGetIntegerv"):
        assert f"#define {name} " in text
    probe = tmp_path / "probe.c"
    probe.write_text('#include "gl/gl.h"\nint main(void) { return (int)GL_FUNCTION_COUNT; }\n')
    command = ["gcc", "-std=c11", "-Wall", "-Werror", f"-I{folder}", f"-I{PLAYER_DIR}", "-c"]
    subprocess.run([*command, str(probe), "-o", str(tmp_path / "probe.o")], check=True)
