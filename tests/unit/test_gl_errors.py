"""Driver logs → (original file, line): real Mesa logs through EGL, recorded NVIDIA/AMD ones."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from sandbox.core.errors import Problem
from sandbox.gl.errors import parse_log, parse_warnings
from sandbox.gl.source import ExpandedSource, encode_line, expand

VERTEX = "#version 330\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def filler(n: int) -> str:
    return "".join(f"// filler {i}\n" for i in range(n))


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """root.frag includes lib/a.glsl, which includes lib/b.glsl; each has a marked line 12."""
    write(tmp_path / "shaders/lib/b.glsl", filler(11) + "float b_value() { return B_LINE_12; }\n")
    write(
        tmp_path / "shaders/lib/a.glsl",
        filler(3) + '#include "b.glsl"\n' + filler(7) + "float a_value() { return A_LINE_12; }\n",
    )
    write(
        tmp_path / "shaders/root.frag",
        "#version 330\n"
        '#include "lib/a.glsl"\n'
        "out vec4 color;\n"
        "void main() { color = vec4(a_value() + b_value() + ROOT_LINE_4); }\n",
    )
    return tmp_path


def compile_log(ctx, src: ExpandedSource) -> str:
    with pytest.raises(Exception, match="GLSL") as info:
        ctx.program(vertex_shader=VERTEX, fragment_shader=src.text)
    return str(info.value)


@pytest.fixture(scope="module")
def ctx() -> Iterator[object]:
    moderngl = pytest.importorskip("moderngl")
    try:
        context = moderngl.create_context(standalone=True, backend="egl")
    except Exception as exc:  # no EGL on this machine: the recorded-log tests still run
        pytest.skip(f"no headless EGL context: {exc}")
    yield context
    context.release()


@pytest.mark.gl
def test_mesa_error_in_nested_include(ctx, project: Path) -> None:
    """b.glsl line 12 is broken; Mesa's log must map there, not to the root or to a.glsl."""
    defines = {"A_LINE_12": "1.0", "ROOT_LINE_4": "1.0"}
    src = expand(project / "shaders/root.frag", project, defines=defines)
    log = compile_log(ctx, src)
    problems = parse_log(log, src.files)
    assert problems, log
    b = (project / "shaders/lib/b.glsl").resolve()
    assert {(p.path, p.line) for p in problems} == {(str(b), 12)}, log
    assert "B_LINE_12" in problems[0].message
    assert problems[0].source_line == "float b_value() { return B_LINE_12; }"


@pytest.mark.gl
def test_mesa_errors_in_include_and_root(ctx, project: Path) -> None:
    """Errors in a.glsl line 12 and root line 4 both map to their own files and lines."""
    src = expand(project / "shaders/root.frag", project, defines={"B_LINE_12": "2.0"})
    log = compile_log(ctx, src)
    located = {(p.path, p.line) for p in parse_log(log, {"fragment_shader": src.files})}
    a = (project / "shaders/lib/a.glsl").resolve()
    root = (project / "shaders/root.frag").resolve()
    assert located == {(str(a), 12), (str(root), 4)}, log


@pytest.mark.gl
def test_mesa_preprocessor_error_in_include(ctx, project: Path) -> None:
    write(project / "shaders/lib/b.glsl", filler(11) + "#error broken here\n")
    src = expand(project / "shaders/root.frag", project)
    problems = parse_log(compile_log(ctx, src), src.files)
    b = (project / "shaders/lib/b.glsl").resolve()
    assert [(p.path, p.line, p.source_line) for p in problems] == [
        (str(b), 12, "#error broken here")
    ]


@pytest.mark.gl
def test_mesa_linker_error_lands_on_root_line_0(ctx, tmp_path: Path) -> None:
    root = write(
        tmp_path / "shaders/r.frag",
        "#version 330\nout vec4 c;\nfloat helper();\nvoid main() { c = vec4(helper()); }\n",
    )
    src = expand(root, tmp_path)
    log = compile_log(ctx, src)
    assert "Linker" in log
    problems = parse_log(log, src.files)
    assert len(problems) == 1
    assert (problems[0].path, problems[0].line) == (str(root.resolve()), 0)
    assert "helper" in problems[0].message


def files_table(tmp_path: Path) -> tuple[Path, Path, Path]:
    root = write(tmp_path / "root.frag", "#version 330\nr2\nr3\n")
    a = write(tmp_path / "a.glsl", filler(11) + "  float a = oops;  \n")
    b = write(tmp_path / "b.glsl", "b1\n")
    return root, a, b


def test_nvidia_recorded_log(tmp_path: Path) -> None:
    files = files_table(tmp_path)
    log = (
        f'{1}({encode_line(1, 12)}) : error C1008: undefined variable "oops"\n'
        f"0(3) : error C0000: syntax error, unexpected '}}', expecting ',' or ';' at token \"}}\"\n"
        f'2({encode_line(2, 1)}) : warning C7022: unrecognized profile specifier "b1"\n'
    )
    problems = parse_log(log, files)
    assert problems == [
        Problem(str(files[1]), 12, 'undefined variable "oops"', "float a = oops;"),
        Problem(
            str(files[0]),
            3,
            "syntax error, unexpected '}', expecting ',' or ';' at token \"}\"",
            "r3",
        ),
    ]
    assert [(w.path, w.line) for w in parse_warnings(log, files)] == [(str(files[2]), 1)]


def test_amd_recorded_log(tmp_path: Path) -> None:
    files = files_table(tmp_path)
    log = (
        f"ERROR: 1:{encode_line(1, 12)}: 'oops' : undeclared identifier \n"
        "ERROR: 0:2: '' :  syntax error\n"
        "WARNING: 0:3: 'x' : variable is unused\n"
        "ERROR: 2 compilation errors.  No code generated.\n"
    )
    problems = parse_log(log, files)
    assert [(p.path, p.line, p.message) for p in problems] == [
        (str(files[1]), 12, "'oops' : undeclared identifier"),
        (str(files[0]), 2, "'' :  syntax error"),
    ]
    assert [(w.path, w.line) for w in parse_warnings(log, files)] == [(str(files[0]), 3)]


def test_moderngl_wrapper_picks_the_stage_table(tmp_path: Path) -> None:
    root, a, _ = files_table(tmp_path)
    vertex_root = write(tmp_path / "v.vert", "#version 330\nv2\n")
    log = (
        "GLSL Compiler failed\n\nfragment_shader\n===============\n"
        f"0:{encode_line(1, 12)}(15): error: `oops' undeclared\n\n"
    )
    tables = {"vertex_shader": (vertex_root,), "fragment_shader": (root, a)}
    assert parse_log(log, tables) == [Problem(str(a), 12, "`oops' undeclared", "float a = oops;")]


def test_mesa_source_number_used_without_encoded_line(tmp_path: Path) -> None:
    root, a, _ = files_table(tmp_path)
    problems = parse_log("1:12(3): error: bad\n", (root, a))
    assert [(p.path, p.line) for p in problems] == [(str(a), 12)]


def test_unknown_file_id_falls_back_to_root(tmp_path: Path) -> None:
    root, _, _ = files_table(tmp_path)
    problems = parse_log(f"0:{encode_line(7, 3)}(1): error: where?\n", (root,))
    assert [(p.path, p.line, p.message) for p in problems] == [(str(root), 0, "where?")]


def test_unrecognised_log_is_kept_whole(tmp_path: Path) -> None:
    root, _, _ = files_table(tmp_path)
    log = "GLSL Linker failed\n\nProgram\n=======\nFragment shader(s) failed to link.\n"
    assert parse_log(log, (root,)) == [Problem(str(root), 0, "Fragment shader(s) failed to link.")]
    assert parse_log("", (root,)) == []


def test_warnings_only_log_has_no_errors(tmp_path: Path) -> None:
    root, _, _ = files_table(tmp_path)
    log = "0:2(1): warning: extension `GL_foo' unsupported\n"
    assert parse_log(log, (root,)) == []
    assert [(w.line, w.source_line) for w in parse_warnings(log, (root,))] == [(2, "r2")]
