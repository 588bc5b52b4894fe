"""Write a :class:`~cpfleet.mission.Mission` as a PDDL2.1 problem of the oil-platform domain.

Two flavours share one writer:

``"cpfleet"``
    For cpfleet's own domain (``pddl/cpfleet_domain.pddl``): the mission's
    :class:`~cpfleet.mission.DomainConstants` are written as 0-ary numeric
    fluents (``(= (time-addition-factor) 3)``) and every dock is marked with
    ``(docking_point wp)``.
``"icaps2019"``
    For the published ICAPS 2019 domain ``domain_surface_auvs``, which
    hard-codes the constants and knows at most three docks (``dock_pos1..3``);
    a mission that needs more raises :class:`~cpfleet.exceptions.MissionError`.

Numbers are printed as the exact decimal expansion of the Python float (never
in exponent notation), so reading a problem back yields the same floats.
PDDL tools ignore comments; the writer uses structured comments to keep what
PDDL cannot say (see :data:`COMMENT_PREFIX`):

``; cpfleet-coordinates wp21 12.5 40.0 depth=3.0 region=1``
    A waypoint's coordinates (depth and region only when set).
``; cpfleet-description "json string"``
    The mission's description.
``; cpfleet-derived distance close_to rexrov_can_act``
    Which fact families were derived from the mission's defaults (Euclidean
    distances, nearest-dock allocation, permission everywhere) rather than
    given explicitly, so that a reader can restore ``None`` for them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Mapping
from decimal import Decimal
from pathlib import Path
from typing import Literal

from cpfleet.exceptions import MissionError
from cpfleet.mission import DomainConstants, GoalKind, Mission
from cpfleet.resources import domain_path

__all__ = [
    "COMMENT_PREFIX",
    "CONSTANT_FUNCTIONS",
    "DOMAIN_NAMES",
    "Flavour",
    "Metric",
    "domain_file",
    "format_number",
    "problem_to_pddl",
    "write_problem",
]

Flavour = Literal["cpfleet", "icaps2019"]
Metric = Literal["makespan", "total-distance"]

#: The ``(define (domain ...))`` name of each flavour's domain.
DOMAIN_NAMES: dict[str, str] = {
    "cpfleet": "cpfleet_surface_auvs",
    "icaps2019": "domain_surface_auvs",
}

#: :class:`DomainConstants` field -> 0-ary PDDL function of cpfleet's domain.
#: ``circle_perimeter`` is missing on purpose: ``(circle-perimeter)`` exists in
#: both flavours and is always written.
CONSTANT_FUNCTIONS: dict[str, str] = {
    "time_addition_factor": "time-addition-factor",
    "explore_time_factor": "explore-time-factor",
    "navigation_reserve": "navigation-energy-reserve",
    "refuel_threshold": "refuel-energy-threshold",
    "recharge_amount": "recharge-amount",
    "undock_duration": "undock-duration",
    "send_duration": "send-duration",
    "take_image_duration": "take-image-duration",
    "take_sample_duration": "take-sample-duration",
    "target_approach_duration": "target-approach-duration",
    "target_id_duration": "target-id-duration",
    "undock_energy": "undock-energy",
    "send_energy": "send-energy",
    "action_energy": "action-energy",
    "action_min_energy": "action-min-energy",
    "send_image_min_energy": "send-image-min-energy",
    "send_sample_min_energy": "send-sample-min-energy",
}

#: Every structured comment starts with this (after ``;`` and spaces).
COMMENT_PREFIX = "cpfleet-"

#: Number of docks the published domain can mark (``dock_pos1`` .. ``dock_pos3``).
ICAPS2019_MAX_DOCKS = 3

_METRIC_FLUENTS: dict[str, str] = {"makespan": "total-time", "total-distance": "total-distance"}


def domain_file(flavour: Flavour = "cpfleet") -> Path:
    """Path of the PDDL domain file matching ``flavour``.

    Raises
    ------
    ValueError
        For ``"icaps2019"`` (the published domain is not bundled: pass its path
        yourself) and for an unknown flavour.
    """
    if flavour == "cpfleet":
        return domain_path()
    if flavour == "icaps2019":
        raise ValueError(
            "the published ICAPS 2019 domain (domain_surface_auvs) is not bundled with "
            "cpfleet; pass the path of your copy of it"
        )
    raise ValueError(f"unknown PDDL flavour {flavour!r}; expected one of {sorted(DOMAIN_NAMES)}")


def format_number(value: float) -> str:
    """``value`` as a PDDL number: the exact decimal of its ``repr``, never in exponent form.

    Integers print without a decimal point; ``float(format_number(x)) == x``.

    Raises
    ------
    ValueError
        When ``value`` is not finite.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"expected a number, got {value!r}")
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f"PDDL numbers must be finite, got {value!r}")
    if value == 0:
        return "0.0"
    text = format(Decimal(repr(value)), "f")
    if "." not in text:
        text += ".0"
    return text


def problem_to_pddl(
    mission: Mission,
    *,
    flavour: Flavour = "cpfleet",
    can_act: Mapping[str, Iterable[str]] | None = None,
    metric: Metric | None = "makespan",
    name: str | None = None,
) -> str:
    """The PDDL problem text of ``mission``.

    Parameters
    ----------
    mission
        The mission to write.
    flavour
        ``"cpfleet"`` for cpfleet's domain, ``"icaps2019"`` for the published one.
    can_act
        ``{auv: waypoints}`` written as ``rexrov_can_act`` facts (an AUV missing
        from the mapping may act nowhere).  ``None`` uses ``mission.can_act``,
        and when that is ``None`` too, every AUV may act at every waypoint.
    metric
        ``"makespan"`` writes ``(:metric minimize (total-time))``,
        ``"total-distance"`` ``(:metric minimize (total-distance))``, ``None``
        no metric.
    name
        Problem name; defaults to ``mission.name``.

    Raises
    ------
    MissionError
        When ``can_act`` names an unknown AUV or waypoint, when ``name`` is not
        a PDDL name, or when the ``"icaps2019"`` flavour cannot express the
        mission (non-default constants, more than three docks).
    ValueError
        For an unknown flavour or metric.
    """
    if flavour not in DOMAIN_NAMES:
        raise ValueError(
            f"unknown PDDL flavour {flavour!r}; expected one of {sorted(DOMAIN_NAMES)}"
        )
    if metric is not None and metric not in _METRIC_FLUENTS:
        raise ValueError(f"unknown metric {metric!r}; expected one of {sorted(_METRIC_FLUENTS)}")
    problem_name = mission.name if name is None else name
    _check_problem_name(problem_name)
    if flavour == "icaps2019":
        _check_icaps2019(mission)
    permissions = _permissions(mission, can_act)

    lines: list[str] = []
    derived_can_act = can_act is None and mission.can_act is None
    lines.extend(_header_comments(mission, derived_can_act=derived_can_act))
    lines.append(f"(define (problem {problem_name})")
    lines.append(f"(:domain {DOMAIN_NAMES[flavour]})")
    lines.extend(_objects_section(mission))
    lines.append("(:init")
    for block in _init_blocks(mission, flavour, permissions):
        lines.extend(f"    {item}" for item in block)
        lines.append("")
    if lines[-1] == "":
        lines.pop()
    lines.append(")")
    lines.extend(_goal_section(mission))
    if metric is not None:
        lines.append(f"(:metric minimize ({_METRIC_FLUENTS[metric]}))")
    lines.append(")")
    return "\n".join(lines) + "\n"


def write_problem(
    mission: Mission,
    path: str | Path,
    *,
    flavour: Flavour = "cpfleet",
    can_act: Mapping[str, Iterable[str]] | None = None,
    metric: Metric | None = "makespan",
    name: str | None = None,
) -> None:
    """Write :func:`problem_to_pddl` of ``mission`` to the file ``path`` (UTF-8, atomically)."""
    from cpfleet.files import write_text_atomic

    text = problem_to_pddl(mission, flavour=flavour, can_act=can_act, metric=metric, name=name)
    write_text_atomic(path, text)


# ---------------------------------------------------------------------------
# checks
# ---------------------------------------------------------------------------


def _check_problem_name(name: object) -> None:
    if not isinstance(name, str) or not name or not (name[0].isascii() and name[0].isalpha()):
        raise MissionError(f"problem name must be a PDDL name, got {name!r}", field="name")
    if not all(ch.isascii() and (ch.isalnum() or ch in "_-") for ch in name):
        raise MissionError(f"problem name must be a PDDL name, got {name!r}", field="name")


def _check_icaps2019(mission: Mission) -> None:
    defaults = DomainConstants()
    differing = [
        f"{field}={getattr(mission.constants, field)!r} (published: {getattr(defaults, field)!r})"
        for field in CONSTANT_FUNCTIONS
        if getattr(mission.constants, field) != getattr(defaults, field)
    ]
    if differing:
        raise MissionError(
            "the icaps2019 flavour cannot express these domain constants, which the "
            "published domain hard-codes: " + ", ".join(differing) + "; use the cpfleet flavour",
            field="constants",
        )
    if len(mission.docks) > ICAPS2019_MAX_DOCKS:
        raise MissionError(
            f"the icaps2019 flavour marks at most {ICAPS2019_MAX_DOCKS} docks (dock_pos1..3), "
            f"the mission has {len(mission.docks)}; use the cpfleet flavour",
            field="docks",
        )


def _permissions(
    mission: Mission, can_act: Mapping[str, Iterable[str]] | None
) -> dict[str, frozenset[str]]:
    """``{auv: waypoints}`` to write as ``rexrov_can_act`` facts."""
    if can_act is None:
        if mission.can_act is not None:
            return {a.name: frozenset(mission.can_act.get(a.name, ())) for a in mission.auvs}
        every = frozenset(mission.waypoint_names)
        return {a.name: every for a in mission.auvs}
    auv_names = {a.name for a in mission.auvs}
    wp_names = set(mission.waypoint_names)
    result: dict[str, frozenset[str]] = {a.name: frozenset() for a in mission.auvs}
    for auv_name, wps in can_act.items():
        if auv_name not in auv_names:
            raise MissionError(f"can_act refers to unknown AUV {auv_name!r}", field="can_act")
        wp_set = frozenset(wps)
        unknown = sorted(wp_set - wp_names)
        if unknown:
            raise MissionError(
                f"can_act of AUV {auv_name!r} refers to unknown waypoint {unknown[0]!r}",
                field="can_act",
            )
        result[auv_name] = wp_set
    return result


# ---------------------------------------------------------------------------
# sections
# ---------------------------------------------------------------------------


def _header_comments(mission: Mission, *, derived_can_act: bool) -> list[str]:
    lines = [f"; {COMMENT_PREFIX}problem written by cpfleet from mission {mission.name!r}"]
    if mission.description:
        lines.append(f"; {COMMENT_PREFIX}description {json.dumps(mission.description)}")
    derived = []
    if mission.distance_table is None:
        derived.append("distance")
    if mission.close_to is None:
        derived.append("close_to")
    if derived_can_act:
        derived.append("rexrov_can_act")
    if derived:
        lines.append(f"; {COMMENT_PREFIX}derived {' '.join(derived)}")
    for wp in mission.waypoints:
        x, y = format_number(wp.x), format_number(wp.y)
        line = f"; {COMMENT_PREFIX}coordinates {wp.name} {x} {y}"
        if wp.depth is not None:
            line += f" depth={format_number(wp.depth)}"
        if wp.region is not None:
            line += f" region={wp.region}"
        lines.append(line)
    return lines


def _objects_section(mission: Mission) -> list[str]:
    by_type: dict[str, list[str]] = {}
    for obj, pddl_type in mission.iter_objects():
        by_type.setdefault(pddl_type, []).append(obj)
    lines = ["(:objects"]
    for pddl_type, names in by_type.items():
        lines.append(f"    {' '.join(names)} - {pddl_type}")
    lines.append(")")
    return lines


def _init_blocks(
    mission: Mission, flavour: Flavour, permissions: Mapping[str, frozenset[str]]
) -> Iterator[list[str]]:
    """The ``:init`` items, in blocks separated by blank lines."""
    if mission.asv is not None:
        asv = mission.asv
        yield [
            f"(robot_surface_at {asv.name} {asv.start})",
            f"(robot_surface_available {asv.name})",
        ]
        yield [
            _fluent("robot_surface_energy_capacity", asv.energy_capacity, asv.name),
            _fluent("robot_surface_consumption_rate", asv.consumption_rate, asv.name),
            _fluent("robot_surface_recharge_rate", asv.recharge_rate, asv.name),
            _fluent("robot_surface_avg_forward_speed", asv.speed, asv.name),
            _fluent("robot_surface_energy", asv.energy_capacity, asv.name),
        ]
    for auv in mission.auvs:
        facts = [
            f"(rexrov_at {auv.name} {auv.start})",
            f"(rexrov_available {auv.name})",
            f"(rexrov_undocked {auv.name})",
        ]
        if auv.capable:
            facts.append(f"(rexrov_capable {auv.name})")
        if auv.camera is not None:
            facts.append(f"(rexrov_on_board {auv.camera} {auv.name})")
            facts.append(f"(rexrov_camera_free {auv.camera})")
        if auv.perception_sensor is not None:
            facts.append(f"(rexrov_on_board {auv.perception_sensor} {auv.name})")
            facts.append(f"(rexrov_perception_sensor_free {auv.perception_sensor})")
        facts.extend(
            [
                _fluent("rexrov_energy_capacity", auv.energy_capacity, auv.name),
                _fluent("rexrov_consumption_rate", auv.consumption_rate, auv.name),
                _fluent("rexrov_recharge_rate", auv.recharge_rate, auv.name),
                _fluent("rexrov_avg_forward_speed", auv.speed, auv.name),
                _fluent("rexrov_energy", auv.energy, auv.name),
                _fluent("rexrov_sample_data", auv.initial_sample_data, auv.name),
                _fluent("rexrov_sample_data_capacity", auv.sample_capacity, auv.name),
                _fluent("rexrov_image_data", auv.initial_image_data, auv.name),
                _fluent("rexrov_image_data_capacity", auv.image_capacity, auv.name),
            ]
        )
        yield facts
    if mission.transmission_centre is not None:
        centre = mission.transmission_centre.waypoint
        yield [f"(control_centre_at {centre})", f"(channel_free {centre})"]
    observations = [f"(observation_at {o.name} {o.waypoint})" for o in mission.observation_points]
    observations += [
        _fluent("ob_image_capture", o.image_data, o.name)
        for o in mission.observation_points
        if o.image_data is not None
    ]
    observations += [
        _fluent("ob_sample_inspection", o.sample_data, o.name)
        for o in mission.observation_points
        if o.sample_data is not None
    ]
    yield observations
    docks: list[str] = []
    if flavour == "cpfleet":
        docks += [f"(docking_point {d.waypoint})" for d in mission.docks]
    docks += [
        f"(dock_pos{i} {d.waypoint})"
        for i, d in enumerate(mission.docks[:ICAPS2019_MAX_DOCKS], start=1)
    ]
    allocation = mission.refuel_allocation()
    docks += [
        f"(close_to {wp} {allocation[wp]})" for wp in mission.waypoint_names if wp in allocation
    ]
    yield docks
    yield [
        f"(rexrov_can_act {auv.name} {wp})"
        for auv in mission.auvs
        for wp in mission.waypoint_names
        if wp in permissions.get(auv.name, frozenset())
    ]
    yield list(_distance_facts(mission))
    general = [
        _fluent("circle-perimeter", mission.constants.circle_perimeter),
        _fluent("total-distance", 0),
    ]
    if flavour == "cpfleet":
        general += [
            _fluent(function, getattr(mission.constants, field))
            for field, function in CONSTANT_FUNCTIONS.items()
        ]
    yield general


def _distance_facts(mission: Mission) -> Iterator[str]:
    """``(= (distance a b) d)`` for every ordered pair whose distance the mission defines."""
    names = mission.waypoint_names
    for a in names:
        for b in names:
            if mission.has_distance(a, b):
                yield _fluent("distance", mission.distance(a, b), a, b)


def _goal_section(mission: Mission) -> list[str]:
    lines = ["(:goal (and"]
    for goal in mission.goals:
        if goal.kind is GoalKind.DATA:
            lines.append(f"    ({goal.kind.predicate} {goal.target})")
        else:
            wp = mission.goal_waypoint(goal)
            lines.append(f"    ({goal.kind.predicate} {wp} {goal.target})")
    lines.append("))")
    return lines


def _fluent(function: str, value: float, *args: str) -> str:
    head = " ".join((function, *args))
    return f"(= ({head}) {format_number(value)})"
