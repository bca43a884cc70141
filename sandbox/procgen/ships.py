"""Seeded alien spaceships, built as the thesis builds them (5.4.2): a simplified L-system.

1. Reserve a box with random half-width (x), length (y) and half-height (z).
2. Split it along y, the ship's length axis (nose towards +y), into a random number of parts of
   random lengths; each part is a hull, engine, joint or wing (drawn by weight; never the same
   kind twice in a row, a joint only between two other parts, at least one hull). A thin keel
   runs through all of them so that they read as one craft.
3. Split each part into equal sub-segments of three kinds: the first carries the front cap (a
   nose cone, an engine intake), the middle ones only their side strips, the last the back cap
   (an engine nozzle). Every sub-segment boundary gets a small rib, which shows the segments
   under flat shading.
4. Profiles along each part (width and height against length) are rational Bézier curves: the
   end control points set the taper, the weights of the inner ones the bulge. A hull is a
   Mars Attacks! saucer: its width profile is its round planform, its height a thin lens,
   often ringed by a flat rim and topped by a dome.
5. Only one quarter is generated, the part with x >= 0 and z >= 0; the rest comes from
   mirroring across the planes x = 0 and z = 0. The thesis mirrors "in y and z"; here y is the
   length axis, so the mirrors are the two cross axes x (left-right) and z (top-bottom): the
   ship is symmetric in both, and its nose and tail differ. Every primitive ends exactly on
   the planes it is cut by, so the mirrored pieces close up: the mesh is closed (each edge
   shared by two triangles facing opposite ways), made of several interpenetrating closed
   pieces (a pod and its pylon, a dome and its hull) rather than one boolean union.
6. Flat normals: no vertex is shared between triangles.

Randomness comes from the thesis's LCG (`sandbox.procgen.lcg`), so that a C++ port can rebuild
the same ships from the same seeds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from math import pi, sqrt

import numpy as np

from sandbox.core.errors import ParamError
from sandbox.core.params import ParamSpec
from sandbox.procgen.bezier import bezier
from sandbox.procgen.lcg import Lcg
from sandbox.procgen.loft import Section, loft
from sandbox.procgen.mesh import Mesh, flat_mesh, mirror_triangles

HULL, ENGINE, JOINT, WING, DOME = 0, 1, 2, 3, 4
PART_NAMES = ("hull", "engine", "joint", "wing", "dome")

QUARTER = (0.0, pi / 2)  # on the axis, cut by x = 0 and z = 0
HALF_Z = (0.0, pi)  # off the axis on x, cut by z = 0
HALF_X = (-pi / 2, pi / 2)  # off the axis on z, cut by x = 0
LENGTH_SHARE = (1.6, 1.0, 0.35, 0.8)  # relative length of hull, engine, joint, wing parts


@dataclass(frozen=True)
class ShipSpec:
    """Everything the generator reads: a seed, the ranges it draws from and the kind weights.

    A (low, high) pair is a range a value is drawn from; integer ranges include both ends.
    length/width/height: the box (full length in y, half-extents in x and z); parts: how many
    parts; segments: sub-segments per part; weight_*: relative odds of each part kind;
    bulge: Bézier weight of a profile's inner control points; taper: a profile's end radius
    relative to its peak; rib: widening at sub-segment boundaries; dome_chance: odds of a
    cockpit dome; sides: cross-section steps per quarter turn; rings: rings per sub-segment.
    """

    seed: int = 1
    length: tuple[float, float] = (2.5, 4.0)
    width: tuple[float, float] = (1.0, 1.8)
    height: tuple[float, float] = (0.25, 0.45)
    parts: tuple[int, int] = (3, 6)
    segments: tuple[int, int] = (2, 4)
    weight_hull: float = 3.0
    weight_engine: float = 2.0
    weight_joint: float = 1.5
    weight_wing: float = 2.0
    bulge: tuple[float, float] = (1.0, 4.0)
    taper: tuple[float, float] = (0.08, 0.5)
    rib: tuple[float, float] = (0.0, 0.08)
    dome_chance: float = 0.7
    sides: int = 4
    rings: int = 2

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple) and not value[0] <= value[1]:
                raise ParamError(f"ships.{f.name}: range {value[0]}..{value[1]} is empty")
        if self.parts[0] < 1 or self.segments[0] < 1 or self.sides < 1 or self.rings < 1:
            raise ParamError("ships: parts, segments, sides and rings must be at least 1")
        if min(self.length[0], self.width[0], self.height[0]) <= 0:
            raise ParamError("ships: box sizes must be positive")
        if self.taper[0] <= 0:
            raise ParamError("ships.taper_min must be positive (a zero radius pinches the hull)")
        if self.bulge[0] <= 0:
            raise ParamError("ships.bulge_min must be positive (it is a Bézier weight)")
        weights = self.kind_weights
        if min(weights) < 0 or sum(weights) <= 0:
            raise ParamError("ships: part weights must be >= 0 and not all zero")

    @property
    def kind_weights(self) -> tuple[float, float, float, float]:
        return (self.weight_hull, self.weight_engine, self.weight_joint, self.weight_wing)


def _range_params(name: str, default: tuple[float, float], low: float, high: float, label: str):
    kind = "int" if isinstance(default[0], int) else "float"
    return [
        ParamSpec(f"ships.{name}_{end}", kind, value, low, high, f"{label} ({end})", "bake")
        for end, value in zip(("min", "max"), default, strict=True)
    ]


_DEFAULT = ShipSpec()
_RANGES = {  # spec field → (parameter bounds, label)
    "length": (0.5, 10.0, "Ship length"),
    "width": (0.1, 5.0, "Half-width"),
    "height": (0.05, 3.0, "Half-height"),
    "parts": (1, 12, "Parts"),
    "segments": (1, 8, "Sub-segments per part"),
    "bulge": (0.1, 10.0, "Profile bulge (Bézier weight)"),
    "taper": (0.02, 1.0, "Profile end radius"),
    "rib": (0.0, 0.3, "Rib at segment boundaries"),
}

KINDS = ("hull", "engine", "joint", "wing")

SHIP_PARAMS: list[ParamSpec] = [
    ParamSpec("ships.seed", "int", _DEFAULT.seed, 0, 2**31 - 1, "Seed", "bake"),
    *(
        spec
        for name, (low, high, label) in _RANGES.items()
        for spec in _range_params(name, getattr(_DEFAULT, name), low, high, label)
    ),
    *(
        ParamSpec(f"ships.weight_{k}", "float", getattr(_DEFAULT, f"weight_{k}"), 0.0, 10.0,
                  f"Weight of {k} parts", "bake")
        for k in KINDS
    ),
    ParamSpec("ships.dome_chance", "float", _DEFAULT.dome_chance, 0.0, 1.0, "Dome chance", "bake"),
    ParamSpec("ships.sides", "int", _DEFAULT.sides, 1, 16, "Sides per quarter turn", "bake"),
    ParamSpec("ships.rings", "int", _DEFAULT.rings, 1, 8, "Rings per sub-segment", "bake"),
]  # fmt: skip
_BAKE = {p.name: p for p in SHIP_PARAMS if p.kind == "bake"}


def ship_spec_from_params(values: Mapping[str, object], seed: int | None = None) -> ShipSpec:
    """A ShipSpec from parameter values keyed by short name (`Registry.group("ships")`).

    Values are checked against SHIP_PARAMS (type and bounds, ParamError otherwise); missing
    names keep their defaults and names the generator does not read (colours, shader uniforms)
    are ignored. `seed`, when given, overrides `values["seed"]`: one spec per ship of a fleet.
    """
    read = {name: spec.coerce(values.get(name, spec.default)) for name, spec in _BAKE.items()}
    if seed is not None:
        read["seed"] = _BAKE["seed"].coerce(seed)
    kwargs: dict[str, object] = {}
    for f in fields(ShipSpec):
        if f.name in _RANGES:
            kwargs[f.name] = (read[f"{f.name}_min"], read[f"{f.name}_max"])
        else:
            kwargs[f.name] = read[f.name]
    return ShipSpec(**kwargs)  # type: ignore[arg-type]


@dataclass
class _Quarter:
    """Triangles of the quarter ship as they are made, with their uvs and part ids."""

    triangles: list[np.ndarray]
    uvs: list[np.ndarray]
    parts: list[np.ndarray]

    def add(self, stations: np.ndarray, section: Section, part: int) -> None:
        tri, uv = loft(stations[:, 0], stations[:, 1], stations[:, 2], section)
        self.triangles.append(tri)
        self.uvs.append(uv)
        self.parts.append(np.full(tri.shape[0], part, dtype=np.uint8))


@dataclass(frozen=True)
class _Part:
    kind: int
    front: float  # y of the front end (the larger y)
    length: float
    segments: int


def generate_ship(spec: ShipSpec) -> Mesh:
    """The ship for `spec.seed`: a closed, flat-shaded, mirror-symmetric Mesh with part ids."""
    rng = Lcg(spec.seed)
    width = rng.uniform(*spec.width)
    length = rng.uniform(*spec.length)
    height = rng.uniform(*spec.height)
    quarter = _Quarter([], [], [])
    hulls: list[tuple[_Part, np.ndarray]] = []
    parts = _layout(rng, spec, length)
    _keel(rng, spec, quarter, parts, height)
    for part in parts:
        if part.kind == HULL:
            hulls.append((part, _hull(rng, spec, quarter, part, width, height)))
        elif part.kind == ENGINE:
            _engine(rng, spec, quarter, part, width, height)
        elif part.kind == JOINT:
            _joint(rng, spec, quarter, part, height)
        else:
            _wing(rng, spec, quarter, part, width, height)
    if rng.chance(spec.dome_chance):
        _dome(rng, spec, quarter, *max(hulls, key=lambda h: float(h[1][:, 1].max())))
    return _mirror(quarter)


def _layout(rng: Lcg, spec: ShipSpec, length: float) -> list[_Part]:
    """The parts front to back: kinds by weight, no kind twice in a row, no joint at an end."""
    count = rng.integer(*spec.parts)
    kinds: list[int] = []
    for index in range(count):
        weights = list(spec.kind_weights)
        if index in (0, count - 1):
            weights[JOINT] = 0.0
        if kinds and sum(weights) > weights[kinds[-1]]:
            weights[kinds[-1]] = 0.0  # no kind twice in a row while another can follow
        kinds.append(rng.pick(weights) if sum(weights) > 0 else HULL)
    if HULL not in kinds:
        kinds[count // 2] = HULL
    shares = [rng.uniform(0.7, 1.3) * LENGTH_SHARE[k] for k in kinds]
    scale = length / sum(shares)
    parts, front = [], length / 2
    for kind, share in zip(kinds, shares, strict=True):
        parts.append(_Part(kind, front, share * scale, rng.integer(*spec.segments)))
        front -= share * scale
    return parts


def _keel(rng: Lcg, spec: ShipSpec, quarter: _Quarter, parts: list[_Part], height: float) -> None:
    """A thin spine through all the parts, so that they read as one craft."""
    front = parts[0].front - 0.2 * parts[0].length
    back = parts[-1].front - 0.8 * parts[-1].length
    radius = height * rng.uniform(0.15, 0.3)
    keel = _Part(JOINT, front, front - back, 1)
    flat = np.full(2, radius)
    stations = _capped(_stations(keel, np.array([0.0, 1.0]), flat, flat), 0.5, 0.5)
    quarter.add(stations, Section(0.0, 0.0, *QUARTER, spec.sides), JOINT)


def _profile(rng: Lcg, spec: ShipSpec, t: np.ndarray, inner: float = 1.0) -> np.ndarray:
    """A Bézier profile over t in 0..1, peak 1: tapered ends, bulging inner control points."""
    bulge = rng.uniform(*spec.bulge)
    ends = (rng.uniform(*spec.taper), rng.uniform(*spec.taper))
    curve = bezier([ends[0], inner, 1.0, ends[1]], t, [1.0, bulge, bulge, 1.0])
    return curve / curve.max()


def _sub_segments(rng: Lcg, spec: ShipSpec, part: _Part) -> tuple[np.ndarray, np.ndarray]:
    """Ring positions t (0 front .. 1 back) of the part's equal sub-segments and rib factors.

    The first sub-segment starts at t = 0, each one adds `spec.rings` rings; rings on a
    boundary between two sub-segments are widened by the rib factor.
    """
    rings = spec.rings
    t = np.linspace(0.0, 1.0, part.segments * rings + 1)
    rib = np.ones_like(t)
    rib[rings:-1:rings] += rng.uniform(*spec.rib)
    return t, rib


def _stations(
    part: _Part, t: np.ndarray, rx: np.ndarray, rz: np.ndarray, span: tuple[float, float] = (0, 1)
) -> np.ndarray:
    """(K, 3) stations (y, rx, rz) along the part, or along the slice `span` of it."""
    start, end = span
    y = part.front - part.length * (start + (end - start) * t)
    return np.stack([y, rx, rz], axis=1)


def _cone(ring: np.ndarray, length: float, direction: float) -> np.ndarray:
    """A tip station `length` beyond the ring: +1 in front of a first ring, -1 behind a last."""
    return np.array([[ring[0] + direction * length, 0.0, 0.0]])


def _capped(stations: np.ndarray, front: float, back: float) -> np.ndarray:
    """Stations with nose-cone tips of relative length `front` and `back` (first and last)."""
    head, tail = stations[0], stations[-1]
    return np.concatenate(
        [
            _cone(head, front * sqrt(head[1] * head[2]), 1.0),
            stations,
            _cone(tail, back * sqrt(tail[1] * tail[2]), -1.0),
        ]
    )


def _nozzle(stations: np.ndarray, front: float, inset: float, depth: float) -> np.ndarray:
    """Stations with a cone intake in front and a recessed nozzle at the back."""
    head, tail = stations[0], stations[-1]
    y, rx, rz = tail
    recess = depth * sqrt(rx * rz)
    back = np.array(
        [[y, rx * inset, rz * inset], [y + recess, rx * inset, rz * inset], [y + recess, 0, 0]]
    )
    return np.concatenate([_cone(head, front * sqrt(head[1] * head[2]), 1.0), stations, back])


def _hull(
    rng: Lcg, spec: ShipSpec, quarter: _Quarter, part: _Part, width: float, height: float
) -> np.ndarray:
    """A saucer: a wide, flat lens-shaped disc, sometimes ringed by a thin rim.

    The planform (half-width along the part) is a Bézier profile, nearly round when the box
    is at least half as wide as the part is long; the thickness falls off faster than the
    planform (a lens, thin at the edge) and the diamond-like cross-section gives the disc a
    sharp edge all round. Returns its stations so that a dome can sit on it.
    """
    t, rib = _sub_segments(rng, spec, part)
    half_width = min(width * rng.uniform(0.8, 1.0), part.length * rng.uniform(0.5, 0.6))
    half_height = min(height, half_width * rng.uniform(0.15, 0.3))
    planform = _profile(rng, spec, t)
    rx = half_width * planform * rib
    rz = half_height * planform ** rng.uniform(1.2, 2.0) * rib
    section = Section(0.0, 0.0, *QUARTER, spec.sides, rng.uniform(1.3, 2.0))
    stations = _stations(part, t, rx, rz)
    quarter.add(_capped(stations, rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8)), section, HULL)
    if rng.chance(0.6):
        _rim(rng, spec, quarter, part, planform, half_width, half_height)
    return stations


def _rim(
    rng: Lcg,
    spec: ShipSpec,
    quarter: _Quarter,
    part: _Part,
    planform: np.ndarray,
    half_width: float,
    half_height: float,
) -> None:
    """A thin flange a little wider than the disc all round: the saucer's ring."""
    reach = rng.uniform(0.06, 0.14)  # how far it sticks out, relative to the disc's radius
    grow = 1.0 + reach
    span = (-reach * half_width / part.length, 1.0 + reach * half_width / part.length)
    thickness = half_height * rng.uniform(0.15, 0.3)
    t = np.linspace(0.0, 1.0, planform.shape[0])
    stations = _stations(part, t, grow * half_width * planform, thickness * np.sqrt(planform), span)
    quarter.add(_capped(stations, 0.5, 0.5), Section(0.0, 0.0, *QUARTER, spec.sides, 2.0), JOINT)


def _engine(
    rng: Lcg, spec: ShipSpec, quarter: _Quarter, part: _Part, width: float, height: float
) -> None:
    """Either two pods on pylons around a spine, or one big central engine."""
    t, rib = _sub_segments(rng, spec, part)
    intake, inset, depth = rng.uniform(0.3, 1.2), rng.uniform(0.55, 0.8), rng.uniform(0.2, 0.6)
    if rng.chance(0.35):
        radius = height * rng.uniform(0.6, 1.0)
        profile = _profile(rng, spec, t, inner=0.8) * rib
        stretch = rng.uniform(1.0, 1.8)
        stations = _nozzle(
            _stations(part, t, radius * stretch * profile, radius * profile), intake, inset, depth
        )
        quarter.add(stations, Section(0.0, 0.0, *QUARTER, spec.sides), ENGINE)
        return
    offset = width * rng.uniform(0.3, 0.6)
    radius = min(0.8 * offset, height * rng.uniform(0.5, 0.9))
    profile = _profile(rng, spec, t, inner=0.9) * rib
    pod = _nozzle(_stations(part, t, radius * profile, radius * profile), intake, inset, depth)
    quarter.add(pod, Section(offset, 0.0, *HALF_Z, 2 * spec.sides), ENGINE)
    spine = height * rng.uniform(0.2, 0.4)
    flat = np.ones(2)
    line = np.linspace(0.0, 1.0, 2)
    quarter.add(
        _capped(_stations(part, line, spine * flat, spine * flat), 0.2, 0.2),
        Section(0.0, 0.0, *QUARTER, spec.sides),
        JOINT,
    )
    pylon = _stations(part, line, offset * flat, 0.3 * radius * flat, (0.2, 0.8))
    quarter.add(_capped(pylon, 0.3, 0.3), Section(0.0, 0.0, *QUARTER, 1, 1.0), JOINT)


def _joint(rng: Lcg, spec: ShipSpec, quarter: _Quarter, part: _Part, height: float) -> None:
    """A narrow neck between two parts, pinched in the middle."""
    t, rib = _sub_segments(rng, spec, part)
    radius = height * rng.uniform(0.2, 0.45)
    waist = bezier([1.0, 0.6, 0.6, 1.0], t, [1.0, rng.uniform(*spec.bulge), 1.0, 1.0]) * rib
    stations = _stations(part, t, radius * rng.uniform(0.8, 1.5) * waist, radius * waist)
    section = Section(0.0, 0.0, *QUARTER, spec.sides, rng.uniform(0.5, 1.0))
    quarter.add(_capped(stations, 0.1, 0.1), section, JOINT)


def _wing(
    rng: Lcg, spec: ShipSpec, quarter: _Quarter, part: _Part, width: float, height: float
) -> None:
    """A thin swept wing through the axis, sometimes with fins at its tips."""
    t, rib = _sub_segments(rng, spec, part)
    span = width * rng.uniform(0.85, 1.0)
    thickness = height * rng.uniform(0.06, 0.15)
    plan = bezier(
        [rng.uniform(0.05, 0.3), rng.uniform(0.2, 1.0), 1.0, rng.uniform(0.3, 1.0)],
        t,
        [1.0, rng.uniform(*spec.bulge), rng.uniform(*spec.bulge), 1.0],
    )
    plan /= plan.max()
    stations = _stations(part, t, span * plan * rib, thickness * (0.4 + 0.6 * plan))
    section = Section(0.0, 0.0, *QUARTER, spec.sides, rng.uniform(1.5, 2.5))
    quarter.add(_capped(stations, 0.3, 0.3), section, WING)
    if rng.chance(0.5):
        tip = 0.9 * span * float(np.interp(0.7, t, plan))
        fin_t = np.linspace(0.0, 1.0, 4)
        fin_plan = bezier([0.3, 1.0, 1.0, 0.6], fin_t)
        fin = _stations(
            part,
            fin_t,
            0.6 * thickness * fin_plan,
            height * rng.uniform(0.6, 1.2) * fin_plan,
            (0.45, 0.95),
        )
        quarter.add(_capped(fin, 0.5, 0.5), Section(tip, 0.0, *HALF_Z, 2, 2.0), WING)


def _dome(rng: Lcg, spec: ShipSpec, quarter: _Quarter, part: _Part, hull: np.ndarray) -> None:
    """A cockpit dome on top of the widest hull (and, mirrored in z, under it).

    Its height follows its own radius, not the hull's thickness, so that it stands up as a
    bubble on a flat saucer; its centre sits just under the hull's top so no gap shows.
    """
    peak = int(np.argmax(hull[:, 1]))
    centre_z = 0.8 * hull[peak, 2]
    share = rng.uniform(0.3, 0.5)
    peak_t = (part.front - hull[peak, 0]) / part.length
    start = min(max(peak_t - share / 2, 0.05), 0.95 - share)
    t = np.linspace(0.0, 1.0, max(4, 2 * spec.rings + 1))
    shape = bezier([0.15, 1.0, 1.0, 0.15], t, [1.0, 3.0, 3.0, 1.0])
    radius = hull[peak, 1] * rng.uniform(0.25, 0.45)
    rise = max(hull[peak, 2] * rng.uniform(0.6, 1.0), radius * rng.uniform(0.5, 0.8))
    stations = _stations(part, t, radius * shape, rise * shape, (start, start + share))
    quarter.add(_capped(stations, 0.3, 0.3), Section(0.0, centre_z, *HALF_X, 2 * spec.sides), DOME)


def _mirror(quarter: _Quarter) -> Mesh:
    """The whole ship from its quarter: mirrored across x = 0, then both across z = 0."""
    tri = np.concatenate(quarter.triangles)
    uv = np.concatenate(quarter.uvs)
    part = np.concatenate(quarter.parts)
    half = np.concatenate([tri, mirror_triangles(tri, 0)])
    whole = np.concatenate([half, mirror_triangles(half, 2)]) + 0.0  # no -0.0 on the planes
    return flat_mesh(whole, _mirrored_uvs(uv), np.tile(part, 4))


def _mirrored_uvs(uv: np.ndarray) -> np.ndarray:
    """Uvs follow their corners: a mirrored triangle lists its corners in reverse order."""
    flipped = uv[:, ::-1]
    return np.concatenate([uv, flipped, flipped, uv])
