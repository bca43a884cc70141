"""Short names for a shader's own identifiers: functions, their parameters and locals, global
constants and variables, structs, macros and macro parameters, the most used first (a, b, ...).

One name for one identifier everywhere in the shader (a bijection), so scopes, overloads and
shadowing mean what they meant. What keeps its name: GLSL's own (sandbox/release/glsl/names.py),
`main`, every name a top-level in/out/uniform/attribute/varying/buffer declaration mentions
(the interface the player and the other stage look up by name), unless `fixed` names it
with the new name both sides agreed on, and every name that appears after a `.` (struct
members and swizzles share that namespace). A shader that pastes tokens (`##`) keeps all its
names, and the names its macros make (sandbox/release/glsl/macros.py) count as its own.

An interface name is renamed as the release agreed for every shader (`fixed`); where the new
name spells one this shader keeps, no renaming can keep its meaning, and NameClash says so
(the release's own choice, `shared_names`, keeps clear of every kept name of every shader).
Whatever the renaming, the renamed shader is checked to preprocess to the same program up to
a one-to-one renaming of identifiers (`check_same_program`)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence

from sandbox.release.glsl import macros as glsl_macros
from sandbox.release.glsl.names import is_reserved, short_names
from sandbox.release.glsl.prune import INTERFACE
from sandbox.release.glsl.units import Directive, Unit, identifiers


class NameClash(ValueError):
    """A renaming that would change what a shader means."""


def renaming(
    units: Sequence[Unit],
    fixed: Mapping[str, str] | None = None,
    preferred: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """Old name → new name for the renamable identifiers of `units`. `fixed` (interface names
    and the names chosen for them) is taken as given; `preferred` gives the name an identifier
    has in the release's other shaders (shared_names), taken where this shader leaves it free,
    so that the code of one library reads the same in every program; the rest get the
    shortest names left, the most used first.

    A new name never spells what stays in the shader outside member position (a kept name, or
    a member's name used as an identifier too); a member's name is free for anything but a
    macro or a macro's parameter, which the preprocessor would substitute after a `.` too."""
    fixed = dict(fixed or {})
    code = [u for u in units if isinstance(u, str)]
    present = set(identifiers(units))
    if "##" in code or glsl_macros.pastes(units):
        out = {old: new for old, new in fixed.items() if old in present}
        _refuse_clashes(out, kept_names(units) - set(out), "which this shader pastes or keeps")
        made: set[str] = set()
        glsl_macros.expand(units, made)
        for old in sorted(made & set(fixed)):
            raise NameClash(f"{old} is made by a ## paste, so it cannot be renamed to {fixed[old]}")
        return out
    members = _members(_all_tokens(units))
    keep = {"main"} | _interface(code) | {n for n in present if is_reserved(n)}
    keep -= set(fixed)  # an interface name that gets renamed frees its old spelling
    renamable = present - keep - members - set(fixed)
    stays = {t for t in _identifier_tokens(units) if t not in renamable and t not in fixed}
    macros = {n for u in units if isinstance(u, Directive) for n in (u.macro, *(u.params or []))}
    counts = Counter(n for n in _identifier_tokens(units) if n in renamable)
    out = {old: new for old, new in fixed.items() if old in present}
    _refuse_clashes(out, stays, "which this shader keeps")
    taken = stays | set(out.values())

    def free(old: str, new: str) -> bool:
        return new not in taken and not (old in macros and new in members)

    order = sorted(counts, key=lambda name: (-counts[name], name))
    for old in order:
        new = (preferred or {}).get(old)
        if new is not None and free(old, new):
            out[old] = new
            taken.add(new)
    for old in order:
        if old not in out:
            out[old] = next(new for new in short_names(taken) if free(old, new))
            taken.add(out[old])
    return out


def _refuse_clashes(out: Mapping[str, str], stays: set[str], why: str) -> None:
    for old, new in sorted(out.items()):
        if new != old and new in stays:
            raise NameClash(f"{old} would be renamed to {new}, a name {why}")


def kept_names(units: Sequence[Unit], renamed: frozenset[str] = frozenset()) -> set[str]:
    """The names `units` keep outside member position whatever the renaming: GLSL's own,
    `main`, the interface but the `renamed` part of it, the names also used as members, and
    in a shader that pastes tokens every name, those its macros make included."""
    present = set(identifiers(units))
    if glsl_macros.pastes(units) or "##" in units:
        pasted: set[str] = set()
        made = {t for t in glsl_macros.expand(units, pasted) if _is_identifier(t)}
        return (present | made) - ((renamed & present) - pasted)  # a pasted name cannot change
    code = [u for u in units if isinstance(u, str)]
    keep = {"main"} | (_interface(code) - renamed) | {n for n in present if is_reserved(n)}
    return keep | (_members(_all_tokens(units)) & set(_identifier_tokens(units)))


def check_same_program(before: Sequence[Unit], after: Sequence[Unit]) -> None:
    """NameClash unless `after` preprocesses to the program `before` does, up to a one-to-one
    renaming of identifiers that leaves GLSL's own names alone."""
    old_tokens, new_tokens = glsl_macros.expand(before), glsl_macros.expand(after)
    if len(old_tokens) != len(new_tokens):
        raise NameClash("renaming changed how the shader's macros expand")
    forward: dict[str, str] = {}
    backward: dict[str, str] = {}
    previous = ""
    for old, new in zip(old_tokens, new_tokens, strict=True):
        member, previous = previous == ".", old
        if old == new and (member or not _is_identifier(old)):
            continue  # a member's name lives apart from the identifiers and is never renamed
        if not (_is_identifier(old) and _is_identifier(new)) or (is_reserved(old) and old != new):
            raise NameClash(f"renaming turned {old} into {new}")
        if forward.setdefault(old, new) != new:
            raise NameClash(f"renaming made {old} both {forward[old]} and {new}")
        if backward.setdefault(new, old) != old:
            raise NameClash(f"renaming gave {backward[new]} and {old} one spelling ({new})")


def _all_tokens(units: Sequence[Unit]) -> list[str]:
    """Code tokens and directive bodies, each body on its own (a `.` never joins across)."""
    out: list[str] = []
    for unit in units:
        out += [unit] if isinstance(unit, str) else [";", *unit.body, ";"]
    return out


def _identifier_tokens(units: Sequence[Unit]) -> list[str]:
    """The identifiers of `units` outside member position (not right after a `.`)."""
    out: list[str] = []
    previous = ""
    for unit in units:
        if isinstance(unit, str):
            if previous != "." and _is_identifier(unit):
                out.append(unit)
            previous = unit
            continue
        body = unit.body
        out += [n for n in (unit.macro, *(unit.params or [])) if n]
        out += [
            t for i, t in enumerate(body) if _is_identifier(t) and not (i and body[i - 1] == ".")
        ]
    return out


def _is_identifier(token: str) -> bool:
    return token[0].isalpha() or token[0] == "_"


def shared_names(
    shaders: Sequence[Sequence[Unit]], interface: frozenset[str] = frozenset()
) -> dict[str, str]:
    """Preferred short names for every identifier of `shaders` (each as its units), and for the
    `interface` names that may be renamed too, the most used first, clear of every name any of
    them keeps."""
    counts: Counter[str] = Counter()
    keep: set[str] = {"main"}
    members: set[str] = set()
    for units in shaders:
        code = [u for u in units if isinstance(u, str)]
        keep |= kept_names(units, interface)
        members |= _members(code)
        counts.update(identifiers(units))
    keep |= {name for name in counts if is_reserved(name)}
    names = short_names(keep)
    order = sorted((n for n in counts if n not in keep | members), key=lambda n: (-counts[n], n))
    return {old: next(names) for old in order}


def apply(units: Sequence[Unit], mapping: Mapping[str, str]) -> list[Unit]:
    """`units` with every identifier renamed by `mapping` (tokens after a `.` left alone)."""
    out: list[Unit] = []
    previous = ""
    for unit in units:
        if isinstance(unit, str):
            out.append(unit if previous == "." else mapping.get(unit, unit))
            previous = unit
            continue
        out.append(
            Directive(
                unit.name,
                mapping.get(unit.macro, unit.macro),
                None if unit.params is None else [mapping.get(p, p) for p in unit.params],
                _rename_tokens(unit.body, mapping),
                unit.raw,
            )
        )
    return out


def _rename_tokens(tokens: Sequence[str], mapping: Mapping[str, str]) -> list[str]:
    out = []
    for i, token in enumerate(tokens):
        out.append(token if i and tokens[i - 1] == "." else mapping.get(token, token))
    return out


def _members(code: Sequence[str]) -> set[str]:
    return {code[i + 1] for i, token in enumerate(code[:-1]) if token == "."}


def interface_names(units: Sequence[Unit]) -> set[str]:
    """The names of `units`' interface: what its top-level in/out/uniform/... declarations
    mention, GLSL's own names aside."""
    code = [u for u in units if isinstance(u, str)]
    return {n for n in _interface(code) if not is_reserved(n)}


def _interface(code: Sequence[str]) -> set[str]:
    """Every identifier of the top-level statements that begin with an interface qualifier."""
    found: set[str] = set()
    depth, start = 0, True
    in_statement = False
    for token in code:
        if start and depth == 0:
            in_statement = token in INTERFACE
            start = False
        if in_statement and (token[0].isalpha() or token[0] == "_"):
            found.add(token)
        if token in "({[":
            depth += 1
        elif token in ")}]":
            depth -= 1
        if depth == 0 and token == ";":
            start, in_statement = True, False
        elif depth == 0 and token == "}" and not in_statement:
            start = True  # after a function's body; an interface block goes on to its `;`
    return found
