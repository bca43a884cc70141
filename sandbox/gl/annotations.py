"""`// @param` annotations: parameters declared on the line of the uniform they drive.

Syntax, after a uniform declaration on the same line::

    uniform float u_fraction; // @param earth.fraction 0..1 = 0.45 "Land share"
    uniform int   u_octaves;  // @param 1..10 = 5 "Octaves"
    uniform vec3  u_sea;      // @param = (0.05, 0.15, 0.4) color "Sea colour"

Every part after `@param` is optional and may come in any order:
- an id (`earth.fraction`); without one it is `<namespace>.<uniform name without u_>`, where the
  namespace is the shader file's stem (`textures/earth.glsl` → `earth`);
- a range `min..max`;
- a default `= value` (a number, `true`/`false`, or `(x, y, z)`); without one, `min` or 0;
- a label in double quotes;
- flags: `color` (a vec3 edited with a colour picker), `bake` or `uniform` (how a change
  reaches the picture; files under `shaders/textures/` default to `bake`), `step=0.01`.
The parameter's type comes from the GLSL type: float, int, bool, vec2, vec3, vec4.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from sandbox.core.errors import ParamError
from sandbox.core.params import ID_PATTERN, ParamKind, ParamSpec
from sandbox.gl.source import normalize_newlines

_UNIFORM = re.compile(r"^\s*uniform\s+(?:(?:lowp|mediump|highp)\s+)?(\w+)\s+(\w+)\s*;")
_MARK = re.compile(r"//\s*@param\b(.*)$")
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE = re.compile(rf"(?<!\S)({_NUMBER})\.\.({_NUMBER})(?!\S)")
_DEFAULT = re.compile(rf"=\s*(\([^)]*\)|true|false|{_NUMBER})")
_LABEL = re.compile(r'"([^"]*)"')
_STEP = re.compile(rf"(?<!\S)step=({_NUMBER})(?!\S)")
GLSL_TYPES = {"float": "float", "int": "int", "bool": "bool", "vec2": "vec2", "vec3": "vec3",
              "vec4": "vec4"}  # fmt: skip


def parse_annotations(
    text: str, path: Path | str, namespace: str, default_kind: ParamKind = "uniform"
) -> list[ParamSpec]:
    """Every `@param` declaration in one shader file's text; errors name `path:line`."""
    specs: list[ParamSpec] = []
    seen: dict[str, int] = {}
    # Count lines as source.py and the driver do (splitlines would also split on \f, U+2028).
    for number, line in enumerate(normalize_newlines(text).split("\n"), start=1):
        mark = _MARK.search(line)
        if not mark:
            continue
        try:
            spec = _parse_line(line, mark.group(1), namespace, default_kind, f"{path}:{number}")
        except ParamError as exc:
            raise ParamError(exc.message, path, number, line.strip()) from None
        if spec.id in seen:
            raise ParamError(
                f"parameter {spec.id} is declared twice (first on line {seen[spec.id]})",
                path,
                number,
                line.strip(),
            )
        seen[spec.id] = number
        specs.append(spec)
    return specs


def _parse_line(
    line: str, rest: str, namespace: str, default_kind: ParamKind, origin: str
) -> ParamSpec:
    uniform = _UNIFORM.match(line)
    if not uniform:
        raise ParamError("@param must follow a uniform declaration on the same line")
    glsl_type, name = uniform.groups()
    if glsl_type not in GLSL_TYPES:
        raise ParamError(f"@param on a {glsl_type} uniform: supported types are {list(GLSL_TYPES)}")

    label = ""
    if found := _LABEL.search(rest):
        label = found.group(1)
        rest = rest[: found.start()] + rest[found.end() :]
    low = high = None
    if found := _RANGE.search(rest):
        low, high = float(found.group(1)), float(found.group(2))
        if not (math.isfinite(low) and math.isfinite(high)):
            raise ParamError(f"@param: range {found.group(0)} is not finite")
        rest = rest[: found.start()] + rest[found.end() :]
    step = None
    if found := _STEP.search(rest):
        step = float(found.group(1))
        rest = rest[: found.start()] + rest[found.end() :]
    raw_default = None
    if found := _DEFAULT.search(rest):
        raw_default = found.group(1)
        rest = rest[: found.start()] + rest[found.end() :]

    param_id = None
    kind = default_kind
    is_color = False
    for word in rest.split():
        if word in ("bake", "uniform"):
            kind = word  # type: ignore[assignment]
        elif word == "color":
            is_color = True
        elif ID_PATTERN.match(word) and param_id is None:
            param_id = word
        else:
            raise ParamError(f"@param: cannot read {word!r}")

    param_type = GLSL_TYPES[glsl_type]
    if is_color:
        if param_type != "vec3":
            raise ParamError("@param color needs a vec3 uniform")
        param_type = "color"
        low = 0.0 if low is None else low
        high = 1.0 if high is None else high
    short = name[2:] if name.startswith("u_") else name
    param_id = param_id or f"{namespace}.{short.lower()}"
    default = _default_value(raw_default, param_type, low)
    return ParamSpec(
        id=param_id,
        type=param_type,  # type: ignore[arg-type]
        default=default,
        min=low,
        max=high,
        label=label,
        kind=kind,
        uniform=name,
        origin=origin,
        step=step,
    )


def _default_value(raw: str | None, param_type: str, low: float | None) -> object:
    if raw is None:
        if param_type == "bool":
            return False
        base = low if low is not None else 0.0
        size = {"vec2": 2, "vec3": 3, "vec4": 4, "color": 3}.get(param_type)
        if size:
            return tuple([base] * size)
        return int(base) if param_type == "int" else base
    if raw in ("true", "false"):
        return raw == "true"
    if raw.startswith("("):
        try:
            return tuple(float(v) for v in raw.strip("()").split(","))
        except ValueError:
            raise ParamError(f"@param: cannot read default {raw!r}") from None
    number = float(raw)
    return int(number) if param_type == "int" and number.is_integer() else number
