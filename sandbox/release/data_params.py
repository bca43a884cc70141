"""The parameter part of the release's C data: every parameter's id and value, in id order.

Read by the player's `params.c` (`param_value("earth.fraction")`). Values are doubles, so a
float parameter is exactly what the sandbox's Python code reads (float64) and an int parameter
of 32 bits is exact too; bools are 0 or 1.
"""

from __future__ import annotations

from sandbox.export import flat_components
from sandbox.release.c_literal import c_double, c_string
from sandbox.release.part import DataPart


def part(inputs) -> DataPart:
    """`intro_params[]` and `intro_param_count`, sorted by id (the player bisects)."""
    rows = []
    size = 0
    for param in inputs.export.params:  # ExportData keeps params sorted by id
        values = [float(v) for v in flat_components(param.spec, param.value)]
        size += len(param.spec.id) + 1 + 8 * len(values) + 4
        padded = (values + [0.0] * 4)[:4]
        literal = ",".join(c_double(v) for v in padded)
        rows.append(f"  {{{c_string(param.spec.id)}, {len(values)}, {{{literal}}}}},")
    source = (
        "const ParamValue intro_params[] = {\n"
        + "\n".join(rows)
        + f"\n}};\nconst int intro_param_count = {len(rows)};\n"
    )
    return DataPart("params", source, size)
