"""The player's generated files (the kind header and table from sandbox/timeline/kinds/, the
renderer's constants) are what their generators write now: `python -m sandbox.release.c_generated`
rewrites them after a change."""

from sandbox.release import c_generated, c_kinds
from sandbox.timeline.kinds import KINDS, LOCAL_KINDS


def test_the_checked_in_files_are_what_the_generators_write():
    for path, generate in c_generated.FILES.items():
        assert path.read_text() == generate(), (
            f"{path.name} is stale: python -m sandbox.release.c_generated"
        )


def test_every_local_kind_and_property_is_in_the_c_table():
    source = c_kinds.source()
    for kind in LOCAL_KINDS:
        assert f"OBJECT_{kind.name.upper()}" in c_kinds.header()
        for field in kind.c_row:
            assert f'{{OBJECT_{kind.name.upper()}, "{field.name}"' in source
    assert all(k.is_global for k in KINDS.values() if k not in LOCAL_KINDS)


def test_every_kind_channel_has_a_default_and_every_field_a_known_kind():
    for kind in KINDS.values():
        for name, field in kind.fields.items():
            assert field.kind in ("number", "int", "bool", "string", "vec3", "ints", "strings",
                                  "path"), f"{kind.name}.{name}"  # fmt: skip
        if not kind.is_global:
            assert {"opacity"} <= set(kind.channels), kind.name
