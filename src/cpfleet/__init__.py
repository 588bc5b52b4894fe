"""cpfleet: mission planning for fleets of underwater robots with constraint programming."""

from cpfleet.exceptions import (
    CpfleetError,
    CpfleetInputError,
    MissionError,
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
from cpfleet.plan import TimedAction, TimedPlan, parse_plan, read_plan, write_plan
from cpfleet.result import Result, Status
from cpfleet.solve import solve

__version__ = "0.1.0"

__all__ = [
    "ASV",
    "AUV",
    "Capability",
    "CpfleetError",
    "CpfleetInputError",
    "DockingPoint",
    "DomainConstants",
    "Goal",
    "GoalKind",
    "Mission",
    "MissionError",
    "ObservationPoint",
    "PddlSyntaxError",
    "PlanFormatError",
    "Result",
    "Status",
    "TimedAction",
    "TimedPlan",
    "TransmissionCentre",
    "UnsupportedPddlError",
    "Waypoint",
    "__version__",
    "parse_plan",
    "read_plan",
    "solve",
    "write_plan",
]
