"""What a mission report shows, read from a plan, a result and an execution.

Three records, each built from what cpfleet produces and independent of the
page's drawing:

* :class:`Headline` -- the header: mission, status, makespan, bound, gap and
  what the bound holds for, and the plan's verdict with the domain it was
  checked against.  From a :class:`~cpfleet.result.Result`
  (:meth:`Headline.from_result`) or from a plan file, whose ``;`` header
  lines written by ``cpfleet solve`` carry the status, mode and bound
  (:meth:`Headline.from_plan`).
* :class:`Leg` -- one action of one vehicle, grounded against the mission:
  where it starts and ends, when, and the AUV's energy before and after as
  the domain's effects say (:func:`~cpfleet.simulator.replay.replay_plan`).
* :class:`Execution` -- what an execution recorded: planned and executed
  makespans, replans, lost goals, events and the actions as they ran.  From
  the JSON report of ``cpfleet simulate --report-out``
  (:meth:`Execution.from_dict`) or from an
  :class:`~cpfleet.simulator.report.ExecutionReport` in memory
  (:meth:`Execution.from_report`, which also keeps the recorded trajectories).

A bound from ``ga`` mode holds for the goal allocation that was chosen (no plan
with that allocation is shorter; another allocation may be), one from
``joint`` mode for every allocation (no plan of the mission is shorter): the
:attr:`~cpfleet.result.Result.bound_scope` ``allocation`` or ``mission``.

Positions over time (:func:`positions_at`): between its moves a vehicle stays
where its last move left it; during a move (a navigation, the ASV's
navigation, a refuel that carries the AUV to its dock) it goes in a straight
line at constant speed, ``p(t) = p0 + (t - s) / (e - s) * (p1 - p0)`` for a
move from ``p0`` to ``p1`` over ``[s, e]``; an exploration circles its point
and is drawn at it.  From an execution the recorded trajectories are
interpolated instead (:meth:`~cpfleet.simulator.report.VehicleTrace.position_at`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from cpfleet.exceptions import CpfleetInputError
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.simulator.actions import ActionKind, ground_action
from cpfleet.simulator.kinematics import FloatArray
from cpfleet.simulator.replay import DomainProfile, replay_plan
from cpfleet.simulator.report import ExecutionReport, SimulationResult, VehicleTrace

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = [
    "ExecutedRow",
    "Execution",
    "Headline",
    "Leg",
    "bound_scope",
    "plan_legs",
    "positions_at",
]

#: What a bound holds for, per :attr:`~cpfleet.result.Result.bound_scope`.
_SCOPES = {
    "allocation": "over plans within the chosen goal allocation: no plan with this "
    "allocation is shorter (another allocation may be)",
    "mission": "over every goal allocation: no plan of the mission is shorter",
}
#: The bound scope of each solve mode.
_MODE_SCOPES = {"ga": "allocation", "joint": "mission"}

_MODE_LINE = re.compile(
    r"cpfleet plan for mission (?P<mission>\S+) \((?P<mode>\w+) mode, (?P<solver>[^)]+)\)"
)
_STATUS_LINE = re.compile(
    r"status (?P<status>[^,]+), makespan (?P<makespan>[\d.]+) s, "
    r"lower bound (?P<bound>[\d.]+) s(?P<scope>[^,]*), gap (?P<gap>[\d.]+)%"
)
#: :func:`cpfleet.result.cut_text` in a plan file's header
_CUT_LINE = re.compile(r"the time limit cut (?P<stages>[\w, -]+?) short")


def bound_scope(scope: str | None) -> str:
    """What a lower bound of scope ``allocation`` or ``mission`` holds for, in words."""
    if scope is None:
        return "unknown: the solve mode was not recorded with the plan"
    return _SCOPES.get(scope, scope)


@dataclass(frozen=True)
class Headline:
    """The facts at the top of a report.

    Attributes
    ----------
    mission
        The mission's name.
    goals, actions
        How many goals the mission has and actions the plan has.
    makespan
        The plan's makespan in seconds.
    status, mode, solver
        The solve's status, mode (``ga`` or ``joint``) and the stage that
        produced the plan, when known.
    bound, gap
        The lower bound (seconds) and ``(makespan - bound) / makespan``, when known.
    scope
        What the bound holds for: ``allocation`` (``ga`` mode) or ``mission``
        (``joint`` mode), as :attr:`~cpfleet.result.Result.bound_scope`.
    plan_valid
        cpfleet's checker's verdict (``None``: not checked).
    domain, checked_problem
        The domain and the problem the plan was checked against.
    check_report
        The checker's report on an invalid plan.
    cut
        The stages the time limit's ceiling cut short, comma-separated
        (:attr:`~cpfleet.result.Result.clock_cuts`; ``None``: none, or not
        recorded): another run may give another plan.
    notes
        Further lines (the plan file's header, where the data came from).
    """

    mission: str
    goals: int
    actions: int
    makespan: float
    status: str | None = None
    mode: str | None = None
    solver: str | None = None
    bound: float | None = None
    gap: float | None = None
    plan_valid: bool | None = None
    domain: str | None = None
    checked_problem: str | None = None
    check_report: str | None = None
    notes: tuple[str, ...] = ()
    scope: str | None = None
    cut: str | None = None

    @property
    def bound_scope(self) -> str:
        """What :attr:`bound` holds for, in words."""
        return bound_scope(self.scope)

    @property
    def verdict(self) -> str:
        """``valid``, ``INVALID`` or ``not checked``, with the domain."""
        if self.plan_valid is None:
            return "not checked"
        word = "valid" if self.plan_valid else "INVALID"
        return f"{word} under domain {self.domain}" if self.domain else word

    @classmethod
    def from_result(cls, result: Result, mission: Mission) -> Headline:
        """The headline of a :func:`cpfleet.solve` result with a plan.

        Raises
        ------
        CpfleetInputError
            When the result has no plan (there is nothing to report on).
        """
        if result.plan is None:
            raise CpfleetInputError(
                f"no plan to report on: the mission {result.mission} is {result.status.value}"
            )
        return cls(
            mission=result.mission,
            goals=len(mission.goals),
            actions=len(result.plan),
            makespan=result.makespan,
            status=result.status.value,
            mode=result.mode,
            solver=result.solver,
            bound=float(result.lower_bound),
            gap=result.gap if math.isfinite(result.gap) else None,
            plan_valid=result.plan_valid,
            domain=result.domain_name,
            checked_problem=result.checked_problem,
            check_report=result.check_report,
            scope=result.bound_scope,
            cut=", ".join(result.clock_cuts) or None,
        )

    @classmethod
    def from_plan(
        cls,
        mission: Mission,
        plan: TimedPlan,
        *,
        header: Sequence[str] = (),
        plan_valid: bool | None = None,
        domain: str | None = None,
        checked_problem: str | None = None,
        check_report: str | None = None,
    ) -> Headline:
        """The headline of a plan read from a file.

        ``header`` are the file's leading comment lines (without ``;``):
        ``cpfleet solve`` writes the mode, solver, status and bound there
        (:meth:`~cpfleet.result.Result.header`); a plan from elsewhere has
        none, and the status and bound are then unknown.
        """
        mode = solver = status = scope = cut = None
        bound: float | None = None
        for line in header:
            m = _MODE_LINE.search(line)
            if m is not None:
                mode, solver = m["mode"], m["solver"]
                scope = scope or _MODE_SCOPES.get(mode)
            s = _STATUS_LINE.search(line)
            if s is not None:
                status, bound = s["status"], float(s["bound"])
                words = s["scope"]
                if "within the chosen goal allocation" in words:
                    scope = "allocation"
                elif "every goal allocation" in words:
                    scope = "mission"
            c = _CUT_LINE.search(line)
            if c is not None:
                cut = c["stages"]
        makespan = float(plan.makespan)
        gap = None
        if bound is not None and makespan > 0:
            gap = max(0.0, (makespan - bound) / makespan)
        return cls(
            mission=mission.name,
            goals=len(mission.goals),
            actions=len(plan),
            makespan=makespan,
            status=status,
            mode=mode,
            solver=solver,
            bound=bound,
            gap=gap,
            plan_valid=plan_valid,
            domain=domain,
            checked_problem=checked_problem,
            check_report=check_report,
            notes=tuple(header),
            scope=scope,
            cut=cut,
        )


@dataclass(frozen=True, slots=True)
class Leg:
    """One action of one vehicle (a refuel gives a leg to the AUV and one to the ASV).

    Attributes
    ----------
    vehicle
        The vehicle the leg belongs to.
    kind
        The domain action.
    origin
        Where a move starts (``None`` for an action in place, and for the
        ASV's share of a refuel).
    waypoint
        Where the action leaves the vehicle.
    start, end
        Plan times in seconds.
    signature
        The action as ``(name args...)``.
    energy_before, energy_after
        The AUV's energy at the start and after the end (``None`` for the ASV).
    partner
        The other vehicle of a refuel.
    """

    vehicle: str
    kind: ActionKind
    origin: str | None
    waypoint: str
    start: float
    end: float
    signature: str
    energy_before: float | None = None
    energy_after: float | None = None
    partner: str | None = None

    @property
    def moves(self) -> bool:
        """Whether the vehicle changes place during the leg."""
        return self.origin is not None and self.origin != self.waypoint


def _level(profile: DomainProfile | None, t: float) -> float | None:
    """The profile's energy holding at time ``t`` (the step ending at ``t`` included)."""
    if profile is None:
        return None
    i = int(np.searchsorted(profile.t, t + 1e-9, side="right")) - 1
    return float(profile.energy[max(i, 0)])


def plan_legs(mission: Mission, plan: TimedPlan) -> list[Leg]:
    """Every vehicle's legs along ``plan``, in start order.

    Raises
    ------
    CpfleetInputError
        When an action of the plan does not fit the mission (an unknown
        action, vehicle or waypoint), naming the plan line.
    """
    profiles = replay_plan(mission, plan)
    legs: list[Leg] = []
    for a in plan.actions:
        g = ground_action(a, mission)
        start, end = float(a.start), float(a.end)
        if g.auv is not None:
            p = profiles.get(g.auv)
            before = _level(p, start - 1e-6)
            after = _level(p, end)
            legs.append(
                Leg(
                    g.auv,
                    g.kind,
                    g.origin,
                    g.waypoint,
                    start,
                    end,
                    a.signature,
                    before,
                    after,
                    g.asv,
                )
            )
            if g.kind is ActionKind.REFUEL and g.asv is not None:
                legs.append(
                    Leg(g.asv, g.kind, None, g.waypoint, start, end, a.signature, partner=g.auv)
                )
        else:
            legs.append(Leg(g.vehicle, g.kind, g.origin, g.waypoint, start, end, a.signature))
    return legs


def vehicle_names(mission: Mission) -> list[str]:
    """The fleet in order: the AUVs, then the ASV."""
    names = [a.name for a in mission.auvs]
    if mission.asv is not None:
        names.append(mission.asv.name)
    return names


def _start_of(mission: Mission, vehicle: str) -> str:
    if mission.asv is not None and vehicle == mission.asv.name:
        return mission.asv.start
    return mission.auv(vehicle).start


def positions_at(
    mission: Mission,
    legs: Sequence[Leg],
    times: FloatArray,
    traces: Mapping[str, VehicleTrace] | None = None,
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Each vehicle's position at ``times`` (see the module docstring).

    With ``traces`` (an execution's recorded trajectories) a vehicle that has
    one is placed on it; the others follow their legs.
    """
    out: dict[str, tuple[FloatArray, FloatArray]] = {}
    for name in vehicle_names(mission):
        trace = traces.get(name) if traces is not None else None
        if trace is not None and trace.t.size:
            out[name] = trace.position_at(times)
            continue
        w0 = mission.waypoint(_start_of(mission, name))
        kt, kx, ky = [0.0], [w0.x], [w0.y]
        for leg in legs:
            if leg.vehicle != name or not leg.moves or leg.origin is None:
                continue
            a, b = mission.waypoint(leg.origin), mission.waypoint(leg.waypoint)
            kt += [leg.start, leg.end]
            kx += [a.x, b.x]
            ky += [a.y, b.y]
        out[name] = (np.interp(times, kt, kx), np.interp(times, kt, ky))
    return out


# ---------------------------------------------------------------------------
# executions
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ExecutedRow:
    """One action as it ran (or did not).

    Attributes
    ----------
    vehicle
        The vehicle it belongs to (the AUV for a refuel).
    name, signature
        The action.
    status
        ``done``, ``failed``, ``skipped``, ...
    start, end
        Actual times (``None`` when it never ran).
    planned_start, planned_end
        Plan times.
    plan
        0 for the first plan, ``k`` for the ``k``-th replan.
    """

    vehicle: str
    name: str
    signature: str
    status: str
    start: float | None
    end: float | None
    planned_start: float
    planned_end: float
    plan: int


def _fail(source: str, field: str, message: str) -> CpfleetInputError:
    return CpfleetInputError(f"field {field!r}: {message}", source=source, field=field)


def _number(data: Mapping[str, Any], key: str, source: str, *, optional: bool = False) -> Any:
    value = data.get(key)
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        what = "missing" if key not in data else f"expected a number, got {value!r}"[:120]
        raise _fail(source, key, what)
    return float(value)


def _list(data: Mapping[str, Any], key: str, source: str) -> list[Any]:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise _fail(source, key, f"expected a list, got {type(value).__name__}")
    return value


def _records(data: Mapping[str, Any], key: str, source: str) -> list[Mapping[str, Any]]:
    items = _list(data, key, source)
    for i, item in enumerate(items):
        if not isinstance(item, Mapping):
            raise _fail(source, f"{key}[{i}]", f"expected an object, got {type(item).__name__}")
    return items


def _row(item: Mapping[str, Any], i: int, source: str) -> ExecutedRow:
    field = f"actions[{i}]"
    signature = item.get("action")
    if not isinstance(signature, str) or not signature.startswith("("):
        raise _fail(source, field + ".action", f"expected '(name args...)', got {signature!r}")
    words = signature.strip("()").split()
    if len(words) < 2:
        raise _fail(source, field + ".action", f"no vehicle in {signature!r}")
    name = words[0]
    vehicle = words[2] if name == ActionKind.REFUEL.value and len(words) > 2 else words[1]
    planned_start = _number(item, "planned_start", f"{source}: {field}")
    planned_duration = _number(item, "planned_duration", f"{source}: {field}")
    start = _number(item, "start", f"{source}: {field}", optional=True)
    end = _number(item, "end", f"{source}: {field}", optional=True)
    plan = item.get("plan", 0)
    return ExecutedRow(
        vehicle,
        name,
        signature,
        str(item.get("status", "")),
        start,
        end,
        planned_start,
        planned_start + planned_duration,
        plan if isinstance(plan, int) else 0,
    )


@dataclass(frozen=True)
class Execution:
    """What an execution of the plan recorded (see the module docstring).

    Attributes
    ----------
    mission
        The mission's name.
    planned_makespan, executed_makespan
        Seconds.
    goals_total, goals_achieved
        Goal counts.
    lost_goals
        The goals not achieved, as ``kind target`` strings.
    min_energy_margin
        ``min_t (e(t) - reserve)`` over the AUVs, when recorded.
    reserve
        The energy reserve of the execution, when recorded.
    replans
        The replan log: ``time``, ``cause``, ``detail``, ``status`` ... per replan.
    events
        The events (time, kind, severity, vehicle, message).
    actions
        The actions as they ran (empty when the report did not record them).
    traces
        The recorded trajectories (only from an execution in memory).
    source
        Where the data came from.
    """

    mission: str
    planned_makespan: float
    executed_makespan: float
    goals_total: int
    goals_achieved: int
    lost_goals: tuple[str, ...]
    min_energy_margin: float | None
    reserve: float | None
    replans: tuple[Mapping[str, Any], ...]
    events: tuple[Mapping[str, Any], ...]
    actions: tuple[ExecutedRow, ...]
    traces: Mapping[str, VehicleTrace] | None = None
    source: str = "<execution>"

    @classmethod
    def from_dict(cls, data: object, source: str = "<simulation>") -> Execution:
        """Read the JSON report of ``cpfleet simulate --report-out``.

        The report may hold the actions as executed
        (:meth:`~cpfleet.simulator.report.ExecutionReport.to_dict` with
        ``actions=True``); ``cpfleet simulate`` leaves them out, and the
        report then has no executed rows in its Gantt chart.

        Raises
        ------
        CpfleetInputError
            When ``data`` is not such a report, naming ``source`` and the field.
        """
        if not isinstance(data, Mapping):
            raise CpfleetInputError(
                "expected a JSON object (the report of cpfleet simulate --report-out), "
                f"got {type(data).__name__}",
                source=source,
            )
        mission = data.get("mission")
        if not isinstance(mission, str):
            raise _fail(source, "mission", "missing: not a report of cpfleet simulate")
        lost = _list(data, "lost_goals", source)
        events = _records(data, "events", source)
        replans = _records(data, "replan_log", source)
        for key, items in (("replan_log", replans), ("events", events)):
            for i, item in enumerate(items):
                _number(item, "time", f"{source}: {key}[{i}]")
        actions = tuple(
            _row(item, i, source) for i, item in enumerate(_records(data, "actions", source))
        )
        total = data.get("goals_total", 0)
        achieved = data.get("goals_achieved", 0)
        return cls(
            mission=mission,
            planned_makespan=_number(data, "planned_makespan", source),
            executed_makespan=_number(data, "executed_makespan", source),
            goals_total=total if isinstance(total, int) else 0,
            goals_achieved=achieved if isinstance(achieved, int) else 0,
            lost_goals=tuple(str(g) for g in lost),
            min_energy_margin=_number(data, "min_energy_margin", source, optional=True),
            reserve=_number(data, "reserve", source, optional=True),
            replans=tuple(replans),
            events=tuple(events),
            actions=actions,
            source=source,
        )

    @classmethod
    def from_report(cls, report: ExecutionReport | SimulationResult) -> Execution:
        """The record of an execution in memory, with its trajectories."""
        if isinstance(report, SimulationResult):
            report = ExecutionReport(report, replan_enabled=False)
        data = report.to_dict(events=True, actions=True)
        base = cls.from_dict(data, f"execution of {report.simulation.mission.name}")
        return replace(base, traces=report.simulation.traces)

    def check_mission(self, mission: Mission) -> None:
        """Raise when the execution is of another mission than ``mission``."""
        if self.mission != mission.name:
            raise CpfleetInputError(
                f"the execution is of mission {self.mission!r}, not of {mission.name!r}",
                source=self.source,
                field="mission",
            )
