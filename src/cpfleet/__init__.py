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
from cpfleet.solve import solve

__version__ = "0.1.0"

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
