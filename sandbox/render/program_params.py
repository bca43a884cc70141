"""`@param` lines in object programs: a parameter declared in any shader a program reads.

Every file of a program slot (its stages and each file they include) is read for `// @param`
lines (syntax: sandbox/gl/annotations.py). A file's ids default to the namespace of its stem
(`objects/ship.frag` → `ship.<uniform>`). The registry holds them under the owner
`program <slot>`, so a file read by several programs (an include, a caster variant) declares
each parameter once. They are re-read whenever the slot swaps in a new program: a failed save
keeps the parameters of the program still drawing.

Each time a program is used its parameters' values are written to its uniforms. A `@param`
that cannot be honoured is a problem at its `path:line`:
- `bake`: an object program has nothing to re-bake;
- on a uniform the renderer writes itself (a standard uniform, or one its draw code sets,
  listed when the slot is added): the renderer would overwrite the value every draw;
- an id that another file, pass or the sandbox's own code declares differently.
A uniform the compiler removed from every program that reads its file is a warning: its
slider would do nothing.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import moderngl

from sandbox.core.errors import ParamError, Problem, SandboxError
from sandbox.core.params import ParamSpec, Registry
from sandbox.gl.annotations import parse_annotations
from sandbox.gl.programs import ProgramSlot

# What the renderer gives every object program (docs/shader-objects.md lists them): a
# `@param` on any of these is refused.
STANDARD_UNIFORMS = frozenset(
    {
        "u_time", "u_model", "u_view", "u_proj", "u_camera_pos", "u_light_dir",
        "u_light_color", "u_ambient_light", "u_resolution", "u_beat", "u_bar", "u_channel",
        "u_opacity", "u_count", "u_seed", "u_near", "u_far", "u_scene", "u_depth",
        "u_shadow_map", "u_shadow_matrix", "u_shadow_texel", "u_shadow_bias",
        "u_shadow_softness", "u_shadow_strength",
        "iTime", "iTimeDelta", "iFrame", "iResolution", "iMouse",
        "iChannel0", "iChannel1", "iChannel2", "iChannel3", "iChannelResolution",
    }
)  # fmt: skip
TEXTURE_PREFIX = "u_tex_"  # samplers bound to the baked texture of that name


def owner_of(slot: ProgramSlot) -> str:
    """How the registry names the owner of a slot's parameters."""
    return f"program {slot.name}"


def read_params(files: Iterable[Path]) -> tuple[list[ParamSpec], list[SandboxError]]:
    """Every `@param` of `files` (uniform parameters, namespace = file stem), and the errors."""
    specs: list[ParamSpec] = []
    errors: list[SandboxError] = []
    for path in sorted(files):
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            continue  # the compile that read it reports this
        try:
            specs += parse_annotations(text, path, path.name.split(".")[0], "uniform")
        except ParamError as exc:
            errors.append(exc)
    return specs, errors


class ProgramParams:
    """The `@param` declarations of every object program, and writing them at use."""

    def __init__(self, registry: Registry):
        self.registry = registry
        self._specs: dict[str, tuple[ParamSpec, ...]] = {}  # slot → honoured specs
        self._errors: dict[str, list[Problem]] = {}

    def sync(self, slot: ProgramSlot, renderer_sets: frozenset[str]) -> None:
        """Re-read `slot`'s files (those of the program it draws with) into the registry."""
        specs, errors = read_params(slot.built_files)
        problems = [e.problem for e in errors]
        honoured = []
        for spec in specs:
            path, _, line = spec.origin.rpartition(":")
            where = (path, int(line) if line.isdigit() else 0)
            if spec.kind == "bake":
                problems.append(Problem(*where, f"@param {spec.id}: an object program has "
                                        "nothing to re-bake; leave out `bake`"))  # fmt: skip
            elif spec.uniform in STANDARD_UNIFORMS or spec.uniform.startswith(TEXTURE_PREFIX):
                problems.append(Problem(*where, f"@param {spec.id}: {spec.uniform} is a "
                                        "standard uniform the renderer sets at every draw; "
                                        "use another name"))  # fmt: skip
            elif spec.uniform in renderer_sets:
                problems.append(Problem(*where, f"@param {spec.id}: the renderer's draw code "
                                        f"writes {spec.uniform} itself, which would overwrite "
                                        "the value; use another uniform"))  # fmt: skip
            else:
                honoured.append(spec)
        problems += [e.problem for e in self.registry.claim(owner_of(slot), honoured)]
        owned = self.registry.owned_by(owner_of(slot))
        self._specs[slot.name] = tuple(s for s in honoured if s.id in owned)
        self._errors[slot.name] = list(dict.fromkeys(problems))

    def knows(self, slot_name: str) -> bool:
        """Whether the slot's files were read yet."""
        return slot_name in self._specs

    def specs(self, slot_name: str) -> tuple[ParamSpec, ...]:
        """The parameters slot `slot_name` honours, in file order."""
        return self._specs.get(slot_name, ())

    def write(self, slot_name: str, program: moderngl.Program) -> None:
        """Write the slot's parameter values into `program`'s uniforms."""
        values = self.registry.values
        for spec in self._specs.get(slot_name, ()):
            member = program.get(spec.uniform, None)
            if isinstance(member, moderngl.Uniform):
                member.value = values[spec.id]

    def problems(self, slot_name: str) -> list[Problem]:
        return self._errors.get(slot_name, [])

    def unused(self, slots: Iterable[ProgramSlot]) -> list[Problem]:
        """Warnings for parameters whose uniform no program reading their file kept."""
        kept: dict[str, bool] = {}
        origin: dict[str, str] = {}
        for slot in slots:
            program = slot.program
            for spec in self._specs.get(slot.name, ()):
                origin[spec.id] = spec.origin
                active = program is not None and program.get(spec.uniform, None) is not None
                kept[spec.id] = kept.get(spec.id, False) or active
        warnings = []
        for param_id, active in kept.items():
            if not active:
                path, _, line = origin[param_id].rpartition(":")
                warnings.append(Problem(path, int(line) if line.isdigit() else 0,
                                        f"@param {param_id}: the compiler removed its uniform "
                                        "(unused), so changing it does nothing"))  # fmt: skip
        return warnings

    def forget(self, slot: ProgramSlot) -> None:
        self.registry.release_owner(owner_of(slot))
        self._specs.pop(slot.name, None)
        self._errors.pop(slot.name, None)
