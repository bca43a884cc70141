"""Keys: a parameter's value animated on the timeline, as GNU Rocket's tracks are.

A key is an instant event of a scene file whose target is `param:<id>` and whose action is
`key` (docs/keys.md): its time, the parameter's whole value (`params`: 1 number for a float,
int or bool, 2 to 4 for a vector or colour) and how the value goes on to the next key (its
`easing`): Rocket's `step`, `linear`, `smooth` (t²(3−2t)) and `ramp` (t²), or any easing of
`sandbox.timeline.easing`. Between key k and k+1, with p = (t − t_k) / (t_{k+1} − t_k), the value
is mix(v_k, v_{k+1}, ease(p)); before the first key and after the last it holds. Keys of every
scene file build one track per parameter, so a value carries across scene changes.

Pure and GL-free; the C player evaluates the same tables the same way (player/timeline/keys.c).
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from sandbox.core.errors import ParamError, Problem
from sandbox.core.params import VECTOR_SIZES, ParamSpec, Value
from sandbox.timeline.easing import EASINGS, Easing, ease, in_quad, smoothstep

KEY_ACTION = "key"
PARAM_PREFIX = "param:"
STEP = "step"
# Rocket's names, then the project's easings: the formulas Rocket documents are smoothstep's
# and in_quad's, so one function serves both names (and the C player's one switch).
ROCKET_CURVES: dict[str, Easing] = {
    "linear": EASINGS["linear"],
    "smooth": smoothstep,
    "ramp": in_quad,
}
INTERPOLATIONS: tuple[str, ...] = (STEP, *ROCKET_CURVES, *(n for n in EASINGS if n != "linear"))
# Rocket's file format numbers its four interpolations.
ROCKET_NUMBERS: tuple[str, ...] = (STEP, "linear", "smooth", "ramp")


def curve_of(interpolation: str) -> Easing | None:
    """The easing curve of an interpolation name; None for `step` (hold until the next key)."""
    if interpolation == STEP:
        return None
    curve = ROCKET_CURVES.get(interpolation) or EASINGS.get(interpolation)
    if curve is None:
        raise ValueError(f"unknown interpolation {interpolation!r}")
    return curve


def param_of(target: str) -> str | None:
    """The parameter id an event target names (`param:bloom.intensity`), or None."""
    return target[len(PARAM_PREFIX) :] if target.startswith(PARAM_PREFIX) else None


@dataclass(frozen=True)
class Key:
    """One key: absolute time (s), the value's components, and the interpolation onwards."""

    time: float
    value: tuple[float, ...]
    interpolation: str = "linear"
    origin: str = ""  # path:line of its [[events]] table


class KeyTrack:
    """A parameter's keys in time order, evaluated at any t with one bisect."""

    def __init__(self, keys: Iterable[Key]):
        # Stable: keys at one time keep their file order and the last one wins after it.
        self.keys: tuple[Key, ...] = tuple(sorted(keys, key=lambda k: k.time))
        if not self.keys:
            raise ValueError("a key track needs at least one key")
        self._times = [k.time for k in self.keys]
        self._curves = tuple(curve_of(k.interpolation) for k in self.keys)

    def value(self, t: float) -> tuple[float, ...]:
        """The value at absolute time t (held before the first key and after the last)."""
        i = bisect_right(self._times, t) - 1
        if i < 0:
            return self.keys[0].value
        key = self.keys[i]
        curve = self._curves[i]
        if i + 1 == len(self.keys) or curve is None:
            return key.value
        following = self.keys[i + 1]
        e = ease(curve, (t - key.time) / (following.time - key.time))
        return tuple(a * (1.0 - e) + b * e for a, b in zip(key.value, following.value, strict=True))


def key_tracks(keys: Mapping[str, list[Key]]) -> dict[str, KeyTrack]:
    """One track per parameter id that has keys."""
    return {param_id: KeyTrack(found) for param_id, found in keys.items() if found}


def typed_value(spec: ParamSpec, components: tuple[float, ...]) -> Value:
    """A key's components as the parameter's value (a float, int, bool or tuple)."""
    if spec.type == "bool":
        return components[0] != 0.0
    if spec.type == "int":
        return int(components[0])
    if spec.type == "float":
        return components[0]
    return components


def key_problems(tracks: Mapping[str, KeyTrack], specs: Mapping[str, ParamSpec]) -> list[Problem]:
    """What the declarations say against the keys, at each key's `path:line`: a parameter
    nobody declares, a bake parameter (baked once at load, in the intro too: it cannot move),
    a value of the wrong size or out of range, an int or bool key that does not step."""
    problems = []
    for param_id, track in tracks.items():
        spec = specs.get(param_id)
        for key in track.keys:
            message = _key_problem(param_id, spec, key)
            if message:
                path, _, line = key.origin.rpartition(":")
                problems.append(Problem(path, int(line) if line.isdigit() else 0, message))
    return problems


def _key_problem(param_id: str, spec: ParamSpec | None, key: Key) -> str | None:
    if spec is None:
        return f"key: no parameter {param_id} (the shaders' @param lines declare them)"
    if spec.kind == "bake":
        return (
            f"key: {param_id} is a bake parameter: it shapes a texture or mesh baked once "
            "at load (in the intro too), so it cannot move in time"
        )
    size = VECTOR_SIZES.get(spec.type, 1)
    if len(key.value) != size:
        count = len(key.value)
        return f"params: {param_id} is a {spec.type}: a key takes {size} numbers, got {count}"
    if spec.type in ("int", "bool") and key.interpolation != STEP:
        article = "an" if spec.type == "int" else "a"
        return f'easing: {param_id} is {article} {spec.type}: its keys step (write easing = "step")'
    if spec.type == "bool" and key.value[0] not in (0.0, 1.0):
        return f"params: {param_id} is a bool: a key's value is 0 or 1, got {key.value[0]:g}"
    try:
        spec.coerce(typed_value(spec, key.value) if spec.type != "int" else key.value[0])
    except ParamError as exc:
        return f"params: {exc.message}"
    return None
