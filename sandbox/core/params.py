"""Parameter declarations and their live values.

A parameter has a stable dotted id (`earth.fraction`) that presets, scripts and the panel rely
on; its label may change freely. `kind` says how a change reaches the picture: a `uniform` is
pushed to programs the same frame, a `bake` input marks the textures or meshes reading it dirty.
Parameters come from `// @param` annotations in shaders (see `sandbox.gl.annotations`) and from
Python modules that generate geometry (`ParamSpec` lists next to the generator).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Literal

from sandbox.core.errors import ParamError

ParamType = Literal["float", "int", "bool", "vec2", "vec3", "vec4", "color"]
ParamKind = Literal["uniform", "bake"]
Value = float | int | bool | tuple[float, ...]

# The registry's owner of the parameters declared in Python next to the code that reads them.
SANDBOX_OWNER = "the sandbox's own code"
ID_PATTERN = re.compile(r"^[a-z][a-z0-9_]*(\.[a-z][a-z0-9_]*)+$")
VECTOR_SIZES = {"vec2": 2, "vec3": 3, "vec4": 4, "color": 3}
INT_RANGE = (-(2**31), 2**31 - 1)


@dataclass(frozen=True)
class ParamSpec:
    """What a parameter is: id, type, range, default, label, and how it reaches the picture.

    `uniform` names the GLSL uniform it drives (None for parameters read by Python code).
    `origin` is `path:line` of the declaration, for error messages and the panel's tooltips.
    """

    id: str
    type: ParamType
    default: Value
    min: float | None = None
    max: float | None = None
    label: str = ""
    kind: ParamKind = "uniform"
    uniform: str | None = None
    origin: str = ""
    step: float | None = None

    def __post_init__(self) -> None:
        if not ID_PATTERN.match(self.id):
            raise ParamError(f"parameter id {self.id!r} must look like 'earth.fraction'")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ParamError(f"{self.id}: range {self.min}..{self.max} is empty")
        object.__setattr__(self, "default", self.coerce(self.default))

    @property
    def group(self) -> str:
        """The part before the last dot: the texture or object the parameter belongs to."""
        return self.id.rsplit(".", 1)[0]

    @property
    def name(self) -> str:
        return self.id.rsplit(".", 1)[1]

    @property
    def display_label(self) -> str:
        return self.label or self.name.replace("_", " ").capitalize()

    @property
    def is_seed(self) -> bool:
        return self.type == "int" and (self.name == "seed" or self.name.endswith("_seed"))

    def coerce(self, value: Any) -> Value:
        """Convert `value` to this parameter's type and check its range; raise ParamError."""
        if self.type == "bool":
            if isinstance(value, bool):
                return value
            raise ParamError(f"{self.id}: expected true or false, got {value!r}")
        if self.type in VECTOR_SIZES:
            size = VECTOR_SIZES[self.type]
            if not isinstance(value, (list, tuple)) or len(value) != size:
                raise ParamError(f"{self.id}: expected {size} numbers, got {value!r}")
            items = tuple(self._number(v, float) for v in value)
            for item in items:
                self._check_range(item)
            return items
        if isinstance(value, bool):
            raise ParamError(f"{self.id}: expected a number, got {value!r}")
        if self.type == "int":
            if isinstance(value, float) and not value.is_integer():
                raise ParamError(f"{self.id}: expected a whole number, got {value!r}")
            number: Value = self._number(value, int)
            if not INT_RANGE[0] <= number <= INT_RANGE[1]:  # a GLSL int has 32 bits
                raise ParamError(
                    f"{self.id}: outside the 32-bit int range {INT_RANGE[0]}..{INT_RANGE[1]}"
                )
        else:
            number = self._number(value, float)
        self._check_range(number)
        return number

    def _number(self, value: Any, kind: type) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError(f"{self.id}: expected a number, got {value!r}")
        if value != value or value in (float("inf"), float("-inf")):
            raise ParamError(f"{self.id}: {value!r} is not a finite number")
        try:
            return kind(value)
        except OverflowError:  # an integer too large for a float
            raise ParamError(f"{self.id}: number too large for a float") from None

    def _check_range(self, value: float) -> None:
        low = -float("inf") if self.min is None else self.min
        high = float("inf") if self.max is None else self.max
        if not low <= value <= high:
            raise ParamError(f"{self.id}: {value!r} is outside {self.min}..{self.max}")


@dataclass
class Registry:
    """All declared parameters by id, plus their current values and a revision per id.

    Revisions let consumers (programs, bake cache) see what changed since they last looked
    without callbacks: keep the revision you last saw and compare.
    """

    specs: dict[str, ParamSpec] = field(default_factory=dict)
    values: dict[str, Value] = field(default_factory=dict)
    revisions: dict[str, int] = field(default_factory=dict)
    # Who declared each id ("bake pass earth", "program ship", ...): an id may be claimed by
    # several owners only with the very same declaration (one include read by two programs).
    owners: dict[str, set[str]] = field(default_factory=dict)
    _clock: int = 0

    def declare(self, spec: ParamSpec) -> None:
        """Add or replace a declaration; a value already set is kept when it still fits."""
        old = self.specs.get(spec.id)
        self.specs[spec.id] = spec
        if spec.id in self.values:
            try:
                self.values[spec.id] = spec.coerce(self.values[spec.id])
            except ParamError:
                self.values[spec.id] = spec.default
        else:
            self.values[spec.id] = spec.default
        if old != spec:
            self._bump(spec.id)

    def declare_all(self, specs: Iterable[ParamSpec]) -> None:
        for spec in specs:
            self.declare(spec)

    def remove(self, param_id: str) -> None:
        self.specs.pop(param_id, None)
        self.values.pop(param_id, None)
        self.owners.pop(param_id, None)
        self._bump(param_id)

    def claim(self, owner: str, specs: Iterable[ParamSpec]) -> list[ParamError]:
        """Make `specs` exactly what `owner` declares: declare them, drop the ids it no longer
        declares (removed with their last owner). An id another owner declares differently
        is refused: the error names the declaration at its `path:line`."""
        errors: list[ParamError] = []
        claimed: set[str] = set()
        for spec in specs:
            others = self.owners.get(spec.id, set()) - {owner}
            if others and self.specs.get(spec.id) != spec:
                first = sorted(others)[0]
                existing = self.specs.get(spec.id)
                elsewhere = f" at {existing.origin}" if existing and existing.origin else ""
                errors.append(
                    _located(f"parameter {spec.id} is already declared by {first}{elsewhere}", spec)
                )
                continue
            self.declare(spec)
            self.owners.setdefault(spec.id, set()).add(owner)
            claimed.add(spec.id)
        self.release_owner(owner, keep=claimed)
        return errors

    def owned_by(self, owner: str) -> set[str]:
        """The ids `owner` declares."""
        return {param_id for param_id, who in self.owners.items() if owner in who}

    def release_owner(self, owner: str, keep: set[str] | frozenset[str] = frozenset()) -> None:
        """Forget `owner`'s declarations except `keep`; an id nobody declares any more goes."""
        for param_id in self.owned_by(owner) - keep:
            who = self.owners[param_id]
            who.discard(owner)
            if not who:
                self.remove(param_id)

    def spec(self, param_id: str) -> ParamSpec:
        try:
            return self.specs[param_id]
        except KeyError:
            raise ParamError(f"unknown parameter {param_id!r}") from None

    def get(self, param_id: str) -> Value:
        self.spec(param_id)
        return self.values[param_id]

    def set(self, param_id: str, value: Any) -> bool:
        """Set a value (validated); returns True when it changed."""
        coerced = self.spec(param_id).coerce(value)
        if self.values.get(param_id) == coerced:
            return False
        self.values[param_id] = coerced
        self._bump(param_id)
        return True

    @contextmanager
    def animated(self, values: Mapping[str, Value]) -> Iterator[None]:
        """Within the block, `values` (the keys' values at a frame's time) stand in for the
        ids' tuned values; the tuned values, the revisions and what presets save stay."""
        saved = {param_id: self.values[param_id] for param_id in values if param_id in self.values}
        self.values.update({param_id: values[param_id] for param_id in saved})
        try:
            yield
        finally:
            self.values.update(saved)

    def reset(self, param_id: str) -> bool:
        return self.set(param_id, self.spec(param_id).default)

    def revision(self, param_id: str) -> int:
        return self.revisions.get(param_id, 0)

    def group(self, prefix: str) -> dict[str, Value]:
        """Values of the parameters in group `prefix`, keyed by their short name."""
        return {s.name: self.values[s.id] for s in self.specs.values() if s.group == prefix}

    def groups(self) -> dict[str, list[ParamSpec]]:
        """Specs grouped by texture/object, groups and members sorted by id."""
        out: dict[str, list[ParamSpec]] = {}
        for spec in sorted(self.specs.values(), key=lambda s: s.id):
            out.setdefault(spec.group, []).append(spec)
        return out

    def __iter__(self) -> Iterator[ParamSpec]:
        return iter(sorted(self.specs.values(), key=lambda s: s.id))

    def __len__(self) -> int:
        return len(self.specs)

    def _bump(self, param_id: str) -> None:
        self._clock += 1
        self.revisions[param_id] = self._clock


def _located(message: str, spec: ParamSpec) -> ParamError:
    """A ParamError at the spec's `path:line` origin."""
    path, _, line = spec.origin.rpartition(":")
    if not line.isdigit():
        return ParamError(message, spec.origin)
    return ParamError(message, path, int(line))


def parse_assignment(text: str, registry: Registry) -> tuple[str, Value]:
    """Parse a `--set ID=VALUE` argument against the registry (VALUE as TOML would read it)."""
    if "=" not in text:
        raise ParamError(f"--set {text!r}: expected ID=VALUE")
    param_id, raw = (part.strip() for part in text.split("=", 1))
    spec = registry.spec(param_id)
    value: Any
    if spec.type == "bool":
        lowered = raw.lower()
        if lowered not in ("true", "false", "1", "0", "yes", "no", "on", "off"):
            raise ParamError(f"{param_id}: expected true or false, got {raw!r}")
        value = lowered in ("true", "1", "yes", "on")
    elif spec.type in VECTOR_SIZES:
        try:
            value = [float(v) for v in raw.strip("[]()").split(",")]
        except ValueError:
            raise ParamError(f"{param_id}: expected comma-separated numbers, got {raw!r}") from None
    else:
        try:
            value = int(raw) if spec.type == "int" and "." not in raw else float(raw)
        except ValueError:
            raise ParamError(f"{param_id}: expected a number, got {raw!r}") from None
    return param_id, spec.coerce(value)
