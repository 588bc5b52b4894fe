"""The offshore oil-platform scenario: a seeded generator, the bundled presets, variants.

Layout
------
Coordinates are metres, derived distances are Euclidean (no distance table).
The start area lies at the origin: the ASV's start, the AUV start slots on a
grid east of it and two destination points west of it.  The transmission
centre (TC) lies :data:`TC_DISTANCE` metres north of the start.  Region
centres sit on rings around the TC, ring ``j`` at radius ``j * spacing``,
within the 280 degree sector that faces away from the start area (the 80
degree gap holds the start area); ring 1 holds 5 regions, ring 2 ten and ring
3 fifteen, adjacent centres at least ``spacing`` apart, filled from north
outwards, so regions never overlap, up to :data:`MAX_REGIONS`.  The presets
use a spacing of 170 m, which puts their three regions 300-370 m from the
start (the TC 200 m), the uniform family (the Fig. 4 sweep) 100 m.

Each region has a docking point (r-point) 10 m from its centre towards the TC
and two oil rigs 32 m (uniform family: 22 m; more for rigs of over 10 points)
either side of it.  A rig's
observation points lie on a circle of radius ``6 + 1.2 n`` m around the rig
(``n`` points), each at its own waypoint; extra rig waypoints without an
observation point lie at the rig's centre (further ones half-way out).  The
seed jitters region centres (+-5 m), docks (+-2 m), rigs (+-3 m) and the
points on a rig (rotation, +-1 m), and picks which observation points carry
which goals.

Naming
------
Waypoints are numbered in this fixed order, ``K`` being the number of
regions:

* ``wp0``: the ASV's start;
* ``wp1`` - ``wp3``: the AUV start slots (always present, used or not);
* ``wp4``, ``wp5``: the destination points;
* ``wp6`` - ``wp(5+K)``: the docking points, region by region;
* ``wp(6+K)``: the transmission centre;
* then region by region, rig by rig: the rig's observation waypoints, then
  its extra waypoints;
* then the start slots of a fourth and further AUVs.

Observation points ``ob_1``, ``ob_2``, ... follow their waypoints' order; AUV
``i`` is ``rexrov<i>`` with sensors ``rexrov<i>_camera`` and
``rexrov<i>_perception`` and starts at slot ``i``; the ASV is ``wamv1``.
Region waypoints (docks, rig waypoints) carry ``Waypoint.region`` = 1 .. K.

Presets
-------
``problem_1`` .. ``problem_6`` reproduce Table 1 of the paper with three
regions (six rigs).  Object instances are the platform objects
(:attr:`~cpfleet.mission.Mission.platform_object_count`: waypoints,
observation points, the ASV), the same for 1, 2 or 3 AUVs: 10 fixed waypoints
and the ASV, 2 per observation point, 1 per extra rig waypoint.  Goals are one
per PDDL goal literal, one ``data`` goal at the TC included.

========= ================= ===== ===== ======= ======= ===== ====== ====== ====
preset    points per rig    extra objs  explore image   sample target data   goals
========= ================= ===== ===== ======= ======= ===== ====== ====== ====
problem_1 5 5 5 5 5 5       0     71    20      12      10    5      1      48
problem_2 6 6 6 5 5 5       1     78    22      15      14    8      1      60
problem_3 8 8 7 7 7 7       0     99    26      18      17    10     1      72
problem_4 8 8 8 8 8 8       1     108   32      22      21    14     1      90
problem_5 9 9 9 9 9 9       0     119   34      24      22    15     1      96
problem_6 10 10 10 10 9 9   0     127   36      25      24    16     1      102
demo      2 2 2 2 (2 reg.)  0     26    4       5       2     2      1      14
========= ================= ===== ===== ======= ======= ===== ====== ====== ====

The goals of each kind are spread evenly over the regions (the seed chooses
the points inside a region).  Every observation point has
``image_data = sample_data = 1``, and each problem has at least as many image
and target goals as an AUV's image capacity, so the ``data`` goal can be met
by an AUV that fills its store.  ``demo`` (two regions, two AUVs) is small
enough to solve in seconds.

The uniform family (``generate(None, ...)``, :func:`sweep_mission`) gives
every region the same tasks: two rigs of two observation points, with goals
explore + image, image + sample, explore + image + target and image + sample
(9 goals, 5 image units per region), plus the ``data`` goal.

Variants and refuelling
-----------------------
:data:`VARIANTS` are the settings of the paper's Table 3 (``consumption-0.5``,
``capacity-3``, ``speed-0.2``) applied to every AUV;
:func:`with_static_refuelling` gives the "non-dynamic" refuelling of Table 2
(one docking point at the TC).

Run ``python -m cpfleet.scenarios [DIR]`` to regenerate the bundled preset
files (default: the bundled ``models`` folder).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from cpfleet.exceptions import CpfleetInputError
from cpfleet.jsonio import mission_to_json, read_mission
from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.resources import models_dir

__all__ = [
    "DEFAULT_PRESET",
    "MAX_REGIONS",
    "MAX_ROBOTS",
    "PROBLEM_SPECS",
    "TABLE1",
    "VARIANTS",
    "ProblemSpec",
    "apply_variant",
    "build_preset",
    "first_auvs",
    "generate",
    "load_preset",
    "preset_names",
    "reach_violations",
    "region_count",
    "sweep_mission",
    "variant_names",
    "with_static_refuelling",
    "write_presets",
]

#: Largest number of regions the layout places without overlap.
MAX_REGIONS = 30

#: Largest fleet the generator equips with start slots.
MAX_ROBOTS = 30

#: Start slots that every generated mission has (``wp1`` - ``wp3``).
FIXED_START_SLOTS = 3

#: Distance in metres from the start area (origin) north to the transmission centre.
TC_DISTANCE = 200.0

#: The preset that missions default to.
DEFAULT_PRESET = "demo"

#: The paper's Table 1: ``{preset: (object instances, goals)}``.
TABLE1: Mapping[str, tuple[int, int]] = MappingProxyType(
    {
        "problem_1": (71, 48),
        "problem_2": (78, 60),
        "problem_3": (99, 72),
        "problem_4": (108, 90),
        "problem_5": (119, 96),
        "problem_6": (127, 102),
    }
)

_PRESET_SPACING = 170.0
_UNIFORM_SPACING = 100.0
_SECTOR_DEG = 280.0  # the sector of the rings that holds regions, centred on north
_DOCK_OFFSET = 10.0
_RIG_OFFSET_PRESET = 32.0
_RIG_OFFSET_UNIFORM = 22.0
_RIG_GAP = 13.0  # least clearance between a rig's circle and the region centre
_REGION_JITTER = 5.0
_DOCK_JITTER = 2.0
_RIG_JITTER = 3.0
_POINT_JITTER = 1.0
_SLOT_COLUMNS = 6
_SLOT_SPACING = 8.0
_DESTINATIONS = ((-15.0, 8.0), (-15.0, -8.0))
_COORD_DECIMALS = 2

_ASV_NAME = "wamv1"
_AUV_SPEED = 0.33
_AUV_ENERGY = 100.0
_AUV_CONSUMPTION = 0.1
_AUV_RECHARGE = 0.2
_AUV_CAPACITY = 5
_ASV_SPEED = 1.0
_ASV_ENERGY = 100.0
_ASV_CONSUMPTION = 0.5
_ASV_RECHARGE = 0.2


@dataclass(frozen=True, slots=True)
class ProblemSpec:
    """Size of a preset problem: rigs, observation points and the goal mix.

    Parameters
    ----------
    observation_points
        Observation points, spread as evenly as possible over the rigs (two
        per region), the first rigs taking the remainder.
    extra_waypoints
        Rig waypoints without an observation point, one per rig from the first.
    explore, image, sample, target
        Goals of each kind, each at a different observation point.

    The problem also has one ``data`` goal at the transmission centre.
    """

    observation_points: int
    extra_waypoints: int
    explore: int
    image: int
    sample: int
    target: int

    def __post_init__(self) -> None:
        if self.observation_points < 1 or self.extra_waypoints < 0:
            raise ValueError("ProblemSpec needs >= 1 observation point and >= 0 extra waypoints")
        for kind in ("explore", "image", "sample", "target"):
            count = getattr(self, kind)
            if not 0 <= count <= self.observation_points:
                raise ValueError(f"ProblemSpec: {kind} must be in 0..observation_points")

    @property
    def goal_count(self) -> int:
        """All goals, the ``data`` goal included."""
        return self.explore + self.image + self.sample + self.target + 1


#: The presets ``problem_1`` .. ``problem_6``.
PROBLEM_SPECS: Mapping[int, ProblemSpec] = MappingProxyType(
    {
        1: ProblemSpec(30, 0, explore=20, image=12, sample=10, target=5),
        2: ProblemSpec(33, 1, explore=22, image=15, sample=14, target=8),
        3: ProblemSpec(44, 0, explore=26, image=18, sample=17, target=10),
        4: ProblemSpec(48, 1, explore=32, image=22, sample=21, target=14),
        5: ProblemSpec(54, 0, explore=34, image=24, sample=22, target=15),
        6: ProblemSpec(58, 0, explore=36, image=25, sample=24, target=16),
    }
)

_DEMO_SPEC = ProblemSpec(8, 0, explore=4, image=5, sample=2, target=2)
_DEMO_REGIONS = 2
_DEMO_ROBOTS = 2

#: Goals of one region in the uniform family, per observation point (rig A: 2, rig B: 2).
_UNIFORM_TASKS: tuple[tuple[GoalKind, ...], ...] = (
    (GoalKind.EXPLORE, GoalKind.IMAGE),
    (GoalKind.IMAGE, GoalKind.SAMPLE),
    (GoalKind.EXPLORE, GoalKind.IMAGE, GoalKind.TARGET),
    (GoalKind.IMAGE, GoalKind.SAMPLE),
)

_KIND_ORDER = (GoalKind.EXPLORE, GoalKind.IMAGE, GoalKind.SAMPLE, GoalKind.TARGET)

#: Table 3 variants: ``{name: AUV field changes}``.
VARIANTS: Mapping[str, Mapping[str, float | int]] = MappingProxyType(
    {
        "consumption-0.5": MappingProxyType({"consumption_rate": 0.5}),
        "capacity-3": MappingProxyType({"image_capacity": 3, "sample_capacity": 3}),
        "speed-0.2": MappingProxyType({"speed": 0.2}),
    }
)


# ---------------------------------------------------------------------------
# Geometry
# ---------------------------------------------------------------------------


def _ring_angles() -> list[tuple[int, float]]:
    """``(ring, angle in degrees)`` of every region slot, in filling order."""
    slots: list[tuple[int, float]] = []
    ring = 0
    low = 90.0 - _SECTOR_DEG / 2
    while len(slots) < MAX_REGIONS:
        ring += 1
        # adjacent centres on ring j (radius j * spacing) are >= spacing apart
        min_step = math.degrees(2 * math.asin(1 / (2 * ring)))
        count = int(_SECTOR_DEG / min_step + 1e-9) + 1
        angles = [low + _SECTOR_DEG * i / (count - 1) for i in range(count)]
        angles.sort(key=lambda a: (abs(a - 90.0), a))
        slots.extend((ring, a) for a in angles)
    return slots[:MAX_REGIONS]


_REGION_SLOTS = tuple(_ring_angles())


def _round(value: float) -> float:
    return round(float(value), _COORD_DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0


def _slot_position(slot: int) -> tuple[float, float]:
    """Position of AUV start slot ``slot`` (1-based) in the start area."""
    row, column = divmod(slot - 1, _SLOT_COLUMNS)
    return 10.0 + _SLOT_SPACING * column, -_SLOT_SPACING * row


def _rig_radius(points: int) -> float:
    return 6.0 + 1.2 * points


@dataclass(frozen=True, slots=True)
class _Rig:
    points: int
    extras: int


@dataclass
class _Layout:
    """Waypoints and observation points under construction, in naming order."""

    waypoints: list[Waypoint] = dataclasses.field(default_factory=list)
    observation_points: list[ObservationPoint] = dataclasses.field(default_factory=list)
    points_by_region: list[list[int]] = dataclasses.field(default_factory=list)
    docks: list[str] = dataclasses.field(default_factory=list)
    transmission_centre: str = ""

    def add_waypoint(self, x: float, y: float, region: int | None) -> str:
        name = f"wp{len(self.waypoints)}"
        self.waypoints.append(Waypoint(name, _round(x), _round(y), region=region))
        return name


def _check_count(what: str, value: int, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise CpfleetInputError(
            f"{what} must be an integer in {low}..{high}, got {value!r}", field=what
        )


def _build(
    rigs: Sequence[Sequence[_Rig]], *, spacing: float, rig_offset: float, seed: int
) -> tuple[_Layout, np.random.Generator]:
    """Lay out the start area, TC, docks and rigs (``rigs[k]``: the rigs of region k + 1).

    Returns the layout and the random generator, to be used next for the goals.
    """
    rng = np.random.default_rng(seed)
    regions = len(rigs)
    layout = _Layout(points_by_region=[[] for _ in range(regions)])
    layout.add_waypoint(0.0, 0.0, None)  # wp0: ASV start
    for slot in range(1, FIXED_START_SLOTS + 1):
        layout.add_waypoint(*_slot_position(slot), None)
    for x, y in _DESTINATIONS:
        layout.add_waypoint(x, y, None)

    tc = (0.0, TC_DISTANCE)
    centres = []
    for ring, angle in _REGION_SLOTS[:regions]:
        theta = math.radians(angle)
        jitter = rng.uniform(-_REGION_JITTER, _REGION_JITTER, size=2)
        centres.append(
            (
                tc[0] + ring * spacing * math.cos(theta) + jitter[0],
                tc[1] + ring * spacing * math.sin(theta) + jitter[1],
            )
        )
    for k, (cx, cy) in enumerate(centres, start=1):
        ux, uy = _unit(cx - tc[0], cy - tc[1])
        jitter = rng.uniform(-_DOCK_JITTER, _DOCK_JITTER, size=2)
        layout.docks.append(
            layout.add_waypoint(
                cx - _DOCK_OFFSET * ux + jitter[0], cy - _DOCK_OFFSET * uy + jitter[1], k
            )
        )
    layout.transmission_centre = layout.add_waypoint(*tc, None)

    for k, ((cx, cy), region_rigs) in enumerate(zip(centres, rigs, strict=True), start=1):
        ux, uy = _unit(cx - tc[0], cy - tc[1])
        vx, vy = -uy, ux
        offset = max([rig_offset] + [_rig_radius(r.points) + _RIG_GAP for r in region_rigs])
        for side, rig in zip((1.0, -1.0), region_rigs, strict=False):
            jitter = rng.uniform(-_RIG_JITTER, _RIG_JITTER, size=2)
            rx = cx + side * offset * vx + jitter[0]
            ry = cy + side * offset * vy + jitter[1]
            phase = rng.uniform(0.0, 2 * math.pi)
            radii = _rig_radius(rig.points) + rng.uniform(
                -_POINT_JITTER, _POINT_JITTER, size=rig.points
            )
            for i in range(rig.points):
                phi = phase + 2 * math.pi * i / rig.points
                wp = layout.add_waypoint(
                    rx + radii[i] * math.cos(phi), ry + radii[i] * math.sin(phi), k
                )
                layout.points_by_region[k - 1].append(len(layout.observation_points))
                layout.observation_points.append(
                    ObservationPoint(f"ob_{len(layout.observation_points) + 1}", wp)
                )
            for j in range(rig.extras):  # the hub, then between the hub and the points
                r = 0.0 if j == 0 else _rig_radius(rig.points) / 2
                phi = phase + math.pi / rig.points + 2 * math.pi * (j - 1) / max(1, rig.extras - 1)
                layout.add_waypoint(rx + r * math.cos(phi), ry + r * math.sin(phi), k)
    return layout, rng


def _unit(x: float, y: float) -> tuple[float, float]:
    norm = math.hypot(x, y)
    return x / norm, y / norm


def _assemble(
    layout: _Layout, goals: Sequence[Goal], *, name: str, description: str, robots: int
) -> Mission:
    tc_name = layout.transmission_centre
    docks = tuple(DockingPoint(w) for w in layout.docks)
    auvs = tuple(_auv(i, f"wp{i}") for i in range(1, FIXED_START_SLOTS + 1))
    mission = Mission(
        name=name,
        waypoints=tuple(layout.waypoints),
        observation_points=tuple(layout.observation_points),
        docks=docks,
        transmission_centre=TransmissionCentre(tc_name),
        auvs=auvs,
        asv=ASV(
            _ASV_NAME,
            "wp0",
            speed=_ASV_SPEED,
            energy_capacity=_ASV_ENERGY,
            consumption_rate=_ASV_CONSUMPTION,
            recharge_rate=_ASV_RECHARGE,
        ),
        goals=(*goals, Goal(GoalKind.DATA, tc_name)),
        description=description,
    )
    return _fit_fleet(mission, robots)


def _auv(index: int, start: str) -> AUV:
    return AUV(
        f"rexrov{index}",
        start,
        speed=_AUV_SPEED,
        energy_capacity=_AUV_ENERGY,
        initial_energy=_AUV_ENERGY,
        consumption_rate=_AUV_CONSUMPTION,
        recharge_rate=_AUV_RECHARGE,
        image_capacity=_AUV_CAPACITY,
        sample_capacity=_AUV_CAPACITY,
        camera=f"rexrov{index}_camera",
        perception_sensor=f"rexrov{index}_perception",
    )


# ---------------------------------------------------------------------------
# Fleets
# ---------------------------------------------------------------------------


def first_auvs(mission: Mission, count: int) -> Mission:
    """``mission`` flown by its first ``count`` AUVs (their ``can_act`` entries kept).

    Raises
    ------
    CpfleetInputError
        When ``count`` is not in ``1 .. len(mission.auvs)``.
    """
    _check_count("robots", count, 1, len(mission.auvs))
    if count == len(mission.auvs):
        return mission
    kept = mission.auvs[:count]
    can_act = mission.can_act
    if can_act is not None:
        names = {a.name for a in kept}
        can_act = {a: wps for a, wps in can_act.items() if a in names}
    return mission.replace(auvs=kept, can_act=can_act)


def _fit_fleet(mission: Mission, robots: int) -> Mission:
    """A generated mission with ``robots`` AUVs: the first ones, or more on new start slots.

    AUV ``i`` starts at slot ``i``; slots past the fixed three are new waypoints
    appended after every other waypoint.
    """
    _check_count("robots", robots, 1, MAX_ROBOTS)
    if robots <= len(mission.auvs):
        return first_auvs(mission, robots)
    template = mission.auvs[-1]
    names = set(mission.waypoint_names)
    waypoints = list(mission.waypoints)
    auvs = list(mission.auvs)
    for i in range(len(auvs) + 1, robots + 1):
        if i <= FIXED_START_SLOTS and f"wp{i}" in names:
            start = f"wp{i}"
        else:
            number = len(waypoints)
            while f"wp{number}" in names:
                number += 1
            start = f"wp{number}"
            x, y = _slot_position(i)
            waypoints.append(Waypoint(start, _round(x), _round(y)))
            names.add(start)
        auvs.append(
            dataclasses.replace(
                template,
                name=f"rexrov{i}",
                start=start,
                camera=f"rexrov{i}_camera",
                perception_sensor=f"rexrov{i}_perception",
            )
        )
    return mission.replace(waypoints=tuple(waypoints), auvs=tuple(auvs))


# ---------------------------------------------------------------------------
# Goals
# ---------------------------------------------------------------------------


def _spread_goals(layout: _Layout, spec: ProblemSpec, rng: np.random.Generator) -> list[Goal]:
    """``spec``'s goals, each kind spread evenly over the regions, points chosen by ``rng``."""
    counts = dict(
        zip(_KIND_ORDER, (spec.explore, spec.image, spec.sample, spec.target), strict=True)
    )
    chosen: dict[int, set[GoalKind]] = {}
    regions = len(layout.points_by_region)
    for k, kind in enumerate(_KIND_ORDER):
        shuffled = [
            [int(i) for i in rng.permutation(np.array(points, dtype=np.int64))]
            for points in layout.points_by_region
        ]
        order: list[int] = []
        depth = 0
        while len(order) < sum(len(p) for p in shuffled):
            for r in range(regions):
                region = shuffled[(r + k) % regions]
                if depth < len(region):
                    order.append(region[depth])
            depth += 1
        for index in order[: counts[kind]]:
            chosen.setdefault(index, set()).add(kind)
    return _goals_in_order(layout, chosen)


def _uniform_goals(layout: _Layout) -> list[Goal]:
    chosen: dict[int, set[GoalKind]] = {}
    for points in layout.points_by_region:
        for index, kinds in zip(points, _UNIFORM_TASKS, strict=True):
            chosen[index] = set(kinds)
    return _goals_in_order(layout, chosen)


def _goals_in_order(layout: _Layout, chosen: Mapping[int, set[GoalKind]]) -> list[Goal]:
    goals: list[Goal] = []
    for index in sorted(chosen):
        target = layout.observation_points[index].name
        goals.extend(Goal(kind, target) for kind in _KIND_ORDER if kind in chosen[index])
    return goals


# ---------------------------------------------------------------------------
# Generators
# ---------------------------------------------------------------------------


def _spec_rigs(spec: ProblemSpec, regions: int) -> list[list[_Rig]]:
    n_rigs = 2 * regions
    if spec.observation_points < n_rigs:
        raise CpfleetInputError(
            f"regions: {regions} regions need at least {n_rigs} observation points "
            f"(two rigs each), the problem has {spec.observation_points}",
            field="regions",
        )
    base, extra_points = divmod(spec.observation_points, n_rigs)
    base_extras, more_extras = divmod(spec.extra_waypoints, n_rigs)
    rigs = [
        _Rig(base + (1 if i < extra_points else 0), base_extras + (1 if i < more_extras else 0))
        for i in range(n_rigs)
    ]
    return [rigs[2 * r : 2 * r + 2] for r in range(regions)]


def _problem_mission(
    spec: ProblemSpec, *, name: str, regions: int, robots: int, seed: int, description: str
) -> Mission:
    rigs = _spec_rigs(spec, regions)
    layout, rng = _build(rigs, spacing=_PRESET_SPACING, rig_offset=_RIG_OFFSET_PRESET, seed=seed)
    goals = _spread_goals(layout, spec, rng)
    return _assemble(layout, goals, name=name, description=description, robots=robots)


def _check_seed(seed: int) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise CpfleetInputError(f"seed must be an integer >= 0, got {seed!r}", field="seed")


def generate(
    problem: int | None = None, *, regions: int = 3, robots: int = 3, seed: int = 0
) -> Mission:
    """Generate an oil-platform mission.

    Parameters
    ----------
    problem
        ``1`` .. ``6``: the task size and goal mix of preset ``problem_<N>``
        (:data:`PROBLEM_SPECS`), spread over ``regions`` regions; ``None``:
        the uniform family, the same tasks in every region.
    regions
        Operation regions, ``1`` .. :data:`MAX_REGIONS` (with a problem, at
        most half its observation points).
    robots
        AUVs, ``1`` .. :data:`MAX_ROBOTS`.
    seed
        Seed of the layout jitter and goal placement.

    Returns
    -------
    Mission
        ``generate(N)`` (3 regions, 3 robots, seed 0) is exactly preset
        ``problem_N``; other settings are named ``problem_N_r<regions>_s<seed>``
        or, for the uniform family, ``platform_r<regions>[_s<seed>]``.

    Raises
    ------
    CpfleetInputError
        On an out-of-range argument.
    """
    _check_count("regions", regions, 1, MAX_REGIONS)
    _check_count("robots", robots, 1, MAX_ROBOTS)
    _check_seed(seed)
    if problem is None:
        name = f"platform_r{regions}" + (f"_s{seed}" if seed else "")
        layout, _ = _build(
            [[_Rig(2, 0), _Rig(2, 0)] for _ in range(regions)],
            spacing=_UNIFORM_SPACING,
            rig_offset=_RIG_OFFSET_UNIFORM,
            seed=seed,
        )
        goals = _uniform_goals(layout)
        description = (
            f"Oil-platform scenario, uniform tasks: {regions} regions of 2 rigs x 2 "
            f"observation points, {len(goals) + 1} goals (seed {seed})."
        )
        return _assemble(layout, goals, name=name, description=description, robots=robots)
    if isinstance(problem, bool) or not isinstance(problem, int) or problem not in PROBLEM_SPECS:
        valid = ", ".join(str(p) for p in PROBLEM_SPECS)
        raise CpfleetInputError(f"problem must be one of {valid}, got {problem!r}", field="problem")
    spec = PROBLEM_SPECS[problem]
    name = f"problem_{problem}"
    if regions != 3 or seed != 0:
        name += f"_r{regions}_s{seed}"
    description = (
        f"Oil-platform scenario problem_{problem} (Table 1 of Carreno et al., ICAPS 2019): "
        f"{regions} regions, {2 * regions} rigs, {spec.observation_points} observation points, "
        f"{spec.goal_count} goals (seed {seed})."
    )
    return _problem_mission(
        spec, name=name, regions=regions, robots=robots, seed=seed, description=description
    )


def sweep_mission(
    regions: int, robots: int, *, refuelling: str = "dynamic", seed: int = 0
) -> Mission:
    """A mission of the paper's Fig. 4 sweep: the same tasks in every region.

    Parameters
    ----------
    regions
        ``1`` .. :data:`MAX_REGIONS`.
    robots
        ``1`` .. :data:`MAX_ROBOTS`.
    refuelling
        ``"dynamic"`` (a dock per region, nearest dock) or ``"static"`` (one
        dock at the transmission centre, :func:`with_static_refuelling`).
    seed
        Seed of the layout jitter.

    Returns
    -------
    Mission
        Named ``sweep_r<regions>_a<robots>_<refuelling>[_s<seed>]``.
    """
    if refuelling not in ("dynamic", "static"):
        raise CpfleetInputError(
            f"refuelling must be 'dynamic' or 'static', got {refuelling!r}", field="refuelling"
        )
    mission = generate(None, regions=regions, robots=robots, seed=seed)
    if refuelling == "static":
        mission = with_static_refuelling(mission)
    name = f"sweep_r{regions}_a{robots}_{refuelling}" + (f"_s{seed}" if seed else "")
    return mission.replace(name=name)


def _demo() -> Mission:
    return _problem_mission(
        _DEMO_SPEC,
        name=DEFAULT_PRESET,
        regions=_DEMO_REGIONS,
        robots=_DEMO_ROBOTS,
        seed=0,
        description=(
            f"Small oil-platform demo: {_DEMO_REGIONS} regions, 4 rigs, "
            f"{_DEMO_SPEC.observation_points} observation points, {_DEMO_SPEC.goal_count} goals, "
            f"{_DEMO_ROBOTS} AUVs; solves in seconds."
        ),
    )


# ---------------------------------------------------------------------------
# Transformations
# ---------------------------------------------------------------------------


def with_static_refuelling(mission: Mission) -> Mission:
    """The "non-dynamic" refuelling of the paper's Table 2: one dock, at the TC.

    The docking points are replaced by a single one at the transmission centre's
    waypoint, and ``close_to`` is cleared, so every waypoint refuels there.

    Raises
    ------
    CpfleetInputError
        When the mission has no transmission centre.
    """
    if mission.transmission_centre is None:
        raise CpfleetInputError(
            f"mission {mission.name!r} has no transmission centre to refuel at",
            field="transmission_centre",
        )
    tc = mission.transmission_centre.waypoint
    note = f"Static refuelling: one docking point at the transmission centre {tc}."
    description = f"{mission.description} {note}".strip()
    return mission.replace(docks=(DockingPoint(tc),), close_to=None, description=description)


def variant_names() -> list[str]:
    """Names of the Table 3 variants."""
    return list(VARIANTS)


def apply_variant(mission: Mission, variant: str | None) -> Mission:
    """``mission`` with a Table 3 variant applied to every AUV (``None``: unchanged).

    Raises
    ------
    CpfleetInputError
        On an unknown variant, listing the valid ones.
    """
    if variant is None:
        return mission
    if variant not in VARIANTS:
        raise CpfleetInputError(
            f"unknown variant {variant!r}; valid variants: {', '.join(VARIANTS)}",
            field="variant",
        )
    changes: dict[str, Any] = dict(VARIANTS[variant])
    auvs = tuple(dataclasses.replace(a, **changes) for a in mission.auvs)
    settings = ", ".join(f"{k} = {v}" for k, v in changes.items())
    description = f"{mission.description} Variant {variant}: {settings}.".strip()
    return mission.replace(auvs=auvs, description=description)


# ---------------------------------------------------------------------------
# Presets
# ---------------------------------------------------------------------------


def preset_names() -> list[str]:
    """Names of the bundled presets: ``demo`` and ``problem_1`` .. ``problem_6``."""
    return [DEFAULT_PRESET] + [f"problem_{n}" for n in PROBLEM_SPECS]


def _check_preset(name: str) -> None:
    if name not in preset_names():
        raise CpfleetInputError(
            f"unknown preset {name!r}; valid presets: {', '.join(preset_names())}",
            field="preset",
        )


def build_preset(name: str) -> Mission:
    """Generate preset ``name`` from scratch (what its bundled JSON file holds)."""
    _check_preset(name)
    if name == DEFAULT_PRESET:
        return _demo()
    return generate(int(name.removeprefix("problem_")))


@cache
def _bundled(name: str) -> Mission:
    return read_mission(models_dir() / f"{name}.json")


def load_preset(name: str, robots: int | None = None, *, variant: str | None = None) -> Mission:
    """A bundled preset.

    Parameters
    ----------
    name
        One of :func:`preset_names`.
    robots
        AUVs: the first ``robots`` of the bundled file (which holds 3, ``demo``
        2), or more on generated start slots; ``None`` keeps the file's fleet.
    variant
        A Table 3 variant (:data:`VARIANTS`) or ``None`` for the baseline.

    Raises
    ------
    CpfleetInputError
        On an unknown preset or variant, or ``robots`` outside ``1`` .. :data:`MAX_ROBOTS`.
    """
    _check_preset(name)
    mission = _bundled(name)
    if robots is not None:
        mission = _fit_fleet(mission, robots)
    return apply_variant(mission, variant)


def write_presets(directory: str | Path | None = None) -> list[Path]:
    """Write every preset as ``<name>.json`` into ``directory`` (default: the bundled folder)."""
    folder = Path(directory) if directory is not None else models_dir()
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in preset_names():
        path = folder / f"{name}.json"
        path.write_text(mission_to_json(build_preset(name)), encoding="utf-8")
        paths.append(path)
    _bundled.cache_clear()
    return paths


# ---------------------------------------------------------------------------
# Feasibility in principle
# ---------------------------------------------------------------------------


def reach_violations(mission: Mission) -> list[str]:
    """Energy-reach problems of ``mission``'s layout; an empty list means none.

    For every AUV, with a full battery ``E``, consumption rate ``c`` and the
    navigation reserve ``r``:

    * from its start it can reach its start's refuelling dock:
      ``c * d(start, dock) + r <= initial energy``;
    * for every observation point ``p`` with refuelling dock ``k``, it can fly
      ``k -> p -> k``: ``2 c d(k, p) + r <= E``;
    * and ``k -> p -> TC``: ``c (d(k, p) + d(p, TC)) + r <= E``.
    """
    problems: list[str] = []
    reserve = mission.constants.navigation_reserve
    tc = mission.transmission_centre.waypoint if mission.transmission_centre else None
    for auv in mission.auvs:
        full, rate = auv.energy_capacity, auv.consumption_rate
        start_dock = mission.refuel_dock(auv.start)
        if start_dock is None:
            problems.append(f"{auv.name}: its start {auv.start} has no refuelling dock")
        elif rate * mission.distance(auv.start, start_dock) + reserve > auv.energy:
            problems.append(
                f"{auv.name}: cannot reach dock {start_dock} from its start {auv.start} "
                f"({mission.distance(auv.start, start_dock):.1f} m)"
            )
        for ob in mission.observation_points:
            dock = mission.refuel_dock(ob.waypoint)
            if dock is None:
                problems.append(f"{auv.name}: {ob.name} has no refuelling dock")
                continue
            out = mission.distance(dock, ob.waypoint)
            if 2 * rate * out + reserve > full:
                problems.append(
                    f"{auv.name}: {ob.name} is out of round-trip reach of dock {dock} ({out:.1f} m)"
                )
            if tc is not None and rate * (out + mission.distance(ob.waypoint, tc)) + reserve > full:
                problems.append(
                    f"{auv.name}: cannot fly dock {dock} -> {ob.name} -> TC {tc} "
                    f"({out + mission.distance(ob.waypoint, tc):.1f} m)"
                )
    return problems


def region_count(mission: Mission) -> int:
    """Number of distinct operation regions of ``mission``'s waypoints (``Waypoint.region``)."""
    return len({w.region for w in mission.waypoints if w.region is not None})


def main(argv: Sequence[str] | None = None) -> int:
    """Regenerate the bundled preset files: ``python -m cpfleet.scenarios [DIR]``."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) > 1 or any(a.startswith("-") for a in args):
        print("usage: python -m cpfleet.scenarios [DIR]", file=sys.stderr)
        return 2
    for path in write_presets(args[0] if args else None):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
