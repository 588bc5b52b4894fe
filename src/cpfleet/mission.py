"""The mission data model: validated, immutable descriptions of an AUV mission.

A :class:`Mission` holds the places (waypoints, observation points, docking
points, the transmission centre), the vehicles (AUVs and the single ASV), the
goals and the :class:`DomainConstants` of the oil-platform planning domain.

Every class validates itself on construction and raises
:class:`~cpfleet.exceptions.MissionError` naming the object, the field and the
offending value, e.g. ``AUV 'rexrov2': speed must be > 0, got -1``.  Use
:func:`dataclasses.replace` (or :meth:`Mission.replace`) to obtain a modified,
re-validated copy.

Distances
---------
Travel uses :meth:`Mission.distance`.  A mission either carries an explicit
distance table (as PDDL problems do with ``(= (distance a b) d)`` facts) or
derives distances from coordinates as the Euclidean norm rounded to
:data:`DISTANCE_DECIMALS` decimals.  The rounded value is *the* distance: it is
what the PDDL writer prints and what the planner and checker compute with, so
durations in exported plans equal the domain's duration expressions exactly.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property
from types import MappingProxyType
from typing import Any

from cpfleet.exceptions import MissionError

__all__ = [
    "ASV",
    "AUV",
    "DISTANCE_DECIMALS",
    "MAX_CONSUMPTION_RATE",
    "MAX_COORDINATE",
    "MAX_DISTANCE",
    "MAX_DURATION",
    "MAX_ENERGY",
    "MAX_RECHARGE_RATE",
    "MAX_SPEED",
    "MAX_STORAGE",
    "MAX_TIME_FACTOR",
    "MIN_RECHARGE_RATE",
    "MIN_SPEED",
    "MIN_TIME_FACTOR",
    "Capability",
    "DockingPoint",
    "DomainConstants",
    "Goal",
    "GoalKind",
    "Mission",
    "ObservationPoint",
    "TransmissionCentre",
    "Waypoint",
]

#: Number of decimals kept for distances derived from coordinates.
DISTANCE_DECIMALS = 4

# -- value ranges ------------------------------------------------------------
# Every number of a mission must lie in a physically meaningful, finite range.
# The ranges are generous, but they keep every quantity cpfleet derives from
# them finite in floating point and far inside the int64 integers of the
# CP-SAT model, where times count milliseconds and energies are scaled to
# integers (by at most 2**40 / capacity, or by 10**6):
#
# * the longest leg (the diagonal of the coordinate box, <= MAX_DISTANCE) at the
#   slowest speed and the largest time factor takes 3e7 / 1e-3 * 10 = 3e11 s,
#   3e14 ms; a refuel takes at most MAX_ENERGY / MIN_RECHARGE_RATE = 1e11 s;
#   so even a model of thousands of route steps stays below 2**62 ms;
# * the energy of the longest leg is at most MAX_DISTANCE * MAX_CONSUMPTION_RATE
#   = 3e10 (3e16 after a scale of 10**6), and the model keeps only legs within
#   a capacity of at most MAX_ENERGY (1e15 scaled);
# * stores and storage units are at most MAX_STORAGE.

#: Largest absolute value of a waypoint coordinate (``x``, ``y``) and largest depth, in m.
MAX_COORDINATE = 1e7

#: Longest distance of a leg (distance-table entries, the circle perimeter), in m;
#: the diagonal of the coordinate box (about 2.9e7 m) is shorter.
MAX_DISTANCE = 3e7

#: Slowest and fastest vehicle speed (AUVs and the ASV), in m/s.
MIN_SPEED = 1e-3
MAX_SPEED = 1e3

#: Largest energy quantity (capacities, initial energies, the domain's energies).
MAX_ENERGY = 1e9

#: Largest consumption rate, in energy units per metre.
MAX_CONSUMPTION_RATE = 1e3

#: Slowest and fastest recharge rate, in energy units per second.
MIN_RECHARGE_RATE = 1e-2
MAX_RECHARGE_RATE = 1e9

#: Longest duration constant of the domain (undock, send, take image, ...), in s.
MAX_DURATION = 1e7

#: Smallest and largest time factor (``time_addition_factor``, ``explore_time_factor``).
MIN_TIME_FACTOR = 1e-3
MAX_TIME_FACTOR = 10.0

#: Largest storage capacity, initial store level and storage units of a capture.
MAX_STORAGE = 10**6

_NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_\-]*")


def _check_name(owner: str, field_name: str, value: object) -> None:
    if not isinstance(value, str) or not _NAME_RE.fullmatch(value):
        raise MissionError(
            f"{owner}: {field_name} must be a PDDL name (a letter, then letters, digits, "
            f"'_' or '-'), got {value!r}",
            field=field_name,
        )


def _check_number(
    owner: str,
    field_name: str,
    value: object,
    *,
    minimum: float | None = None,
    strict: bool = False,
    maximum: float | None = None,
) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise MissionError(
            f"{owner}: {field_name} must be a finite number, got {value!r}", field=field_name
        )
    if minimum is not None:
        if strict and not value > minimum:
            raise MissionError(
                f"{owner}: {field_name} must be > {minimum:g}, got {value!r}", field=field_name
            )
        if not strict and not value >= minimum:
            raise MissionError(
                f"{owner}: {field_name} must be >= {minimum:g}, got {value!r}", field=field_name
            )
    if maximum is not None and not value <= maximum:
        raise MissionError(
            f"{owner}: {field_name} must be <= {maximum:g}, got {value!r}", field=field_name
        )


def _check_int(
    owner: str, field_name: str, value: object, *, minimum: int = 0, maximum: int = MAX_STORAGE
) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        raise MissionError(
            f"{owner}: {field_name} must be an integer, got {value!r}", field=field_name
        )
    if value < minimum:
        raise MissionError(
            f"{owner}: {field_name} must be >= {minimum}, got {value!r}", field=field_name
        )
    if value > maximum:
        raise MissionError(
            f"{owner}: {field_name} must be <= {maximum} (cpfleet's supported range), "
            f"got {value!r}",
            field=field_name,
        )


def _show(value: float) -> str:
    """``1e7`` rather than ``1e+07``: a bound as a message quotes it."""
    text = f"{value:g}"
    mantissa, sep, exponent = text.partition("e")
    return f"{mantissa}e{int(exponent)}" if sep else text


def _check_range(
    owner: str,
    field_name: str,
    value: float,
    low: float | None,
    high: float,
    unit: str,
) -> None:
    """``value`` (a finite number, already checked) within cpfleet's supported range.

    ``low`` ``None`` means no lower limit beyond the field's own check.  The
    ranges are the ``MIN_*`` and ``MAX_*`` constants at the top of the module.
    """
    if (low is None or value >= low) and value <= high:
        return
    span = f"<= {_show(high)}" if low is None else f"in [{_show(low)}, {_show(high)}]"
    if unit:
        span = f"{span} {unit}"
    raise MissionError(
        f"{owner}: {field_name} must be {span} (cpfleet's supported range), got {value!r}",
        field=field_name,
    )


# ---------------------------------------------------------------------------
# Places
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Waypoint:
    """A named point of the arena.

    Parameters
    ----------
    name
        PDDL object name (``wp21``).
    x, y
        Planar coordinates in metres.
    depth
        Optional depth in metres (positive down).  When both ends of a leg have
        a depth, derived distances are three-dimensional.
    region
        Optional index of the operation region the waypoint belongs to (used by
        plots and reports, never by the semantics).
    """

    name: str
    x: float
    y: float
    depth: float | None = None
    region: int | None = None

    def __post_init__(self) -> None:
        _check_name("Waypoint", "name", self.name)
        owner = f"Waypoint '{self.name}'"
        _check_number(owner, "x", self.x)
        _check_range(owner, "x", self.x, -MAX_COORDINATE, MAX_COORDINATE, "m")
        _check_number(owner, "y", self.y)
        _check_range(owner, "y", self.y, -MAX_COORDINATE, MAX_COORDINATE, "m")
        if self.depth is not None:
            _check_number(owner, "depth", self.depth, minimum=0.0)
            _check_range(owner, "depth", self.depth, None, MAX_COORDINATE, "m")
        if self.region is not None:
            _check_int(owner, "region", self.region)


@dataclass(frozen=True, slots=True)
class ObservationPoint:
    """A point of interest at a waypoint, where AUVs explore, image, sample and identify.

    Parameters
    ----------
    name
        PDDL object name (``ob_1``).
    waypoint
        Name of the waypoint the point is at (PDDL ``observation_at``).
    image_data
        Storage units one ``rexrov_take_image`` adds (PDDL ``ob_image_capture``);
        ``None`` when the problem leaves the fluent undefined, which makes
        imaging there impossible.
    sample_data
        Storage units one ``rexrov_take_sample_data`` adds (PDDL
        ``ob_sample_inspection``); ``None`` when undefined.
    """

    name: str
    waypoint: str
    image_data: int | None = 1
    sample_data: int | None = 1

    def __post_init__(self) -> None:
        _check_name("ObservationPoint", "name", self.name)
        owner = f"ObservationPoint '{self.name}'"
        _check_name(owner, "waypoint", self.waypoint)
        if self.image_data is not None:
            _check_int(owner, "image_data", self.image_data, minimum=1)
        if self.sample_data is not None:
            _check_int(owner, "sample_data", self.sample_data, minimum=1)


@dataclass(frozen=True, slots=True)
class DockingPoint:
    """A refuelling point (PDDL ``dock_pos*``), where the ASV recharges AUVs."""

    waypoint: str

    def __post_init__(self) -> None:
        _check_name("DockingPoint", "waypoint", self.waypoint)

    @property
    def name(self) -> str:
        return self.waypoint


@dataclass(frozen=True, slots=True)
class TransmissionCentre:
    """The transmission centre (PDDL ``control_centre_at``), where AUVs send data."""

    waypoint: str

    def __post_init__(self) -> None:
        _check_name("TransmissionCentre", "waypoint", self.waypoint)


# ---------------------------------------------------------------------------
# Vehicles
# ---------------------------------------------------------------------------


class Capability(StrEnum):
    """What a goal needs from the AUV that achieves it."""

    CAMERA = "camera"
    PERCEPTION = "perception"


@dataclass(frozen=True, slots=True)
class AUV:
    """An autonomous underwater vehicle (PDDL type ``rexrov``).

    Parameters
    ----------
    name
        PDDL object name (``rexrov1``).
    start
        Waypoint where the AUV starts.
    speed
        Average forward speed in m/s (``rexrov_avg_forward_speed``), > 0.
    energy_capacity
        Battery capacity (``rexrov_energy_capacity``), > 0.
    initial_energy
        Energy at time 0 (``rexrov_energy``); defaults to the capacity.
    consumption_rate
        Energy per metre travelled (``rexrov_consumption_rate``), >= 0.
    recharge_rate
        Recharge rate (``rexrov_recharge_rate``), > 0; a refuel lasts
        ``recharge_amount / recharge_rate`` seconds plus the final approach.
    image_capacity, sample_capacity
        Storage capacities (``rexrov_image_data_capacity``,
        ``rexrov_sample_data_capacity``), >= 1.
    initial_image_data, initial_sample_data
        Storage in use at time 0.
    camera, perception_sensor
        Names of the on-board sensor objects (``rexrov_on_board``), or ``None``
        when the AUV lacks that sensor.
    capable
        The domain's ``rexrov_capable`` fact; an AUV that is not capable cannot
        use any sensor.
    """

    name: str
    start: str
    speed: float = 0.33
    energy_capacity: float = 100.0
    initial_energy: float | None = None
    consumption_rate: float = 0.1
    recharge_rate: float = 0.2
    image_capacity: int = 5
    sample_capacity: int = 5
    initial_image_data: int = 0
    initial_sample_data: int = 0
    camera: str | None = None
    perception_sensor: str | None = None
    capable: bool = True

    def __post_init__(self) -> None:
        _check_name("AUV", "name", self.name)
        owner = f"AUV '{self.name}'"
        _check_name(owner, "start", self.start)
        _check_number(owner, "speed", self.speed, minimum=0.0, strict=True)
        _check_range(owner, "speed", self.speed, MIN_SPEED, MAX_SPEED, "m/s")
        _check_number(owner, "energy_capacity", self.energy_capacity, minimum=0.0, strict=True)
        _check_range(owner, "energy_capacity", self.energy_capacity, None, MAX_ENERGY, "units")
        if self.initial_energy is None:
            object.__setattr__(self, "initial_energy", float(self.energy_capacity))
        _check_number(
            owner, "initial_energy", self.initial_energy, minimum=0.0, maximum=self.energy_capacity
        )
        _check_number(owner, "consumption_rate", self.consumption_rate, minimum=0.0)
        _check_range(
            owner, "consumption_rate", self.consumption_rate, None, MAX_CONSUMPTION_RATE, "units/m"
        )
        _check_number(owner, "recharge_rate", self.recharge_rate, minimum=0.0, strict=True)
        low, high = MIN_RECHARGE_RATE, MAX_RECHARGE_RATE
        _check_range(owner, "recharge_rate", self.recharge_rate, low, high, "units/s")
        _check_int(owner, "image_capacity", self.image_capacity, minimum=1)
        _check_int(owner, "sample_capacity", self.sample_capacity, minimum=1)
        _check_int(owner, "initial_image_data", self.initial_image_data)
        _check_int(owner, "initial_sample_data", self.initial_sample_data)
        if self.initial_image_data > self.image_capacity:
            raise MissionError(
                f"{owner}: initial_image_data must be <= image_capacity "
                f"({self.image_capacity}), got {self.initial_image_data}",
                field="initial_image_data",
            )
        if self.initial_sample_data > self.sample_capacity:
            raise MissionError(
                f"{owner}: initial_sample_data must be <= sample_capacity "
                f"({self.sample_capacity}), got {self.initial_sample_data}",
                field="initial_sample_data",
            )
        for fname in ("camera", "perception_sensor"):
            value = getattr(self, fname)
            if value is not None:
                _check_name(owner, fname, value)
        if (
            self.camera is not None
            and self.perception_sensor is not None
            and self.camera == self.perception_sensor
        ):
            raise MissionError(
                f"{owner}: camera and perception_sensor must be different objects, "
                f"both are {self.camera!r}",
                field="perception_sensor",
            )
        if not isinstance(self.capable, bool):
            raise MissionError(
                f"{owner}: capable must be true or false, got {self.capable!r}", field="capable"
            )

    @property
    def energy(self) -> float:
        """Initial energy (never ``None`` after validation)."""
        assert self.initial_energy is not None
        return float(self.initial_energy)

    @property
    def capabilities(self) -> frozenset[Capability]:
        """Capabilities of this AUV: the sensors it carries, if it is capable at all."""
        if not self.capable:
            return frozenset()
        caps = set()
        if self.camera is not None:
            caps.add(Capability.CAMERA)
        if self.perception_sensor is not None:
            caps.add(Capability.PERCEPTION)
        return frozenset(caps)

    @property
    def sensors(self) -> tuple[str, ...]:
        """Names of the sensor objects on board."""
        return tuple(s for s in (self.camera, self.perception_sensor) if s is not None)


@dataclass(frozen=True, slots=True)
class ASV:
    """The autonomous surface vehicle (PDDL type ``robot-surface``) that refuels AUVs.

    Parameters
    ----------
    name
        PDDL object name (``wamv1``).
    start
        Waypoint where the ASV starts (it is not *deployed* there).
    speed
        Average forward speed in m/s (``robot_surface_avg_forward_speed``), > 0.
    energy_capacity, consumption_rate, recharge_rate
        The ASV's own fluents; the domain declares them but no action uses them.
    """

    name: str
    start: str
    speed: float = 1.0
    energy_capacity: float = 100.0
    consumption_rate: float = 0.5
    recharge_rate: float = 0.2

    def __post_init__(self) -> None:
        _check_name("ASV", "name", self.name)
        owner = f"ASV '{self.name}'"
        _check_name(owner, "start", self.start)
        _check_number(owner, "speed", self.speed, minimum=0.0, strict=True)
        _check_range(owner, "speed", self.speed, MIN_SPEED, MAX_SPEED, "m/s")
        _check_number(owner, "energy_capacity", self.energy_capacity, minimum=0.0, strict=True)
        _check_range(owner, "energy_capacity", self.energy_capacity, None, MAX_ENERGY, "units")
        _check_number(owner, "consumption_rate", self.consumption_rate, minimum=0.0)
        _check_range(
            owner, "consumption_rate", self.consumption_rate, None, MAX_CONSUMPTION_RATE, "units/m"
        )
        _check_number(owner, "recharge_rate", self.recharge_rate, minimum=0.0, strict=True)
        low, high = MIN_RECHARGE_RATE, MAX_RECHARGE_RATE
        _check_range(owner, "recharge_rate", self.recharge_rate, low, high, "units/s")


# ---------------------------------------------------------------------------
# Goals
# ---------------------------------------------------------------------------


class GoalKind(StrEnum):
    """The goal predicates of the oil-platform domain."""

    EXPLORE = "explore"
    IMAGE = "image"
    SAMPLE = "sample"
    TARGET = "target"
    DATA = "data"

    @property
    def predicate(self) -> str:
        """PDDL goal predicate."""
        return _GOAL_PREDICATES[self]

    @property
    def capabilities(self) -> frozenset[Capability]:
        """Capabilities an AUV needs to achieve a goal of this kind."""
        return _GOAL_CAPABILITIES[self]

    @classmethod
    def from_predicate(cls, predicate: str) -> GoalKind:
        for kind, pred in _GOAL_PREDICATES.items():
            if pred == predicate:
                return kind
        raise KeyError(predicate)


_GOAL_PREDICATES = {
    GoalKind.EXPLORE: "rexrov_ob_explored",
    GoalKind.IMAGE: "rexrov_image_observed",
    GoalKind.SAMPLE: "rexrov_samples_adquired",
    GoalKind.TARGET: "rexrov_target_inquired",
    GoalKind.DATA: "rexrov_data_transmitted",
}

_GOAL_CAPABILITIES = {
    GoalKind.EXPLORE: frozenset(),
    GoalKind.IMAGE: frozenset({Capability.CAMERA}),
    GoalKind.SAMPLE: frozenset({Capability.PERCEPTION}),
    GoalKind.TARGET: frozenset({Capability.CAMERA}),
    GoalKind.DATA: frozenset(),
}


@dataclass(frozen=True, slots=True)
class Goal:
    """One mission goal.

    Parameters
    ----------
    kind
        What must be achieved.
    target
        The observation point for ``explore``, ``image``, ``sample`` and
        ``target`` goals; the transmission centre's waypoint for ``data`` goals
        (PDDL ``rexrov_data_transmitted ?wp``).
    """

    kind: GoalKind
    target: str

    def __post_init__(self) -> None:
        raw_kind: object = self.kind
        if not isinstance(raw_kind, GoalKind):
            try:
                object.__setattr__(self, "kind", GoalKind(str(raw_kind)))
            except ValueError:
                kinds = ", ".join(k.value for k in GoalKind)
                raise MissionError(
                    f"Goal: kind must be one of {kinds}, got {raw_kind!r}", field="kind"
                ) from None
        _check_name(f"Goal {self.kind.value}", "target", self.target)

    @property
    def needs_observation_point(self) -> bool:
        return self.kind is not GoalKind.DATA

    def __str__(self) -> str:
        return f"{self.kind.value}({self.target})"


# ---------------------------------------------------------------------------
# Domain constants
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class DomainConstants:
    """Numbers of the oil-platform domain that are not properties of one vehicle.

    Defaults are those of the published ICAPS 2019 domain.  Durations are in
    seconds, energies in the AUVs' energy units.

    The durations they define are::

        navigate(d)    = d / speed * time_addition_factor
        explore        = circle_perimeter / speed * explore_time_factor
        refuel(d)      = d / speed * time_addition_factor + recharge_amount / recharge_rate
        undock, send, take_image, take_sample, target_approach, target_id: constants

    and the energy rules::

        navigate(d):  energy >= d * rate + navigation_reserve at start;  energy -= d * rate
        explore:      energy >= perimeter * rate + navigation_reserve;  energy -= perimeter * rate
        refuel(d):    d * rate <= energy <= refuel_threshold * capacity;  energy := capacity
        other action: energy >= action_min_energy (send image: send_image_min_energy);
                      energy -= action_energy (undock: undock_energy)
    """

    circle_perimeter: float = 50.24
    time_addition_factor: float = 3.0
    explore_time_factor: float = 2.0
    navigation_reserve: float = 10.0
    refuel_threshold: float = 0.3
    recharge_amount: float = 30.0
    undock_duration: float = 10.0
    send_duration: float = 30.0
    take_image_duration: float = 20.0
    take_sample_duration: float = 30.0
    target_approach_duration: float = 50.0
    target_id_duration: float = 50.0
    undock_energy: float = 0.1
    send_energy: float = 0.2
    action_energy: float = 0.2
    action_min_energy: float = 2.0
    send_image_min_energy: float = 10.0
    send_sample_min_energy: float = 2.0

    def __post_init__(self) -> None:
        owner = "DomainConstants"
        positive = (
            "circle_perimeter",
            "time_addition_factor",
            "explore_time_factor",
            "undock_duration",
            "send_duration",
            "take_image_duration",
            "take_sample_duration",
            "target_approach_duration",
            "target_id_duration",
        )
        for fname in positive:
            _check_number(owner, fname, getattr(self, fname), minimum=0.0, strict=True)
        _check_range(owner, "circle_perimeter", self.circle_perimeter, None, MAX_DISTANCE, "m")
        for fname in ("time_addition_factor", "explore_time_factor"):
            _check_range(owner, fname, getattr(self, fname), MIN_TIME_FACTOR, MAX_TIME_FACTOR, "")
        for fname in positive[3:]:
            _check_range(owner, fname, getattr(self, fname), None, MAX_DURATION, "s")
        for fname in (
            "navigation_reserve",
            "recharge_amount",
            "undock_energy",
            "send_energy",
            "action_energy",
            "action_min_energy",
            "send_image_min_energy",
            "send_sample_min_energy",
        ):
            _check_number(owner, fname, getattr(self, fname), minimum=0.0)
            _check_range(owner, fname, getattr(self, fname), None, MAX_ENERGY, "units")
        _check_number(owner, "refuel_threshold", self.refuel_threshold, minimum=0.0, maximum=1.0)

    def is_default(self) -> bool:
        """Whether every constant equals the published domain's value."""
        return self == DomainConstants()


# ---------------------------------------------------------------------------
# Mission
# ---------------------------------------------------------------------------


def _freeze_tuple(value: Iterable[Any]) -> tuple[Any, ...]:
    return tuple(value)


@dataclass(frozen=True, eq=True)
class Mission:
    """A complete mission: places, vehicles, goals and domain constants.

    Parameters
    ----------
    name
        Mission (PDDL problem) name.
    waypoints
        Every waypoint of the arena.
    observation_points
        Observation points, each at one waypoint.
    docks
        Docking (refuelling) points, at waypoints.
    transmission_centre
        Where data are sent; ``None`` when the mission has none (then no data
        can be sent and ``data`` goals are impossible).
    auvs
        The AUV fleet (at least one).
    asv
        The surface vehicle, or ``None`` (then no AUV can refuel).
    goals
        Goals; each observation goal names an observation point, each ``data``
        goal the transmission centre's waypoint.
    constants
        Domain constants.
    distance_table
        Explicit distances ``{(a, b): d}``; when given it is used for every
        leg (missing reverse legs use the symmetric entry unless
        ``symmetric_distances`` is false) and coordinates are only for
        clustering and plots.  When ``None``, distances are Euclidean.
    close_to
        Explicit refuelling-point allocation ``{waypoint: dock}`` (PDDL
        ``close_to``).  ``None`` means the dynamic allocation: every waypoint
        refuels at its nearest dock (ties broken by dock order).
    can_act
        Explicit permissions ``{auv: waypoints}`` (PDDL ``rexrov_can_act``).
        ``None`` means every AUV may act everywhere.
    symmetric_distances
        How ``distance_table`` is read.  ``True`` (the default): a leg
        ``a -> b`` missing from the table takes the entry of ``b -> a``, and
        ``a -> a`` is 0.  ``False``: the table's entries are the legs, as in
        PDDL, where an uninitialised ``(distance a b)`` makes every action
        reading it inapplicable; a leg (``a -> a`` included) is defined only
        by its own entry.  The PDDL reader sets it to ``False`` for a problem
        that gives a distance in one direction only or lacks a waypoint's
        distance to itself.  Without a table it has no effect.
    description
        Free text.
    """

    name: str
    waypoints: tuple[Waypoint, ...]
    observation_points: tuple[ObservationPoint, ...]
    docks: tuple[DockingPoint, ...]
    transmission_centre: TransmissionCentre | None
    auvs: tuple[AUV, ...]
    asv: ASV | None
    goals: tuple[Goal, ...]
    constants: DomainConstants = field(default_factory=DomainConstants)
    distance_table: Mapping[tuple[str, str], float] | None = None
    close_to: Mapping[str, str] | None = None
    can_act: Mapping[str, frozenset[str]] | None = None
    description: str = ""
    symmetric_distances: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.symmetric_distances, bool):
            raise MissionError(
                f"symmetric_distances must be true or false, got {self.symmetric_distances!r}",
                field="symmetric_distances",
            )
        for fname in ("waypoints", "observation_points", "docks", "auvs", "goals"):
            object.__setattr__(self, fname, _freeze_tuple(getattr(self, fname)))
        if self.distance_table is not None:
            object.__setattr__(
                self,
                "distance_table",
                MappingProxyType({(a, b): float(d) for (a, b), d in self.distance_table.items()}),
            )
        if self.close_to is not None:
            object.__setattr__(self, "close_to", MappingProxyType(dict(self.close_to)))
        if self.can_act is not None:
            object.__setattr__(
                self,
                "can_act",
                MappingProxyType({k: frozenset(v) for k, v in self.can_act.items()}),
            )
        self._validate()

    # -- validation --------------------------------------------------------

    def _validate(self) -> None:
        _check_name("Mission", "name", self.name)
        _expect_types("waypoints", self.waypoints, Waypoint)
        _expect_types("observation_points", self.observation_points, ObservationPoint)
        _expect_types("docks", self.docks, DockingPoint)
        _expect_types("auvs", self.auvs, AUV)
        _expect_types("goals", self.goals, Goal)
        if not isinstance(self.constants, DomainConstants):
            raise MissionError("Mission: constants must be DomainConstants", field="constants")

        wp_names = _unique("waypoint", (w.name for w in self.waypoints))
        ob_names = _unique("observation point", (o.name for o in self.observation_points))
        _unique("docking point", (d.waypoint for d in self.docks))
        vehicle_names = [a.name for a in self.auvs] + ([self.asv.name] if self.asv else [])
        _unique("vehicle", vehicle_names)
        all_names: dict[str, str] = {}
        for kind, names in (
            ("waypoint", wp_names),
            ("observation point", ob_names),
            ("vehicle", vehicle_names),
        ):
            for n in names:
                if n in all_names:
                    raise MissionError(f"name {n!r} is used by a {all_names[n]} and a {kind}")
                all_names[n] = kind
        sensor_owner: dict[str, str] = {}
        for auv in self.auvs:
            for s in auv.sensors:
                if s in all_names:
                    raise MissionError(
                        f"AUV '{auv.name}': sensor name {s!r} is already used by a {all_names[s]}"
                    )
                if s in sensor_owner:
                    raise MissionError(
                        f"AUV '{auv.name}': sensor {s!r} is already on board AUV "
                        f"'{sensor_owner[s]}'"
                    )
                sensor_owner[s] = auv.name

        def need_wp(owner: str, wp: str) -> None:
            if wp not in wp_names:
                raise MissionError(f"{owner} refers to unknown waypoint {wp!r}")

        for ob in self.observation_points:
            need_wp(f"observation point '{ob.name}'", ob.waypoint)
        for dock in self.docks:
            need_wp("docking point", dock.waypoint)
        if self.transmission_centre is not None:
            if not isinstance(self.transmission_centre, TransmissionCentre):
                raise MissionError(
                    "Mission: transmission_centre must be a TransmissionCentre",
                    field="transmission_centre",
                )
            need_wp("transmission centre", self.transmission_centre.waypoint)
        if not self.auvs:
            raise MissionError("Mission: auvs must hold at least one AUV", field="auvs")
        for auv in self.auvs:
            need_wp(f"AUV '{auv.name}' start", auv.start)
        if self.asv is not None:
            if not isinstance(self.asv, ASV):
                raise MissionError("Mission: asv must be an ASV", field="asv")
            need_wp(f"ASV '{self.asv.name}' start", self.asv.start)

        seen_goals: set[tuple[GoalKind, str]] = set()
        for i, goal in enumerate(self.goals):
            if goal.kind is GoalKind.DATA:
                if self.transmission_centre is None:
                    raise MissionError(
                        f"goal {i} ({goal}) needs a transmission centre, the mission has none",
                        field=f"goals[{i}]",
                    )
                if goal.target != self.transmission_centre.waypoint:
                    raise MissionError(
                        f"goal {i} ({goal}) must name the transmission centre "
                        f"{self.transmission_centre.waypoint!r}, got {goal.target!r}",
                        field=f"goals[{i}]",
                    )
            elif goal.target not in ob_names:
                raise MissionError(
                    f"goal {i} refers to unknown observation point {goal.target!r}",
                    field=f"goals[{i}]",
                )
            key = (goal.kind, goal.target)
            if key in seen_goals:
                raise MissionError(f"goal {i} ({goal}) is listed twice", field=f"goals[{i}]")
            seen_goals.add(key)

        if self.distance_table is not None:
            for (a, b), d in self.distance_table.items():
                need_wp("distance table", a)
                need_wp("distance table", b)
                if not (math.isfinite(d) and d >= 0):
                    raise MissionError(
                        f"distance table: distance {a} -> {b} must be a finite number >= 0, "
                        f"got {d!r}"
                    )
                if d > MAX_DISTANCE:
                    raise MissionError(
                        f"distance table: distance {a} -> {b} must be <= {_show(MAX_DISTANCE)} m "
                        f"(cpfleet's supported range), got {d!r}"
                    )
        dock_names = {d.waypoint for d in self.docks}
        if self.close_to is not None:
            for wp, dock_wp in self.close_to.items():
                need_wp("close_to", wp)
                if dock_wp not in dock_names:
                    raise MissionError(
                        f"close_to: {wp!r} refers to {dock_wp!r}, which is not a docking point"
                    )
        if self.can_act is not None:
            auv_names = {a.name for a in self.auvs}
            for auv_name, wps in self.can_act.items():
                if auv_name not in auv_names:
                    raise MissionError(f"can_act refers to unknown AUV {auv_name!r}")
                for wp in wps:
                    need_wp(f"can_act of AUV '{auv_name}'", wp)

    # -- look-ups ----------------------------------------------------------

    @cached_property
    def _waypoint_index(self) -> Mapping[str, Waypoint]:
        return MappingProxyType({w.name: w for w in self.waypoints})

    @cached_property
    def _observation_index(self) -> Mapping[str, ObservationPoint]:
        return MappingProxyType({o.name: o for o in self.observation_points})

    @cached_property
    def _auv_index(self) -> Mapping[str, AUV]:
        return MappingProxyType({a.name: a for a in self.auvs})

    def waypoint(self, name: str) -> Waypoint:
        """The waypoint called ``name``."""
        try:
            return self._waypoint_index[name]
        except KeyError:
            raise KeyError(f"unknown waypoint {name!r}") from None

    def observation_point(self, name: str) -> ObservationPoint:
        """The observation point called ``name``."""
        try:
            return self._observation_index[name]
        except KeyError:
            raise KeyError(f"unknown observation point {name!r}") from None

    def auv(self, name: str) -> AUV:
        """The AUV called ``name``."""
        try:
            return self._auv_index[name]
        except KeyError:
            raise KeyError(f"unknown AUV {name!r}") from None

    def goal_waypoint(self, goal: Goal) -> str:
        """The waypoint where ``goal`` is achieved."""
        if goal.kind is GoalKind.DATA:
            return goal.target
        return self.observation_point(goal.target).waypoint

    @property
    def dock_waypoints(self) -> tuple[str, ...]:
        return tuple(d.waypoint for d in self.docks)

    @property
    def waypoint_names(self) -> tuple[str, ...]:
        return tuple(w.name for w in self.waypoints)

    def iter_objects(self) -> Iterator[tuple[str, str]]:
        """Every PDDL object as ``(name, type)``, in declaration order."""
        for w in self.waypoints:
            yield w.name, "waypoint"
        for o in self.observation_points:
            yield o.name, "observation_point"
        for a in self.auvs:
            yield a.name, "rexrov"
        if self.asv is not None:
            yield self.asv.name, "robot-surface"
        for a in self.auvs:
            for s in a.sensors:
                yield s, "sensors"

    # -- geometry ----------------------------------------------------------

    def distance(self, a: str, b: str) -> float:
        """Distance in metres between waypoints ``a`` and ``b``.

        From the explicit table when the mission has one (``d(a, b)``, else
        ``d(b, a)``, else 0 when ``a == b``; with ``symmetric_distances``
        false only ``d(a, b)``), otherwise the Euclidean norm of the
        coordinates rounded to :data:`DISTANCE_DECIMALS` decimals.

        Raises
        ------
        KeyError
            When the table defines no distance for the leg (see
            :meth:`has_distance`).
        """
        table = self.distance_table
        if table is not None and (a, b) in table:
            return table[(a, b)]
        if table is not None and not self.symmetric_distances:
            raise KeyError(f"no distance from {a!r} to {b!r}")
        if a == b:
            return 0.0
        if table is not None:
            if (b, a) in table:
                return table[(b, a)]
            raise KeyError(f"no distance between {a!r} and {b!r}")
        return self.euclidean_distance(a, b)

    def has_distance(self, a: str, b: str) -> bool:
        """Whether :meth:`distance` is defined for the leg ``a -> b``.

        Always without a table; with one, when it holds ``a -> b``, or (unless
        ``symmetric_distances`` is false) ``b -> a`` or ``a == b``.
        """
        table = self.distance_table
        if table is None or (a, b) in table:
            return True
        if not self.symmetric_distances:
            return False
        return a == b or (b, a) in table

    def euclidean_distance(self, a: str, b: str) -> float:
        """Euclidean distance of the coordinates, rounded to :data:`DISTANCE_DECIMALS`."""
        wa, wb = self.waypoint(a), self.waypoint(b)
        dz = 0.0
        if wa.depth is not None and wb.depth is not None:
            dz = wa.depth - wb.depth
        return round(math.sqrt((wa.x - wb.x) ** 2 + (wa.y - wb.y) ** 2 + dz**2), DISTANCE_DECIMALS)

    # -- refuelling and permissions ------------------------------------------

    def refuel_dock(self, waypoint: str) -> str | None:
        """The docking point an AUV at ``waypoint`` refuels at (PDDL ``close_to``).

        With an explicit ``close_to`` table, the table's entry (``None`` when the
        waypoint has none: no refuel is possible from there).  Otherwise the
        nearest dock by :meth:`distance`, ties broken by dock order; ``None``
        when the mission has no dock.
        """
        if self.close_to is not None:
            return self.close_to.get(waypoint)
        return self._nearest_dock.get(waypoint)

    @cached_property
    def _nearest_dock(self) -> Mapping[str, str]:
        result: dict[str, str] = {}
        if not self.docks:
            return MappingProxyType(result)
        for w in self.waypoints:
            best: tuple[float, int, str] | None = None
            for i, d in enumerate(self.docks):
                if not self.has_distance(w.name, d.waypoint):
                    continue
                key = (self.distance(w.name, d.waypoint), i, d.waypoint)
                if best is None or key < best:
                    best = key
            if best is not None:
                result[w.name] = best[2]
        return MappingProxyType(result)

    def refuel_allocation(self) -> dict[str, str]:
        """The full ``{waypoint: dock}`` refuelling allocation (PDDL ``close_to`` facts)."""
        if self.close_to is not None:
            return dict(self.close_to)
        return dict(self._nearest_dock)

    def may_act(self, auv: str, waypoint: str) -> bool:
        """Whether ``auv`` may act at ``waypoint`` (PDDL ``rexrov_can_act``)."""
        if self.can_act is None:
            return True
        return waypoint in self.can_act.get(auv, frozenset())

    # -- derived counts ------------------------------------------------------

    @property
    def object_count(self) -> int:
        """Number of objects the PDDL problem declares."""
        return sum(1 for _ in self.iter_objects())

    @property
    def platform_object_count(self) -> int:
        """Objects independent of the fleet size: waypoints, observation points, the ASV.

        This is the accounting used for the paper's Table 1 ("object instances"),
        which is the same whether 1, 2 or 3 AUVs fly the mission.
        """
        return len(self.waypoints) + len(self.observation_points) + (1 if self.asv else 0)

    def replace(self, **changes: Any) -> Mission:
        """A re-validated copy with ``changes`` applied (see :func:`dataclasses.replace`)."""
        return dataclasses.replace(self, **changes)

    def __hash__(self) -> int:  # frozen dataclass with mapping fields: hash the identity
        return id(self)


def _expect_types(field_name: str, values: tuple[Any, ...], cls: type) -> None:
    for i, v in enumerate(values):
        if not isinstance(v, cls):
            raise MissionError(
                f"Mission: {field_name}[{i}] must be a {cls.__name__}, got {type(v).__name__}",
                field=f"{field_name}[{i}]",
            )


def _unique(kind: str, names: Iterable[str]) -> list[str]:
    seen: set[str] = set()
    out = []
    for n in names:
        if n in seen:
            raise MissionError(f"duplicate {kind} name {n!r}")
        seen.add(n)
        out.append(n)
    return out
