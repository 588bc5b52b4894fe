"""Events that the simulator and the dispatcher report while a plan is executed.

An :class:`Event` is a record of something that happened at one instant to one
vehicle (or to the mission as a whole): an early or late arrival, the battery
crossing the reserve or running dry, the ASV missing at a rendezvous, a store
overflowing, a goal being achieved, a replan.  Events are data: they are never
raised, and nothing that goes wrong during an execution is hidden from them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

__all__ = ["Event", "EventKind", "Severity"]


class Severity(StrEnum):
    """How serious an event is.

    ``info`` events are the normal course of a mission (goals achieved,
    replans), ``warning`` events are deviations the mission survives (an early
    or late arrival, the energy below the reserve, a domain condition that did
    not hold), ``error`` events are failures (the battery empty, the ASV absent,
    data lost).
    """

    INFO = "info"
    WARNING = "warning"
    ERROR = "error"


class EventKind(StrEnum):
    """What happened."""

    #: A vehicle reached the end of a move earlier than its nominal travel time.
    ARRIVAL_EARLY = "arrival_early"
    #: A vehicle reached the end of a move later than its nominal travel time.
    ARRIVAL_LATE = "arrival_late"
    #: An action ended later than expected (its planned end, as pushed by what it waits for).
    ACTION_LATE = "action_late"
    #: An AUV's energy fell below the navigation reserve.
    ENERGY_BELOW_RESERVE = "energy_below_reserve"
    #: An AUV's battery ran dry: the vehicle stopped where it was.
    ENERGY_DEPLETED = "energy_depleted"
    #: An AUV reached its refuelling dock and the ASV was not there.
    ASV_ABSENT = "asv_absent"
    #: An AUV took data with a full store: the data did not fit.
    STORAGE_OVERFLOW = "storage_overflow"
    #: A vehicle could not make headway against the current.
    NO_HEADWAY = "no_headway"
    #: A condition of the domain did not hold when an action started.
    CONDITION_VIOLATED = "condition_violated"
    #: An action could not be executed (vehicle lost or elsewhere) and was dropped.
    ACTION_SKIPPED = "action_skipped"
    #: An action was withheld because starting it would be unsafe.
    ACTION_CANCELLED = "action_cancelled"
    #: Pending actions waited for a condition that could never become true.
    ACTION_BLOCKED = "action_blocked"
    #: A goal predicate of the mission became true.
    GOAL_ACHIEVED = "goal_achieved"
    #: The dispatcher replaced the rest of the plan by a new one.
    REPLAN = "replan"
    #: A replan was attempted and the planner returned no plan.
    REPLAN_FAILED = "replan_failed"


_SEVERITY = {
    EventKind.ARRIVAL_EARLY: Severity.WARNING,
    EventKind.ARRIVAL_LATE: Severity.WARNING,
    EventKind.ACTION_LATE: Severity.WARNING,
    EventKind.ENERGY_BELOW_RESERVE: Severity.WARNING,
    EventKind.ENERGY_DEPLETED: Severity.ERROR,
    EventKind.ASV_ABSENT: Severity.ERROR,
    EventKind.STORAGE_OVERFLOW: Severity.ERROR,
    EventKind.NO_HEADWAY: Severity.ERROR,
    EventKind.CONDITION_VIOLATED: Severity.WARNING,
    EventKind.ACTION_SKIPPED: Severity.ERROR,
    EventKind.ACTION_CANCELLED: Severity.ERROR,
    EventKind.ACTION_BLOCKED: Severity.ERROR,
    EventKind.GOAL_ACHIEVED: Severity.INFO,
    EventKind.REPLAN: Severity.INFO,
    EventKind.REPLAN_FAILED: Severity.ERROR,
}


@dataclass(frozen=True, slots=True)
class Event:
    """One reported event.

    Parameters
    ----------
    time
        Simulation time in seconds.
    kind
        What happened.
    vehicle
        The vehicle concerned, or ``None`` for mission-wide events.
    message
        A one-line human-readable description.
    action
        The plan action concerned, as its signature ``(name args...)``, if any.
    value
        A number qualifying the event (seconds early or late, the energy, the
        overflowing units), if any.
    data
        Further structured details (JSON-compatible values).
    """

    time: float
    kind: EventKind
    vehicle: str | None
    message: str
    action: str | None = None
    value: float | None = None
    data: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def severity(self) -> Severity:
        """The kind's severity (see :class:`Severity`)."""
        return _SEVERITY[self.kind]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-compatible dictionary of the event."""
        out: dict[str, Any] = {
            "time": round(self.time, 6),
            "kind": self.kind.value,
            "severity": self.severity.value,
            "vehicle": self.vehicle,
            "message": self.message,
        }
        if self.action is not None:
            out["action"] = self.action
        if self.value is not None:
            out["value"] = round(self.value, 6)
        if self.data:
            out["data"] = dict(self.data)
        return out

    def __str__(self) -> str:
        who = f" {self.vehicle}" if self.vehicle else ""
        return f"{self.time:10.2f}s [{self.severity.value}] {self.kind.value}{who}: {self.message}"
