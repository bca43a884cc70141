"""Minifier: comments, white space, directives, token separation, number shortening, folding."""

import shutil
import subprocess

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox.export.minify import fold_uniforms, join_tokens, minify, shorten_number, tokens

GLSLANG = shutil.which("glslangValidator")

SOURCE = """#version 330 core
#line 1 0
// a line comment with /* inside
#define  SQ(x)   ((x) * (x))   // square
#define  HALF (1.0 - 0.50)
#define EMPTY
uniform float u_fraction; // @param earth.fraction 0..1 = 0.45
uniform float u_time;
/* a block
   comment // with a line comment inside */ out vec4 color;
int f(int a, int b) { return a - -b + a++ + ++b - (-1) / 2; }
void main() {
    vec2 v = vec2(0.0, 1.50e+02) ;
#if defined(HALF)  &&  EMPTY 1 > 0
    color = vec4(SQ(u_fraction), 2.0e0, .5, float(f(1, 2)) * u_time);
#else
    color = vec4(0.0);
#endif
}
"""


def test_minified_text():
    out = minify(SOURCE)
    lines = out.splitlines()
    assert lines[0] == "#version 330 core"
    assert "#line" not in out and "//" not in out and "/*" not in out
    assert "#define SQ(x) ((x)*(x))" in lines
    assert "#define HALF (1.-.5)" in lines
    assert "#define EMPTY" in lines
    assert "#if defined(HALF)&&EMPTY 1>0" in lines
    assert "return a- -b+a+++ ++b-(-1)/2;" in out
    assert "vec2(0.,1.5e2)" in out
    assert len(out) < 0.7 * len(SOURCE)


def test_directives_stay_on_their_own_lines():
    out = minify(SOURCE)
    for line in out.splitlines():
        if "#" in line:
            assert line.startswith("#")


def test_object_macro_with_parenthesised_body_keeps_its_space():
    assert minify("#define X (1)\n#define F(a, b) a+b\n") == "#define X (1)\n#define F(a,b) a+b\n"


def test_numbers():
    assert shorten_number("0.50") == ".5"
    assert shorten_number("1.0") == "1."
    assert shorten_number("0.0") == "0."
    assert shorten_number("10.25f") == "10.25f"
    assert shorten_number("2.0e+05") == "2e5"
    assert shorten_number("1.5E-03") == "1.5e-3"
    assert shorten_number("3.0e0") == "3."
    for unchanged in ("10", "0x1F", "7u", "1e5", "."):
        assert shorten_number(unchanged) == unchanged


def test_folding_only_touches_annotated_uniforms():
    folded = fold_uniforms(SOURCE, {"u_fraction": "0.45", "u_time": "1.0"})
    assert "const float u_fraction = 0.45;" in folded
    assert "uniform float u_time;" in folded
    assert "const float u_fraction=.45;" in minify(SOURCE, {"u_fraction": "0.45"})


@given(st.lists(st.sampled_from(["a", "b1", "1", "1.", ".5", "+", "-", "++", "--", "<", "<<",
                                 "=", "==", "&", "&&", "/", "*", ".", "(", ")", "e5", "x"]),
                min_size=1, max_size=12))  # fmt: skip
def test_joined_tokens_lex_back_to_the_same_tokens(items):
    assert tokens(join_tokens(items, shorten=False)) == items


@pytest.mark.skipif(GLSLANG is None, reason="glslangValidator not installed")
def test_minified_source_validates(tmp_path):
    for name, text in (("original.frag", SOURCE), ("minified.frag", minify(SOURCE))):
        path = tmp_path / name
        path.write_text(text.replace("#line 1 0\n", ""))
        result = subprocess.run([GLSLANG, str(path)], capture_output=True, text=True)
        assert result.returncode == 0, result.stdout
