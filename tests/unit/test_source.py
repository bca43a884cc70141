"""Include expansion: resolution, include-once, cycles, bad files, comments, line mapping."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sandbox.core.errors import ShaderSourceError
from sandbox.gl.source import (
    MAX_INCLUDE_DEPTH,
    MAX_SHADER_BYTES,
    ExpandedSource,
    IncludeError,
    decode_line,
    expand,
)

_LINE_RE = re.compile(r"^#line (\d+) (\d+)$")


def write(path: Path, text: str | bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def origin(src: ExpandedSource) -> list[tuple[Path, int, str] | None]:
    """Simulate the driver's line counting: for each output line, (file, line, text) it maps to,
    or None for lines before the first #line (version, defines, prelude) and for directives."""
    out: list[tuple[Path, int, str] | None] = []
    current: tuple[int, int] | None = None
    for text in src.text.split("\n"):
        match = _LINE_RE.match(text)
        if match:
            current = decode_line(int(match[1]))
            assert current[0] == int(match[2])  # the source number agrees with the encoding
            out.append(None)
            continue
        if current is None:
            out.append(None)
            continue
        file_id, line = current
        out.append((src.files[file_id], line, text))
        current = (file_id, line + 1)
    return out


def where(src: ExpandedSource, needle: str) -> tuple[Path, int]:
    """The (file, line) the driver would report for the output line containing `needle`."""
    hits = [o for o in origin(src) if o is not None and needle in o[2]]
    assert len(hits) == 1, hits
    return hits[0][0], hits[0][1]


@pytest.fixture
def project(tmp_path: Path) -> Path:
    (tmp_path / "shaders").mkdir()
    return tmp_path


def filler(n: int, tag: str) -> str:
    return "".join(f"// {tag} filler {i}\n" for i in range(n))


def test_line_12_of_nested_includes_maps_back(project: Path) -> None:
    root = write(
        project / "shaders/objects/planet.frag",
        '#version 330 core\n// root\n#include "../lib/a.glsl"\nvoid main() { ROOT_MARK; }\n',
    )
    a = write(
        project / "shaders/lib/a.glsl",
        filler(4, "a") + '#include "b.glsl"\n' + filler(6, "a") + "A_MARK;\n",
    )
    b = write(project / "shaders/lib/b.glsl", filler(11, "b") + "B_MARK;\n")
    src = expand(root, project)
    assert src.files == (root.resolve(), a.resolve(), b.resolve())
    assert src.includes() == frozenset(src.files)
    assert where(src, "A_MARK") == (a.resolve(), 12)
    assert where(src, "B_MARK") == (b.resolve(), 12)
    assert where(src, "ROOT_MARK") == (root.resolve(), 4)
    assert src.text.startswith("#version 330 core\n")


def test_every_original_line_keeps_its_number(project: Path) -> None:
    lib = write(project / "shaders/lib/x.glsl", 'x1\nx2\n#include "y.glsl"\nx4\n')
    write(project / "shaders/lib/y.glsl", "y1\ny2\n")
    root = write(
        project / "shaders/r.frag", '// c\n\n#version 330\nr4\n#include "lib/x.glsl"\nr6\n'
    )
    src = expand(root, project)
    for o in origin(src):
        if o is not None and o[2]:
            path, line, text = o
            original = path.read_text().split("\n")[line - 1]
            assert text == original
    assert where(src, "x4") == (lib.resolve(), 4)
    assert where(src, "r6") == (root.resolve(), 6)


def test_version_first_and_defines_and_prelude_do_not_shift_lines(project: Path) -> None:
    root = write(
        project / "shaders/r.frag", "/* header\n   comment */\n#version 450\nfloat MARK;\n"
    )
    plain = expand(root, project)
    extra = expand(
        root,
        project,
        defines={"OCTAVES": "4", "USE_FOG": ""},
        prelude="uniform float t;\nuniform float u;",
    )
    assert extra.text.split("\n")[0] == "#version 450"
    assert "#define OCTAVES 4\n#define USE_FOG\n" in extra.text
    assert "uniform float t;\nuniform float u;\n" in extra.text
    assert extra.text.index("#define OCTAVES") < extra.text.index("#line")
    assert where(plain, "MARK") == where(extra, "MARK") == (root.resolve(), 4)


@pytest.mark.parametrize(
    ("defines", "fragment"),
    [({"1BAD": "1"}, "identifier"), ({"K": "a\nb"}, "line break")],
)
def test_bad_defines(project: Path, defines: dict[str, str], fragment: str) -> None:
    root = write(project / "shaders/r.frag", "#version 330\n")
    with pytest.raises(ShaderSourceError, match=fragment):
        expand(root, project, defines=defines)


def test_include_relative_to_file_first_then_shaders(project: Path) -> None:
    near = write(project / "shaders/objects/common.glsl", "NEAR;\n")
    write(project / "shaders/common.glsl", "FAR;\n")
    shared = write(project / "shaders/lib/noise.glsl", "NOISE;\n")
    root = write(
        project / "shaders/objects/ship.frag",
        '#version 330\n#include "common.glsl"\n#include "lib/noise.glsl"\n',
    )
    src = expand(root, project)
    assert src.files == (root.resolve(), near.resolve(), shared.resolve())
    assert "NEAR;" in src.text and "FAR;" not in src.text


def test_include_once(project: Path) -> None:
    lib = write(project / "shaders/lib/noise.glsl", "float noise_once;\n")
    write(project / "shaders/lib/phong.glsl", '#include "noise.glsl"\nPHONG;\n')
    root = write(
        project / "shaders/r.frag",
        '#version 330\n#include "lib/noise.glsl"\n#include "lib/phong.glsl"\n'
        '#include "lib/noise.glsl"\nAFTER;\n',
    )
    src = expand(root, project)
    assert src.text.count("float noise_once;") == 1
    assert src.files.count(lib.resolve()) == 1
    assert where(src, "AFTER") == (root.resolve(), 5)
    assert where(src, "PHONG") == ((project / "shaders/lib/phong.glsl").resolve(), 2)


def test_self_include_is_a_cycle(project: Path) -> None:
    root = write(project / "shaders/r.frag", '#version 330\n\n#include "r.frag"\n')
    with pytest.raises(ShaderSourceError) as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(root.resolve()), 3)
    assert "cycle" in info.value.message and "r.frag -> " in info.value.message


def test_transitive_cycle_names_the_chain(project: Path) -> None:
    write(project / "shaders/a.glsl", '#include "b.glsl"\n')
    b = write(project / "shaders/b.glsl", '// b\n#include "a.glsl"\n')
    root = write(project / "shaders/r.frag", '#version 330\n#include "a.glsl"\n')
    with pytest.raises(ShaderSourceError) as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(b.resolve()), 2)
    assert "shaders/a.glsl -> shaders/b.glsl -> shaders/a.glsl" in info.value.message


def test_missing_include_points_at_the_directive(project: Path) -> None:
    root = write(project / "shaders/r.frag", '#version 330\n// x\n#include "lib/nope.glsl"\n')
    with pytest.raises(IncludeError) as info:
        expand(root, project)
    err = info.value
    assert (err.path, err.line) == (str(root.resolve()), 3)
    assert "not found" in err.message and "lib/nope.glsl" in err.message
    assert str(err) == f"{root.resolve()}:3: {err.message}"
    # Creating the missing file is a change the program's owner must hear about.
    assert (project / "shaders/lib/nope.glsl").resolve() in err.paths


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        (b"float x;\n\xff\xfe garbage\n", "not UTF-8"),
        (b"", "empty"),
        (b"  \n\t\n", "empty"),
        (b"float x;\0\0\0", "NUL"),
        (b"x" * (MAX_SHADER_BYTES + 1), "limit"),
    ],
    ids=["binary", "zero-bytes", "whitespace", "nul", "too-big"],
)
def test_bad_included_file_points_at_the_directive(
    project: Path, content: bytes, fragment: str
) -> None:
    write(project / "shaders/lib/bad.glsl", content)
    root = write(project / "shaders/r.frag", '#version 330\n\n\n#include "lib/bad.glsl"\n')
    with pytest.raises(ShaderSourceError, match=fragment) as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(root.resolve()), 4)


def test_bad_root_file(project: Path) -> None:
    binary = write(project / "shaders/bin.frag", b"#version 330\nok\n\x80oops\n")
    with pytest.raises(ShaderSourceError, match="not UTF-8") as info:
        expand(binary, project)
    assert (info.value.path, info.value.line) == (str(binary.resolve()), 3)
    empty = write(project / "shaders/empty.frag", b"")
    with pytest.raises(ShaderSourceError, match="empty") as info:
        expand(empty, project)
    assert info.value.path == str(empty.resolve()) and info.value.line in (0, 1)
    with pytest.raises(ShaderSourceError, match="not found"):
        expand(project / "shaders/missing.frag", project)


def test_root_must_start_with_version(project: Path) -> None:
    root = write(
        project / "shaders/r.frag", "// fine\n/* #version 330 */\nvoid main() {}\n#version 330\n"
    )
    with pytest.raises(ShaderSourceError, match="#version") as info:
        expand(root, project)
    assert info.value.line == 3


def test_version_in_include_is_an_error(project: Path) -> None:
    lib = write(project / "shaders/lib.glsl", "\n#version 330\n")
    root = write(project / "shaders/r.frag", '#version 330\n#include "lib.glsl"\n')
    with pytest.raises(ShaderSourceError, match="root") as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(lib.resolve()), 2)


@pytest.mark.parametrize("name", ["../../etc/passwd", "../../outside.glsl", "/etc/passwd"])
def test_include_outside_project_is_refused(project: Path, name: str) -> None:
    write(project.parent / "outside.glsl", "float secret;\n")
    root = write(project / "shaders/r.frag", f'#version 330\n#include "{name}"\n')
    with pytest.raises(
        ShaderSourceError, match=r"resolves outside the project|absolute #include path"
    ) as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(root.resolve()), 2)


def test_symlink_leading_out_is_refused(
    project: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    elsewhere = write(tmp_path_factory.mktemp("elsewhere") / "evil.glsl", "float secret;\n")
    (project / "shaders/lib").mkdir()
    (project / "shaders/lib/evil.glsl").symlink_to(elsewhere)
    root = write(project / "shaders/r.frag", '#version 330\n#include "lib/evil.glsl"\n')
    with pytest.raises(ShaderSourceError, match="outside"):
        expand(root, project)


def test_include_inside_comments_is_ignored(project: Path) -> None:
    root = write(
        project / "shaders/r.frag",
        "#version 330\n"
        '// #include "missing1.glsl"\n'
        '/* #include "missing2.glsl"\n'
        '   #include "missing3.glsl"\n'
        '*/ float a; // #include "missing4.glsl"\n'
        '/* one */ /* two\n#include "missing5.glsl" */\n'
        "MARK;\n",
    )
    src = expand(root, project)
    assert src.files == (root.resolve(),)
    assert where(src, "MARK") == (root.resolve(), 8)


def test_include_after_a_closed_comment_is_real(project: Path) -> None:
    lib = write(project / "shaders/lib.glsl", "LIB;\n")
    root = write(
        project / "shaders/r.frag", '#version 330\n/* note */ #include "lib.glsl" // why\n'
    )
    assert expand(root, project).files == (root.resolve(), lib.resolve())


def test_malformed_include(project: Path) -> None:
    root = write(project / "shaders/r.frag", "#version 330\n#include <lib.glsl>\n")
    with pytest.raises(ShaderSourceError, match="malformed") as info:
        expand(root, project)
    assert info.value.line == 2


def test_depth_cap(project: Path) -> None:
    for i in range(MAX_INCLUDE_DEPTH + 2):
        write(project / f"shaders/d{i}.glsl", f'#include "d{i + 1}.glsl"\n')
    write(project / f"shaders/d{MAX_INCLUDE_DEPTH + 2}.glsl", "END;\n")
    root = write(project / "shaders/r.frag", '#version 330\n#include "d0.glsl"\n')
    with pytest.raises(ShaderSourceError, match="deeper"):
        expand(root, project)


def test_crlf_and_bom(project: Path) -> None:
    write(project / "shaders/lib.glsl", b"\xef\xbb\xbfl1\r\nLIB_MARK;\r\n")
    root = write(
        project / "shaders/r.frag",
        b'\xef\xbb\xbf#version 330\r\n#include "lib.glsl"\r\nROOT_MARK;\r\n',
    )
    src = expand(root, project)
    assert src.text.startswith("#version 330\n") and "\r" not in src.text
    assert where(src, "LIB_MARK") == ((project / "shaders/lib.glsl").resolve(), 2)
    assert where(src, "ROOT_MARK") == (root.resolve(), 3)


def test_a_library_file_cut_short_is_reported_in_that_file(project: Path) -> None:
    lib = write(
        project / "shaders/lib/noise.glsl",
        "// noise\n"
        "float hash(vec2 p) {\n"
        "    return fract(sin(dot(p, vec2(12.9, 78.2))) * 43758.5);\n"
        "}\n"
        "float noise(vec2 p) {\n"
        "    vec2 i = floor(p);\n"
        "    return mix(hash(i), hash(i + vec2(1.0, 0.0)),\n",
    )
    root = write(
        project / "shaders/planet.vert",
        '#version 330\n#include "lib/noise.glsl"\n'
        "void main() { gl_Position = vec4(noise(vec2(0.0))); }\n",
    )
    with pytest.raises(ShaderSourceError) as info:
        expand(root, project)
    error = info.value
    assert (error.path, error.line) == (str(lib.resolve()), 7)  # the cut file's last line
    assert error.message == (
        "the file ends with '{' (line 5) and '(' (line 7) never closed: is it cut short?"
    )
    lib.write_text("float f() {\n    return 1.0;\n")
    with pytest.raises(ShaderSourceError, match=r"ends with '\{' \(line 1\) never closed") as info:
        expand(root, project)
    assert (info.value.path, info.value.line) == (str(lib.resolve()), 2)


@pytest.mark.parametrize(
    "text",
    [
        "float f() { return (1.0); }\n// a comment with ( and {\n/* { ( */\n",
        "#define WRAP(x) ((x)\nfloat g() { return 1.0; }\n",  # a macro may hold half a pair
        "#ifdef FAST\nfloat f() {\n#else\nfloat f() {\n#endif\n    return 1.0;\n}\n",
    ],
)
def test_balanced_or_conditional_library_files_pass(project: Path, text: str) -> None:
    write(project / "shaders/lib.glsl", text)
    root = write(project / "shaders/r.frag", '#version 330\n#include "lib.glsl"\nvoid main() {}\n')
    assert "float" in expand(root, project).text


def test_the_root_file_is_left_to_the_compiler(project: Path) -> None:
    root = write(project / "shaders/r.frag", "#version 330\nvoid main() {\n")
    assert "void main() {" in expand(root, project).text  # the compiler reports it, at r.frag
