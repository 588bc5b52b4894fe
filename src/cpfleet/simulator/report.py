"""Results of an execution: traces, executed actions, and the execution report.

:class:`SimulationResult` holds what the simulator recorded (each vehicle's
trajectory, energy and storage over time, every event, each action as
executed, the goals achieved and lost).  :class:`ExecutionReport` adds what the
dispatcher did (the replans, with their cause and time, and the plans it
adopted) and serialises to JSON for ``cpfleet simulate --report-out``.

The *energy margin* of an AUV is ``min_t (e(t) - reserve)``: negative when the
battery went below the reserve, ``-reserve`` when it ran dry.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from cpfleet.mission import Goal, Mission
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.simulator.config import SimulationConfig
from cpfleet.simulator.events import Event, EventKind, Severity
from cpfleet.simulator.kinematics import FloatArray
from cpfleet.simulator.vehicles import VehicleKind
from cpfleet.vocabulary import TICKS_PER_SECOND

__all__ = [
    "ActionStatus",
    "ExecutedAction",
    "ExecutionReport",
    "ReplanRecord",
    "SimulationResult",
    "VehicleTrace",
]


class ActionStatus(StrEnum):
    """What became of a plan action."""

    DONE = "done"
    FAILED = "failed"
    SKIPPED = "skipped"
    CANCELLED = "cancelled"
    SUPERSEDED = "superseded"
    BLOCKED = "blocked"


@dataclass(frozen=True)
class VehicleTrace:
    """One vehicle's recorded motion and resources.

    Attributes
    ----------
    name, kind
        The vehicle.
    t, x, y
        Sample times (non-decreasing; a time may repeat where a value jumps)
        and positions.
    energy
        Battery level at each sample (AUVs), else ``None``.
    storage_t, image, sample
        Store levels as a step function: the levels hold from each time on
        (AUVs), else ``None``.
    capacity, image_capacity, sample_capacity
        The AUV's capacities (0 for the ASV).
    """

    name: str
    kind: VehicleKind
    t: FloatArray
    x: FloatArray
    y: FloatArray
    energy: FloatArray | None = None
    storage_t: FloatArray | None = None
    image: FloatArray | None = None
    sample: FloatArray | None = None
    capacity: float = 0.0
    image_capacity: int = 0
    sample_capacity: int = 0

    def position_at(self, times: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Positions at ``times`` (linear interpolation between samples)."""
        return np.interp(times, self.t, self.x), np.interp(times, self.t, self.y)

    def energy_at(self, times: FloatArray) -> FloatArray:
        """Energy at ``times`` (linear interpolation); raises for the ASV."""
        if self.energy is None:
            raise ValueError(f"{self.name} has no energy profile")
        result: FloatArray = np.interp(times, self.t, self.energy)
        return result

    @property
    def min_energy(self) -> float | None:
        return float(self.energy.min()) if self.energy is not None and self.energy.size else None

    @property
    def distance(self) -> float:
        """Length of the recorded ground track."""
        return float(np.hypot(np.diff(self.x), np.diff(self.y)).sum())


@dataclass(frozen=True, slots=True)
class ExecutedAction:
    """A plan action and what became of it.

    Attributes
    ----------
    action
        The action as planned (absolute plan times).
    status
        Done, failed, skipped, cancelled, superseded by a replan, or blocked.
    start, end
        Actual start and end times (``None`` when it never ran).
    plan
        Which plan it belongs to: 0 for the first, ``k`` for the ``k``-th replan.
    reason
        Why it failed or was dropped.
    """

    action: TimedAction
    status: ActionStatus
    start: float | None = None
    end: float | None = None
    plan: int = 0
    reason: str | None = None

    @property
    def delay(self) -> float | None:
        """Actual end minus planned end (``None`` when it never ended)."""
        if self.end is None:
            return None
        return self.end - float(self.action.end)

    def to_dict(self) -> dict[str, Any]:
        return {
            "action": self.action.signature,
            "planned_start": float(self.action.start),
            "planned_duration": float(self.action.duration),
            "status": self.status.value,
            "start": self.start,
            "end": self.end,
            "plan": self.plan,
            "reason": self.reason,
        }


@dataclass(frozen=True)
class SimulationResult:
    """What one execution of a plan produced (see the module docstring).

    Attributes
    ----------
    mission, plan
        The mission and the (first) plan executed.
    config
        The simulation settings.
    traces
        Per-vehicle trajectories and profiles.
    events
        Every event, in time order.
    actions
        Every action of every adopted plan, with its fate.
    planned_makespan
        The first plan's makespan.
    executed_makespan
        When the last action that ran ended.
    goals_achieved
        ``(goal, time)`` for each mission goal achieved, in time order.
    goals_lost
        Mission goals not achieved.
    reserve
        The energy reserve used for margins.
    wall_time
        Seconds the execution took to compute.
    """

    mission: Mission
    plan: TimedPlan
    config: SimulationConfig
    traces: Mapping[str, VehicleTrace]
    events: tuple[Event, ...]
    actions: tuple[ExecutedAction, ...]
    planned_makespan: float
    executed_makespan: float
    goals_achieved: tuple[tuple[Goal, float], ...]
    goals_lost: tuple[Goal, ...]
    reserve: float
    wall_time: float = 0.0

    @property
    def success(self) -> bool:
        """Every goal achieved and no error event."""
        return not self.goals_lost and not self.errors

    @property
    def errors(self) -> tuple[Event, ...]:
        return tuple(e for e in self.events if e.severity is Severity.ERROR)

    def events_of(self, kind: EventKind) -> tuple[Event, ...]:
        return tuple(e for e in self.events if e.kind is kind)

    @property
    def min_energy(self) -> dict[str, float]:
        """Least energy over time per AUV."""
        out: dict[str, float] = {}
        for name, tr in self.traces.items():
            m = tr.min_energy
            if m is not None:
                out[name] = m
        return out

    @property
    def min_energy_margin(self) -> dict[str, float]:
        """``min_t (e(t) - reserve)`` per AUV."""
        return {k: v - self.reserve for k, v in self.min_energy.items()}

    @property
    def executed_plan(self) -> TimedPlan:
        """The actions that ran to completion, with their actual start and duration."""
        out = []
        for ea in self.actions:
            if ea.status is ActionStatus.DONE and ea.start is not None and ea.end is not None:
                start = Fraction(round(ea.start * TICKS_PER_SECOND), TICKS_PER_SECOND)
                end = Fraction(round(ea.end * TICKS_PER_SECOND), TICKS_PER_SECOND)
                out.append(TimedAction(start, ea.action.name, ea.action.args, end - start))
        return TimedPlan(tuple(out))

    def summary(self) -> dict[str, Any]:
        """Headline numbers as a JSON-compatible dictionary."""
        return {
            "planned_makespan": round(self.planned_makespan, 6),
            "executed_makespan": round(self.executed_makespan, 6),
            "goals_achieved": len(self.goals_achieved),
            "goals_lost": len(self.goals_lost),
            "min_energy_margin": _rounded(self.min_energy_margin),
            "errors": len(self.errors),
        }


def _rounded(values: Mapping[str, float]) -> dict[str, float]:
    return {k: round(v, 6) for k, v in values.items()}


@dataclass(frozen=True, slots=True)
class ReplanRecord:
    """One replanning of the dispatcher.

    Attributes
    ----------
    time
        When it was triggered.
    cause
        ``delay``, ``energy``, ``consumption``, ``condition``, ``vehicle_lost``,
        ``blocked`` or ``request``.
    detail
        What exactly triggered it.
    status
        ``adopted`` (a new plan replaced the rest), ``failed`` (the planner
        found none: the old plan went on) or ``done`` (no goal was left).
    planning_time
        Wall-clock seconds the planner took.
    goals
        Goals the new plan had to achieve.
    actions
        Actions of the adopted plan.
    planned_end
        Planned makespan of the adopted plan (absolute time), if adopted.
    clock_cuts
        The planner's stages its time limit cut short (:class:`~cpfleet.simulator.
        replanning.PlanRequest`'s ``cuts``): the replan then depends on the
        machine's speed.
    """

    time: float
    cause: str
    detail: str
    status: str
    planning_time: float = 0.0
    goals: int = 0
    actions: int = 0
    planned_end: float | None = None
    clock_cuts: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": round(self.time, 6),
            "cause": self.cause,
            "detail": self.detail,
            "status": self.status,
            "planning_time": round(self.planning_time, 6),
            "goals": self.goals,
            "actions": self.actions,
            "planned_end": None if self.planned_end is None else round(self.planned_end, 6),
            "clock_cuts": list(self.clock_cuts),
        }


@dataclass(frozen=True)
class ExecutionReport:
    """The outcome of executing a mission with the dispatcher.

    Attributes
    ----------
    simulation
        What the simulator recorded.
    replans
        Every replanning attempt, in time order.
    plans
        The plans adopted, the first one and one per successful replan, in
        absolute time.
    replan_enabled
        Whether the dispatcher was allowed to replan.
    first_plan_cuts
        When :func:`~cpfleet.simulator.execute` planned the first plan itself
        (no plan given), the stages its planner's time limit cut short
        (:class:`~cpfleet.simulator.replanning.PlanRequest`'s ``cuts``): that
        plan, and so the whole execution, then depends on the machine's speed.
        Empty for a given plan.
    """

    simulation: SimulationResult
    replans: tuple[ReplanRecord, ...] = ()
    plans: tuple[TimedPlan, ...] = field(default=())
    replan_enabled: bool = True
    first_plan_cuts: tuple[str, ...] = ()

    @property
    def planned_makespan(self) -> float:
        return self.simulation.planned_makespan

    @property
    def executed_makespan(self) -> float:
        return self.simulation.executed_makespan

    @property
    def goals_achieved(self) -> tuple[tuple[Goal, float], ...]:
        return self.simulation.goals_achieved

    @property
    def goals_lost(self) -> tuple[Goal, ...]:
        return self.simulation.goals_lost

    @property
    def min_energy_margin(self) -> dict[str, float]:
        return self.simulation.min_energy_margin

    @property
    def adopted_replans(self) -> int:
        return sum(1 for r in self.replans if r.status == "adopted")

    @property
    def events(self) -> tuple[Event, ...]:
        return self.simulation.events

    @property
    def success(self) -> bool:
        return self.simulation.success

    def to_dict(self, *, events: bool = True, actions: bool = False) -> dict[str, Any]:
        """A JSON-compatible dictionary (headline numbers first)."""
        sim = self.simulation
        margins = sim.min_energy_margin
        out: dict[str, Any] = {
            "mission": sim.mission.name,
            "planned_makespan": round(sim.planned_makespan, 6),
            "executed_makespan": round(sim.executed_makespan, 6),
            "replans": len(self.replans),
            "replans_adopted": self.adopted_replans,
            "goals_total": len(sim.mission.goals),
            "goals_achieved": len(sim.goals_achieved),
            "goals_lost": len(sim.goals_lost),
            "min_energy_margin": round(min(margins.values()), 6) if margins else None,
            "min_energy_margin_per_vehicle": _rounded(margins),
            "min_energy": _rounded(sim.min_energy),
            "reserve": sim.reserve,
            "errors": len(sim.errors),
            "warnings": sum(1 for e in sim.events if e.severity is Severity.WARNING),
            "replan_enabled": self.replan_enabled,
            "step": sim.config.step,
            "wall_time": round(sim.wall_time, 6),
            "replan_log": [r.to_dict() for r in self.replans],
            "first_plan_clock_cuts": list(self.first_plan_cuts),
            "lost_goals": [str(g) for g in sim.goals_lost],
            "achieved_goals": [
                {"goal": str(g), "time": round(t, 6)} for g, t in sim.goals_achieved
            ],
        }
        if events:
            out["events"] = [
                e.to_dict() for e in sim.events if e.kind is not EventKind.GOAL_ACHIEVED
            ]
        if actions:
            out["actions"] = [a.to_dict() for a in sim.actions]
        return out

    def to_json(self, **kwargs: bool) -> str:
        return json.dumps(self.to_dict(**kwargs), indent=2) + "\n"

    def write_json(self, path: str | Path, **kwargs: bool) -> None:
        """Write :meth:`to_json` to ``path`` atomically (see :mod:`cpfleet.files`)."""
        from cpfleet.files import write_text_atomic

        write_text_atomic(path, self.to_json(**kwargs))
