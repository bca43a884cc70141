"""Minifier: comments, white space, directives, token separation, number shortening, folding;
conditionals resolved, dead code pruned, identifiers renamed (their pixels: tests/gl)."""

import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox.core.params import ParamSpec
from sandbox.release.glsl import conditionals as glsl_conditionals
from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.glsl import units as glsl_units
from sandbox.release.glsl.minify import (
    fold_uniforms,
    glsl_float,
    glsl_literal,
    join_tokens,
    minify,
    shared_names,
    shorten_number,
    tokens,
)

LAYOUT_ONLY = {"prune": False, "rename": False}  # comments, spaces and numbers only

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
    out = minify(SOURCE, **LAYOUT_ONLY)
    lines = out.splitlines()
    assert lines[0] == "#version 330 core"
    assert "#line" not in out and "//" not in out and "/*" not in out
    assert "#define SQ(x) ((x)*(x))" in lines
    assert "#define HALF (1.-.5)" in lines
    assert "#define EMPTY" in lines
    assert "#if defined(HALF)&&EMPTY 1>0" in lines
    assert "return a- -b+a+++ ++b-(-1)/2;" in out
    assert "vec2(0.,150.)" in out
    assert len(out) < 0.7 * len(SOURCE)


def test_directives_stay_on_their_own_lines():
    out = minify(SOURCE, **LAYOUT_ONLY)
    for line in out.splitlines():
        if "#" in line:
            assert line.startswith("#")


def test_object_macro_with_parenthesised_body_keeps_its_space():
    text = "#define X (1)\n#define F(a, b) a+b\n"
    assert minify(text, **LAYOUT_ONLY) == "#define X (1)\n#define F(a,b) a+b\n"


def test_numbers():
    assert shorten_number("0.50") == ".5"
    assert shorten_number("1.0") == "1."
    assert shorten_number("0.0") == "0."
    assert shorten_number("10.25f") == "10.25f"
    assert shorten_number("2.0e+05") == "2e5"
    assert shorten_number("1.5E-03") == ".0015"
    assert shorten_number("100000.0") == "1e5"
    # 32-bit floats: the shortest spelling of the same float; doubles keep every digit
    assert shorten_number("3.14159265359") == "3.1415927"
    assert shorten_number("0.333333333333") == ".33333334"
    assert shorten_number("0.333333333333lf") == ".333333333333lf"
    assert shorten_number("3.0e0") == "3."
    for unchanged in ("10", "0x1F", "7u", "1e5", "."):
        assert shorten_number(unchanged) == unchanged


def test_folding_only_touches_annotated_uniforms():
    folded = fold_uniforms(SOURCE, {"u_fraction": "0.45", "u_time": "1.0"})
    assert "const float u_fraction = 0.45;" in folded
    assert "uniform float u_time;" in folded
    assert "const float u_fraction=.45;" in minify(SOURCE, {"u_fraction": "0.45"}, rename=False)


@given(st.lists(st.sampled_from(["a", "b1", "1", "1.", ".5", "+", "-", "++", "--", "<", "<<",
                                 "=", "==", "&", "&&", "/", "*", ".", "(", ")", "e5", "x"]),
                min_size=1, max_size=12))  # fmt: skip
def test_joined_tokens_lex_back_to_the_same_tokens(items):
    assert tokens(join_tokens(items, shorten=False)) == items


@pytest.mark.skipif(GLSLANG is None, reason="glslangValidator not installed")
def test_minified_source_validates(tmp_path):
    for name, text in (("original.frag", SOURCE), ("minified.frag", minify(SOURCE)),
                       ("renamed.frag", minify(PROGRAM))):  # fmt: skip
        path = tmp_path / name
        path.write_text(text.replace("#line 1 0\n", ""))
        result = subprocess.run([GLSLANG, str(path)], capture_output=True, text=True)
        assert result.returncode == 0, result.stdout


def test_float_literals_round_trip_a_float32_and_read_as_floats():
    assert glsl_float(2.0) == "2.0"
    assert glsl_float(1e10) == "1.0e+10"
    assert glsl_float(0.45) == "0.45"
    for value in (0.45, 1.0, -0.0, 1e-30, 3.0e12, 1 / 3, 1.2345678e-7):
        assert np.float32(float(glsl_float(value))) == np.float32(value)


LITERAL_PARAMS = [
    (ParamSpec("a.fraction", "float", 0.45), 0.3333333, "float"),
    (ParamSpec("a.huge", "float", -3.0e12), -3.0e12, "float"),
    (ParamSpec("a.count", "int", -7), -7, "int"),
    (ParamSpec("a.least", "int", 0), -(2**31), "int"),
    (ParamSpec("a.flag", "bool", True), False, "bool"),
    (ParamSpec("a.offset", "vec2", (0.0, 0.0)), (-1.5, 2.0), "vec2"),
    (ParamSpec("a.sea", "color", (0.0, 0.0, 0.0)), (0.05, 0.15, 0.4), "vec3"),
    (ParamSpec("a.tint", "vec4", (0.0, 0.0, 0.0, 0.0)), (1.0, 0.9, 0.7, 0.5), "vec4"),
]


def test_parameter_literals_are_glsl_of_their_type(tmp_path):
    """What folding writes for each type compiles as a constant of that type, and a negative
    one after a minus stays a subtraction (glslang would refuse `1 --7` as a decrement)."""
    lines = []
    for index, (spec, value, glsl_type) in enumerate(LITERAL_PARAMS):
        literal = glsl_literal(spec, value)
        lines.append(f"const {glsl_type} c{index} = {literal};")
        if glsl_type in ("float", "int"):
            lines.append(f"const {glsl_type} d{index} = {glsl_type}(1) -{literal};")
    assert glsl_literal(*LITERAL_PARAMS[2][:2]) == "(-7)"
    assert glsl_literal(*LITERAL_PARAMS[6][:2]) == "vec3(0.05, 0.15, 0.4)"
    shader = "#version 330\nout vec4 color;\n" + "\n".join(lines)
    shader += "\nvoid main() { color = vec4(c6, c0 + d1 + float(c2 + d3)); }\n"
    path = tmp_path / "literals.frag"
    path.write_text(shader)
    result = subprocess.run([GLSLANG, str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + shader


PROGRAM = """#version 330 core
#define CLOUDS 1
#define STEPS 4
#define SQ(x) ((x) * (x))
#define UNUSED 7
struct Light { vec3 colour; float power; };
uniform vec3 u_light;
in vec2 v_uv;
out vec4 f_color;
const float HALF = 0.5;
const float NEVER = 2.0;
float square(float value) { return SQ(value); }
vec2 square(vec2 value) { return value * value; }
float unused_helper(float x) { return x + NEVER; }
float shade(Light light, float amount) {
    float total = 0.0;
    for (int step = 0; step < STEPS; step++) total += square(amount) * light.power;
    return total;
}
void main() {
    Light light = Light(u_light, HALF);
#if defined(CLOUDS) && STEPS > 2
    vec2 uv = square(v_uv);
#else
    vec2 uv = v_uv;
#endif
    f_color = vec4(light.colour * shade(light, uv.x), 1.0);
}
"""


def test_pruning_drops_what_main_never_reaches_and_resolves_conditionals():
    out = minify(PROGRAM, rename=False)
    assert "unused_helper" not in out and "NEVER" not in out and "UNUSED" not in out
    assert "#if" not in out and "#else" not in out and "vec2 uv=v_uv" not in out
    assert out.count("square(") >= 3  # both overloads stay: one of them is used
    assert "#define SQ(x)" in out and "#define STEPS 4" in out and "HALF" in out


def test_renaming_keeps_glsl_the_interface_members_and_main():
    out = minify(PROGRAM)
    for kept in ("u_light", "v_uv", "f_color", "main", "colour", "power", "vec3", "struct"):
        assert kept in out
    for renamed in ("square", "shade", "total", "amount", "light", "HALF", "SQ", "STEPS"):
        assert renamed not in out.replace("u_light", "")
    assert len(out) < 0.55 * len(PROGRAM)


def test_renaming_is_one_name_for_one_identifier():
    units = glsl_units.parse(PROGRAM, tokens)
    mapping = glsl_rename.renaming(units, preferred={"square": "a", "shade": "a"})
    assert len(set(mapping.values())) == len(mapping)  # never two identifiers on one name
    assert mapping["square"] == "a" and mapping["shade"] != "a"  # the second must yield
    assert not set(mapping) & {"main", "u_light", "v_uv", "f_color", "colour", "vec3"}


def test_shared_names_give_one_library_one_spelling(tmp_path):
    shaders = tmp_path / "shaders"
    (shaders / "lib").mkdir(parents=True)
    lib = "float noise(vec3 p) { return fract(sin(dot(p, vec3(12.9, 78.2, 37.7)))); }\n"
    (shaders / "lib" / "noise.glsl").write_text(lib)
    first = "#version 330 core\nout vec4 f_color;\n" + lib + "void main() { float q = 1.0;"
    first += " f_color = vec4(noise(vec3(q)) * q); }\n"
    second = (
        "#version 330 core\nout vec4 f_color;\n" + lib + "void main() { vec3 other = vec3(2.0),"
    )
    second += " more = other; f_color = vec4(noise(other + more)); }\n"
    (shaders / "a.frag").write_text(first)
    (shaders / "b.frag").write_text(second)
    names = shared_names(tmp_path)
    a, b = minify(first, names=names), minify(second, names=names)
    library = minify(lib, names=names, prune=False).strip()
    assert library in a and library in b  # byte for byte the same in both programs


@pytest.mark.parametrize(
    "condition, value",
    [("1", True), ("0", False), ("defined(A)", True), ("defined B", False),
     ("A > 2 && !defined(B)", True), ("(A - 5) / 2 == -1", True), ("-7 % 3 == -1", True),
     ("A ? 0 : 1", False), ("0x10 == 16 && 010 == 8", True), ("C + 1 == 5", True)],
)  # fmt: skip
def test_conditions_evaluate_as_the_preprocessor_does(condition, value):
    text = f"#define A 3\n#define C (A + 1)\n#if {condition}\nyes\n#else\nno\n#endif\n"
    units = glsl_conditionals.resolve(glsl_units.parse(text, tokens))
    assert [u for u in units if isinstance(u, str)] == (["yes"] if value else ["no"])


@pytest.mark.parametrize(
    "text", ["#if SOMETHING_UNDEFINED\nx\n#endif\n", "#define F(x) x\n#if F(1)\nx\n#endif\n",
             "#if 1.5 > 1\nx\n#endif\n", "#if 1\nx\n"],
)  # fmt: skip
def test_conditions_beyond_the_evaluator_are_left_to_the_driver(text):
    with pytest.raises(glsl_conditionals.Unresolved):
        glsl_conditionals.resolve(glsl_units.parse(text, tokens))
    out = minify("#version 330 core\n" + text)
    assert "#if" in out  # kept for the driver, nothing pruned


def test_a_macro_never_takes_a_member_spelling_and_nothing_takes_a_kept_one():
    """`.z` is a swizzle and `z` a local: a macro renamed to `z` would turn `float z` into
    `float 16` and `v.z` into `v.16`."""
    text = (
        "#define COUNT 16\nvec3 f(vec3 v) { float z = v.z * float(COUNT); vec2 q = v.xy;"
        " return vec3(q, z); }\n"
    )
    units = glsl_units.parse(text, tokens)
    mapping = glsl_rename.renaming(units, preferred={"COUNT": "z", "q": "z", "f": "xy"})
    assert mapping["COUNT"] not in ("z", "xy") and "z" not in mapping  # `z` stays a local
    assert mapping["q"] != "z" and mapping["f"] == "xy"  # a function may be spelt like a swizzle
