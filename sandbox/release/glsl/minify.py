"""Shader minifier for the release bundle.

Works on expanded source (`sandbox.gl.source.expand`: includes inlined), or on a single file,
whose `#include` lines are kept. What it does, in order:

1. optionally folds `// @param` uniforms into constants (`uniform float u_f; // @param ...` →
   `const float u_f=.45;`), so the release needs no uniform upload for them;
2. removes `//` and `/* */` comments (a block comment keeps its line breaks, so a directive
   never swallows the next line);
3. drops `#line`, keeps every other preprocessor directive on its own line (a `#define` ends at
   its newline, `#version` stays first), with its white space collapsed; `#define` bodies and
   `#if`/`#elif` expressions are minified like code, a function-like macro's head is kept exact;
4. with `prune`: resolves `#if`/`#ifdef`... with the shader's own defines and drops the inactive
   branches (sandbox/release/glsl/conditionals.py; kept as they are when a condition is beyond
   it), then the functions, constants and macros `main` never reaches (glsl_prune.py);
5. with `rename`: gives the shader's own identifiers the shortest names, the most used first
   (glsl_rename.py; the interface to the player and the other stage keeps its names unless
   `interface` maps them), then checks that the renamed shader preprocesses to the same
   program up to a one-to-one renaming (macros.py expands the macros);
6. joins code tokens with a space only where two tokens would otherwise fuse (`a - -b`, `x+ ++y`,
   `1 .5`, two words);
7. optionally shortens float literals (`0.50` → `.5`, `1.0` → `1.`, `2.0e+05` → `2e5`).

Every step keeps what the program computes: the pictures are pixel-identical
(tests/gl/test_minify_pixels.py).
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from sandbox.core.params import VECTOR_SIZES, ParamSpec, Registry, Value
from sandbox.gl.source import expand
from sandbox.release.glsl import conditionals as glsl_conditionals
from sandbox.release.glsl import prune as glsl_prune
from sandbox.release.glsl import rename as glsl_rename
from sandbox.release.glsl import units as glsl_units
from sandbox.release.snapshot import flat_components

_COMMENT = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)
_TOKEN = re.compile(
    r"""(?P<num>0[xX][0-9a-fA-F]+[uU]?
          |(?:\d+\.\d*|\.\d+)(?:[eE][-+]?\d+)?(?:lf|LF|[fF])?
          |\d+[eE][-+]?\d+(?:lf|LF|[fF])?
          |\d+[uU]?)
      |(?P<id>[A-Za-z_]\w*)
      |(?P<op><<=|>>=|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\^\^|[-+*/%&|^]=|\#\#|\S)""",
    re.X,
)
_FLOAT = re.compile(r"(\d*)\.(\d*)(?:[eE]([-+]?)(\d+))?(lf|LF|[fF])?")
_PARAM_UNIFORM = re.compile(
    r"^(\s*)uniform\s+(?:(?:lowp|mediump|highp)\s+)?(\w+)\s+(\w+)\s*;(?=.*//\s*@param\b)", re.M
)
_WORD_EDGE = re.compile(r"[\w.]")
_WORD_CHAR = re.compile(r"\w")


def tokens(code: str) -> list[str]:
    """The GLSL tokens of `code` (comments already removed); unknown characters are kept as
    one-character tokens so that the compiler, not the minifier, reports them."""
    return [m.group() for m in _TOKEN.finditer(code)]


def shorten_number(token: str) -> str:
    """The shortest spelling of a decimal float literal that the compiler reads as the same
    float (GLSL's unsuffixed literals are 32-bit: `3.14159265359` is `3.1415927`); others
    unchanged."""
    match = _FLOAT.fullmatch(token)
    if match is None or not any(c.isdigit() for c in token):
        return token
    spelt = _decimal_spelling(token)
    suffix = match.group(5) or ""
    if suffix.lower() == "lf":
        return spelt  # a double: every digit counts
    single = np.float32(float(token.rstrip("fF")))
    if not np.isfinite(single):
        return spelt
    shortest = [
        _decimal_spelling(np.format_float_positional(single, unique=True, trim="0") + suffix),
        _decimal_spelling(np.format_float_scientific(single, unique=True, trim="0") + suffix),
    ]
    return min([spelt, *(c for c in shortest if "." in c or "e" in c)], key=len)


def _decimal_spelling(token: str) -> str:
    """`token` with what adds nothing to its decimal value dropped (`0.50` → `.5`)."""
    match = _FLOAT.fullmatch(token)
    if match is None:
        return token
    whole, frac, sign, exponent, suffix = match.groups()
    whole, frac = whole.lstrip("0"), frac.rstrip("0")
    exp = ""
    if exponent is not None and int(exponent) != 0:
        exp = f"e{'-' if sign == '-' else ''}{int(exponent)}"
    if exp and not frac and whole:
        core = whole  # `2e5` is a float literal in GLSL; the point is not needed
    elif not whole and not frac:
        core = "0."
    else:
        core = f"{whole}.{frac}"
    return core + exp + (suffix or "")


def _needs_space(left: str, right: str) -> bool:
    """Whether `left` and `right` written together would lex as something else."""
    if _WORD_CHAR.match(left[-1]) and _WORD_CHAR.match(right[0]):
        return True  # two words or numbers
    if _is_number(left) and _WORD_EDGE.match(right[0]):
        return True  # `1.` then `e5`, `1` then `.5`: anything that could extend a number
    if left[-1] == "/" and right[0] in "/*":
        return True  # would open a comment
    fused = _TOKEN.match(left + right)
    return fused is None or fused.group() != left


def _is_number(token: str) -> bool:
    return token[0].isdigit() or (token[0] == "." and len(token) > 1)


def join_tokens(items: Iterable[str], shorten: bool = True) -> str:
    """Tokens written out with the fewest spaces that keep them apart."""
    out: list[str] = []
    previous = ""
    for token in items:
        if shorten and token[0] in "0123456789.":
            token = shorten_number(token)
        if previous and _needs_space(previous, token):
            out.append(" ")
        out.append(token)
        previous = token
    return "".join(out)


def fold_uniforms(text: str, constants: Mapping[str, str]) -> str:
    """Replace annotated (`// @param`) uniform declarations named in `constants` (uniform name →
    GLSL expression) by constants; other uniforms are left alone."""

    def replace(match: re.Match[str]) -> str:
        indent, glsl_type, name = match.groups()
        if name not in constants:
            return match.group()
        return f"{indent}const {glsl_type} {name} = {constants[name]};"

    return _PARAM_UNIFORM.sub(replace, text)


def minify(
    text: str,
    constants: Mapping[str, str] | None = None,
    shorten_numbers: bool = True,
    prune: bool = True,
    rename: bool = True,
    interface: Mapping[str, str] | None = None,
    names: Mapping[str, str] | None = None,
) -> str:
    """The minified form of shader `text` (see the module docstring); `constants` maps uniform
    names to the GLSL expressions to fold them into, `interface` in/out/uniform names to the
    names both sides of them use instead, `names` identifiers to the names they should have
    where free (shared_names: one spelling of a library in every program). Raises
    glsl_rename.NameClash where `interface` would change what the shader means."""
    text = text.replace("\r\n", "\n").replace("\\\n", "")
    if constants:
        text = fold_uniforms(text, constants)
    units = glsl_units.parse(strip_comments(text), tokens)
    if prune:  # a condition beyond the evaluator: the driver evaluates it, nothing is pruned
        with contextlib.suppress(glsl_conditionals.Unresolved):
            units = glsl_prune.prune(glsl_conditionals.resolve(units))
    if rename:
        renamed = glsl_rename.apply(units, glsl_rename.renaming(units, interface, names))
        glsl_rename.check_same_program(units, renamed)
        units = renamed
    return glsl_units.write(units, lambda code: join_tokens(code, shorten_numbers))


SHADER_SUFFIXES = (".glsl", ".vert", ".frag", ".geom", ".comp", ".tesc", ".tese")


def strip_comments(text: str) -> str:
    """`text` without comments and line continuations (a block comment keeps its line breaks)."""
    text = text.replace("\r\n", "\n").replace("\\\n", "")
    return _COMMENT.sub(lambda m: " " + "\n" * m.group().count("\n"), text)


def shared_names(project_root: Path) -> dict[str, str]:
    """One short name for each identifier of the project's shaders (every file under
    `shaders/`), for `minify(names=...)`: a library included by several programs then reads
    the same in each, and the packer codes its second copy almost for free."""
    shaders = []
    for path in sorted((project_root / "shaders").rglob("*")):
        if path.suffix in SHADER_SUFFIXES and path.is_file():
            text = strip_comments(path.read_text(errors="replace"))
            shaders.append(glsl_units.parse(text, tokens))
    return glsl_rename.shared_names(shaders)


def _origin_path(origin: str, project_root: Path) -> Path | None:
    path_text = origin.rsplit(":", 1)[0] if ":" in origin else origin
    if not path_text:
        return None
    path = Path(path_text)
    if not path.is_absolute():
        for base in (project_root, project_root / "shaders"):
            if (base / path).exists():
                return (base / path).resolve()
        return None
    return path.resolve()


def glsl_float(value: float) -> str:
    """A GLSL float literal with 9 significant digits (enough for a float32) and always a
    decimal point (`2.0`, `1.0e+10`)."""
    text = f"{float(value):.9g}"
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return mantissa + e + exponent


def glsl_literal(spec: ParamSpec, value: Value) -> str:
    """`value` of a parameter of `spec`'s type as a GLSL expression: floats by `glsl_float`,
    ints plain (INT_MIN as an expression: `2147483648` is no int), bools `true`/`false`,
    vectors as constructors; a negative number parenthesised, so `a-X` never reads `a--0.5`."""
    if spec.type == "bool":
        return "true" if value else "false"
    if spec.type in VECTOR_SIZES:
        items = ", ".join(glsl_float(v) for v in flat_components(spec, value))
        return f"vec{VECTOR_SIZES[spec.type]}({items})"
    if spec.type == "int":
        number = int(value)  # type: ignore[arg-type]
        text = "-2147483647 - 1" if number == -(2**31) else str(number)
    else:
        text = glsl_float(value)  # type: ignore[arg-type]
    return f"({text})" if text.startswith("-") else text


def program_constants(
    registry: Registry, files: Iterable[Path], project_root: Path
) -> dict[str, str]:
    """Uniform name → GLSL literal of the current value, for every parameter declared (by its
    `origin`) in one of `files`: the constants `minify` folds for one program."""
    wanted = {Path(f).resolve() for f in files}
    out: dict[str, str] = {}
    for spec in registry:
        if spec.uniform and _origin_path(spec.origin, project_root) in wanted:
            out[spec.uniform] = glsl_literal(spec, registry.values[spec.id])
    return out


def minify_program(
    path: Path,
    project_root: Path,
    registry: Registry | None = None,
    defines: Mapping[str, str] | None = None,
    shorten_numbers: bool = True,
) -> str:
    """Expand the root shader `path` and minify it; with a registry, fold its parameters'
    current values into the program (`program_constants`). Raises ShaderSourceError."""
    source = expand(path, project_root, defines)
    constants = program_constants(registry, source.files, project_root) if registry else None
    return minify(source.text, constants, shorten_numbers)
