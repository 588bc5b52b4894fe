"""cpfleet: mission planning for fleets of underwater robots with constraint programming.

The public names below are imported on first use (:pep:`562`), so that
``import cpfleet`` and the command line start in a fraction of a second and a
Ctrl-C while they start is handled by the command line, not lost in an
import.  ``from cpfleet import solve`` and ``cpfleet.solve(...)`` work as
usual; :func:`solve` lives in :mod:`cpfleet.pipeline`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    **dict.fromkeys(
        (
            "CpfleetError",
            "CpfleetInputError",
            "MissionError",
            "MissionFormatError",
            "PddlSyntaxError",
            "PlanFormatError",
            "UnsupportedPddlError",
        ),
        "cpfleet.exceptions",
    ),
    **dict.fromkeys(
        (
            "ASV",
            "AUV",
            "Capability",
            "DockingPoint",
            "DomainConstants",
            "Goal",
            "GoalKind",
            "Mission",
            "ObservationPoint",
            "TransmissionCentre",
            "Waypoint",
        ),
        "cpfleet.mission",
    ),
    **dict.fromkeys(
        ("TimedAction", "TimedPlan", "parse_plan", "read_plan", "write_plan"), "cpfleet.plan"
    ),
    **dict.fromkeys(("Result", "Status"), "cpfleet.result"),
    **dict.fromkeys(
        (
            "BatteryFault",
            "DelayFault",
            "Event",
            "EventKind",
            "ExecutionReport",
            "Perturbation",
            "ReplanPolicy",
            "SeaCurrent",
            "SimulationConfig",
            "SimulationResult",
            "execute",
            "simulate",
        ),
        "cpfleet.simulator",
    ),
    "solve": "cpfleet.pipeline",
}

__all__ = [
    "ASV",
    "AUV",
    "BatteryFault",
    "Capability",
    "CpfleetError",
    "CpfleetInputError",
    "DelayFault",
    "DockingPoint",
    "DomainConstants",
    "Event",
    "EventKind",
    "ExecutionReport",
    "Goal",
    "GoalKind",
    "Mission",
    "MissionError",
    "MissionFormatError",
    "ObservationPoint",
    "PddlSyntaxError",
    "Perturbation",
    "PlanFormatError",
    "ReplanPolicy",
    "Result",
    "SeaCurrent",
    "SimulationConfig",
    "SimulationResult",
    "Status",
    "TimedAction",
    "TimedPlan",
    "TransmissionCentre",
    "UnsupportedPddlError",
    "Waypoint",
    "__version__",
    "execute",
    "parse_plan",
    "read_plan",
    "simulate",
    "solve",
    "write_plan",
]

if TYPE_CHECKING:
    from cpfleet.exceptions import (
        CpfleetError,
        CpfleetInputError,
        MissionError,
        MissionFormatError,
        PddlSyntaxError,
        PlanFormatError,
        UnsupportedPddlError,
    )
    from cpfleet.mission import (
        ASV,
        AUV,
        Capability,
        DockingPoint,
        DomainConstants,
        Goal,
        GoalKind,
        Mission,
        ObservationPoint,
        TransmissionCentre,
        Waypoint,
    )
    from cpfleet.pipeline import solve
    from cpfleet.plan import TimedAction, TimedPlan, parse_plan, read_plan, write_plan
    from cpfleet.result import Result, Status
    from cpfleet.simulator import (
        BatteryFault,
        DelayFault,
        Event,
        EventKind,
        ExecutionReport,
        Perturbation,
        ReplanPolicy,
        SeaCurrent,
        SimulationConfig,
        SimulationResult,
        execute,
        simulate,
    )


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'cpfleet' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
