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
4. joins code tokens with a space only where two tokens would otherwise fuse (`a - -b`, `x+ ++y`,
   `1 .5`, two words);
5. optionally shortens float literals (`0.50` → `.5`, `1.0` → `1.`, `2.0e+05` → `2e5`).

Identifiers are never renamed.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from pathlib import Path

from sandbox.export.glsl_defines import glsl_literal
from sandbox.gl.source import expand
from sandbox.params import Registry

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
_DIRECTIVE = re.compile(r"^\s*#\s*(\w*)(.*)$")
_MACRO_HEAD = re.compile(r"\s*(\w+)(\([^)]*\))?")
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
    """The shortest spelling of a decimal float literal with the same value; others unchanged."""
    match = _FLOAT.fullmatch(token)
    if match is None or not any(c.isdigit() for c in token):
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


def _directive(name: str, rest: str, shorten: bool) -> str | None:
    """One minified preprocessor line, or None to drop it."""
    if name == "line":
        return None
    if name == "define":
        head = _MACRO_HEAD.match(rest)
        if head is None:
            return f"#define {' '.join(rest.split())}".rstrip()
        macro = head.group(1) + (re.sub(r"\s+", "", head.group(2)) if head.group(2) else "")
        body = join_tokens(tokens(rest[head.end() :]), shorten)
        return f"#define {macro} {body}".rstrip()
    if name in ("if", "elif"):
        return f"#{name} {join_tokens(tokens(rest), shorten)}"
    return f"#{name} {' '.join(rest.split())}".rstrip()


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
    text: str, constants: Mapping[str, str] | None = None, shorten_numbers: bool = True
) -> str:
    """The minified form of shader `text` (see the module docstring); `constants` maps uniform
    names to the GLSL expressions to fold them into."""
    text = text.replace("\r\n", "\n").replace("\\\n", "")
    if constants:
        text = fold_uniforms(text, constants)
    text = _COMMENT.sub(lambda m: " " + "\n" * m.group().count("\n"), text)
    lines: list[str] = []
    code: list[str] = []
    for line in text.split("\n"):
        directive = _DIRECTIVE.match(line)
        if directive is None:
            code.extend(tokens(line))
            continue
        if code:
            lines.append(join_tokens(code, shorten_numbers))
            code = []
        minified = _directive(directive.group(1), directive.group(2), shorten_numbers)
        if minified is not None:
            lines.append(minified)
    if code:
        lines.append(join_tokens(code, shorten_numbers))
    return "\n".join(lines) + "\n"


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
