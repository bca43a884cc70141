"""The parameter part of the release's C data: every parameter's value, found by the hash of its
id, so the release carries no id strings.

Read by the player's `core/params.c` (`param("earth.fraction")` hashes the id it is given, with the
same hash as `id_hash` here, and walks the sorted hashes, stored as the steps between them:
smaller numbers, which pack to 303 bytes where the hashes took 415). The hashes are 16
bits, salted so that no two of this build's ids share one (`salt_for`); the checked build
(`-DINTRO_CHECKED`, the one the tests run) also carries the ids and checks each lookup found
the id it was asked for, so an id the data lacks but whose hash it has cannot go unnoticed.
Values are doubles, so a float parameter is exactly what the sandbox's Python code reads
(float64) and an int parameter of 32 bits is exact too; bools are 0 or 1; four per parameter,
unused ones 0.
"""

from __future__ import annotations

from collections.abc import Sequence

from sandbox.core.errors import SandboxError
from sandbox.release.c_literal import c_double, c_string
from sandbox.release.part import DataPart
from sandbox.release.snapshot import ExportParam, flat_components

FNV_OFFSET, FNV_PRIME = 0x811C9DC5, 0x01000193
MAX_SALT = 1 << 16


def id_hash(parameter_id: str, salt: int) -> int:
    """The 16-bit hash of `parameter_id` core/params.c computes: FNV-1a over its bytes from a salted
    basis, the high and low halves folded."""
    h = (FNV_OFFSET ^ salt) & 0xFFFFFFFF
    for byte in parameter_id.encode():
        h = ((h ^ byte) * FNV_PRIME) & 0xFFFFFFFF
    return (h >> 16 ^ h) & 0xFFFF


def salt_for(ids: Sequence[str]) -> int:
    """The first salt under which the 16-bit hashes of `ids` are all different."""
    for salt in range(MAX_SALT):
        if len({id_hash(i, salt) for i in ids}) == len(ids):
            return salt
    raise SandboxError(f"no salt gives {len(ids)} parameter ids distinct 16-bit hashes")


def param_order(params: Sequence[ExportParam]) -> tuple[int, list[ExportParam]]:
    """The salt and the parameters in the order of `intro_params[]` (their sorted hashes):
    the timeline's keys name a parameter by its place there."""
    salt = salt_for([p.spec.id for p in params])
    return salt, sorted(params, key=lambda p: id_hash(p.spec.id, salt))


def part(inputs) -> DataPart:
    """`intro_param_salt`, `intro_param_steps[]` (the sorted hashes, each as its step from the
    one before, the first from 0), `intro_params[]` in their order
    (writable: the timeline's keys write the animated ones each frame, timeline/keys.c),
    `intro_param_count`, and under INTRO_CHECKED `intro_param_ids[]`."""
    salt, rows = param_order(inputs.export.params)
    values, size = [], 0
    for param in rows:
        components = [float(v) for v in flat_components(param.spec, param.value)]
        padded = (components + [0.0] * 4)[:4]
        values.append("{{" + ",".join(c_double(v) for v in padded) + "}}")
        size += 2 + 8 * 4
    hashes = [id_hash(p.spec.id, salt) for p in rows]
    steps = ",".join(str(h - before) for h, before in zip(hashes, [0, *hashes[:-1]], strict=True))
    ids = ",".join(c_string(p.spec.id) for p in rows)
    source = (
        f"const unsigned intro_param_salt = {salt}u;\n"
        f"const unsigned short intro_param_steps[] = {{{steps}}};\n"
        f"ParamValue intro_params[] = {{\n  " + ",\n  ".join(values) + "\n};\n"
        f"const int intro_param_count = {len(rows)};\n"
        f"#ifdef INTRO_CHECKED\nconst char *const intro_param_ids[] = {{{ids}}};\n#endif\n"
    )
    return DataPart("params", source, size)
