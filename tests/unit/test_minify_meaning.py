"""A minified shader means what the person wrote: its short names avoid every identifier of the
program after preprocessing (macros, `##` pastes, kept and member names included), the
interface names agreed for the release included, or the minifier refuses with a message.

The oracle is glslang's own preprocessor (`glslangValidator -E`, Debian glslang-tools): the
original and the minified shader, both preprocessed, must be the same token stream up to a
one-to-one renaming of identifiers that leaves GLSL's own names alone; and the minified
shader must still compile."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.glsl import units as glsl_units
from sandbox.release.glsl.minify import minify, strip_comments, tokens
from sandbox.release.glsl.names import is_reserved

GLSLANG = shutil.which("glslangValidator")
pytestmark = pytest.mark.skipif(GLSLANG is None, reason="needs glslangValidator (glslang-tools)")

PASTING = """#version 330 core
#define CAT(a, b) a##b
in vec2 v_uv;
out vec4 f_color;
float h(float x) { return x * 0.5; }
void main() { float CAT(my, Var) = 0.1; f_color = vec4(h(v_uv.x), v_uv.y, myVar, 1.0); }
"""
PASTING_LOCAL = """#version 330 core
#define CAT(a, b) a##b
in vec2 v_uv;
out vec4 f_color;
void main() { float CAT(my, Var) = 0.1; vec4 h = vec4(v_uv, myVar, 1.0); f_color = h; }
"""


def _preprocessed(text: str) -> list[str]:
    """The tokens of `text` after glslang's preprocessor, directive lines aside."""
    result = subprocess.run([GLSLANG, "-E", "--stdin", "-S", "frag"], input=text,
                            capture_output=True, text=True)  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    lines = [line for line in result.stdout.splitlines() if not line.lstrip().startswith("#")]
    return tokens(strip_comments("\n".join(lines)))


def _compiles(text: str) -> str:
    """glslang's log for `text` as a fragment shader ("" when it compiles)."""
    result = subprocess.run([GLSLANG, "--stdin", "-S", "frag"], input=text,
                            capture_output=True, text=True)  # fmt: skip
    return "" if result.returncode == 0 else result.stdout + result.stderr


def _same_meaning(original: str, minified: str) -> None:
    """The two preprocessed token streams differ only by a one-to-one renaming."""
    before, after = _preprocessed(original), _preprocessed(minified)
    assert len(before) == len(after), (before, after)
    forward: dict[str, str] = {}
    backward: dict[str, str] = {}
    previous = ""
    for old, new in zip(before, after, strict=True):
        member, previous = previous == ".", old
        if member:  # members and swizzles: their own namespace, never renamed
            assert old == new, (old, new)
            continue
        if old == new and not (old[0].isalpha() or old[0] == "_"):
            continue
        assert old[0].isalpha() or old[0] == "_", (old, new)
        if is_reserved(old):
            assert new == old, (old, new)
        assert forward.setdefault(old, new) == new, f"{old} became {forward[old]} and {new}"
        assert backward.setdefault(new, old) == old, f"{new} stands for {backward[new]} and {old}"


@pytest.mark.parametrize("text", [PASTING, PASTING_LOCAL])
def test_an_interface_name_that_a_pasting_shader_keeps_is_refused(text):
    with pytest.raises(glsl_rename.NameClash, match=r"f_color.*\bh\b"):
        minify(text, prune=False, shorten_numbers=False, interface={"f_color": "h", "v_uv": "v"})


def test_interface_names_move_a_renamable_name_out_of_the_way():
    text = PASTING_LOCAL.replace("#define CAT(a, b) a##b", "#define CAT(a, b) a + b")
    text = text.replace("float CAT(my, Var) = 0.1;", "float myVar = CAT(0.1, 0.0);")
    minified = minify(
        text, prune=False, shorten_numbers=False, interface={"f_color": "h", "v_uv": "myVar"}
    )
    assert _compiles(minified) == "", minified
    _same_meaning(text, minified)


def test_release_names_avoid_the_names_a_pasting_shader_keeps():
    units = glsl_units.parse(strip_comments(PASTING_LOCAL), tokens)
    other = glsl_units.parse(strip_comments("out vec4 f_color;\nin vec2 v_uv;\n"), tokens)
    names = glsl_rename.shared_names([units, other], frozenset({"f_color", "v_uv"}))
    kept = {"h", "myVar", "my", "Var", "CAT", "a", "b"}
    assert not kept & {names["f_color"], names["v_uv"]}, names
    interface = {k: names[k] for k in ("f_color", "v_uv")}
    minified = minify(PASTING_LOCAL, prune=False, shorten_numbers=False, interface=interface)
    assert _compiles(minified) == "", minified
    _same_meaning(PASTING_LOCAL, minified)


def test_release_names_avoid_a_name_kept_as_a_member_spelling():
    text = """#version 330 core
in vec2 v_uv;
out vec4 f_color;
void main() { float x = v_uv.x; float a = v_uv.y; f_color = vec4(x, a, 0.0, 1.0); }
"""
    units = glsl_units.parse(strip_comments(text), tokens)
    names = glsl_rename.shared_names([units], frozenset({"f_color", "v_uv"}))
    assert not {"x"} & {names["f_color"], names["v_uv"]}, names
    with pytest.raises(glsl_rename.NameClash, match="x"):
        minify(text, prune=False, shorten_numbers=False, interface={"f_color": "x"})
    minified = minify(
        text,
        prune=False,
        shorten_numbers=False,
        interface={k: names[k] for k in ("f_color", "v_uv")},
    )
    _same_meaning(text, minified)


_SHORT = st.sampled_from(["a", "b", "c", "h", "x", "y", "ab", "v", "f"])


@st.composite
def _shaders(draw) -> str:
    """A fragment shader with a helper function, a pasting or plain macro, locals that shadow
    globals and each other, and names equal to the short names the renamer hands out."""
    helper, local, inner, glob = draw(st.lists(_SHORT, min_size=4, max_size=4, unique=True))
    pasted_head = draw(st.sampled_from(["my", "a", "q"]))
    pasted_tail = draw(st.sampled_from(["Var", "b", "1"]))
    pasted = pasted_head + pasted_tail
    if pasted in (helper, local, inner, glob, f"{glob}2"):
        pasted_head, pasted_tail, pasted = "my", "Var", "myVar"
    use_paste = draw(st.booleans())
    shadow = draw(st.booleans())
    macro = "#define CAT(p, q) p##q\n" if use_paste else "#define CAT(p, q) (p + q)\n"
    declare = f"float CAT({pasted_head}, {pasted_tail}) = 0.25;" if use_paste else ""
    pasted_use = pasted if use_paste else f"CAT({glob}, 0.5)"
    inner_block = f"{{ float {local} = {local} * 2.0; {inner} += {local}; }}" if shadow else ""
    return f"""#version 330 core
{macro}in vec2 v_uv;
uniform float u_gain;
out vec4 f_color;
float {glob} = 0.5;
float {helper}(float {local}) {{ return {local} * u_gain + {glob}; }}
void main() {{
    {declare}
    float {local} = {helper}(v_uv.x);
    float {inner} = {local} + {pasted_use};
    {inner_block}
    vec4 {glob}2 = vec4({inner}, v_uv.y, {local}, 1.0);
    f_color = {glob}2;
}}
"""


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    text=_shaders(),
    targets=st.lists(_SHORT, min_size=3, max_size=3, unique=True),
    release_wide=st.booleans(),
)
def test_generated_shaders_keep_their_meaning(text, targets, release_wide):
    assert _compiles(text) == "", text
    interface = dict(zip(["f_color", "v_uv", "u_gain"], targets, strict=True))
    if release_wide:  # as the release chooses them: clear of every name any shader keeps
        units = glsl_units.parse(strip_comments(text), tokens)
        interface = {
            k: v
            for k, v in glsl_rename.shared_names([units], frozenset(interface)).items()
            if k in interface
        }
    try:
        minified = minify(text, prune=False, shorten_numbers=False, interface=interface)
    except glsl_rename.NameClash as clash:
        assert not release_wide, clash  # the release's own choice never clashes
        return  # a hand-given name the shader keeps: refused, never a different program
    assert _compiles(minified) == "", minified
    _same_meaning(text, minified)


def test_an_interface_name_made_by_a_paste_cannot_be_renamed():
    text = """#version 330 core
#define CAT(a, b) a##b
in vec2 v_uv;
out vec4 CAT(f_, color);
void main() { f_color = vec4(v_uv, 0.0, 1.0); }
"""
    with pytest.raises(glsl_rename.NameClash, match="f_color is made by a ## paste"):
        minify(text, prune=False, shorten_numbers=False, interface={"f_color": "x"})
    units = glsl_units.parse(strip_comments(text), tokens)
    assert "f_color" in glsl_rename.kept_names(units, frozenset({"f_color"}))
