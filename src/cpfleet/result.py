"""The outcome of :func:`cpfleet.solve`: status, plan, bound and statistics.

As in PyJobShop, the objective values of a :class:`Result` are recomputed
from the exported timed plan itself, never copied from the solver: the
makespan is the latest end of an action of the plan and the total distance
is :meth:`~cpfleet.plan.timed_plan.TimedPlan.total_distance`.  A result without
a plan has ``makespan = inf`` and ``gap = inf``.

What the bound and "optimal" are relative to
--------------------------------------------
In ``ga`` mode every AUV may only do the goals of the chosen allocation, so
the lower bound, the gap and ``optimal`` hold *for that allocation*: another
allocation may have a shorter plan (the ``demo`` preset: 6263.5 s in ``ga``
mode, within 1 % of its allocation's bound, 5533.0 s in ``joint`` mode).  In ``joint`` mode they
hold over every allocation.  :attr:`Result.bound_scope` names it, the summary
says "optimal for its allocation", and the report has ``bound_scope``.

The JSON report
---------------
:meth:`Result.to_dict` is a document of schema ``cpfleet-report`` (version
:data:`REPORT_SCHEMA_VERSION`), published as a JSON Schema in the package
(:func:`cpfleet.schemas.report_schema`).  It names goals by their PDDL goal
literals and steps by their waypoints, carries the parameters that shaped the
result (:attr:`Result.parameters`) and the plan's actions, and
:meth:`Result.from_json` reads it back.  Decimal plans (the default, on the
millisecond grid) and their times read back exactly; energies, the trace and
the bound are read back from their JSON numbers.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.planning.diagnosis import Finding
from cpfleet.planning.instance import PlanningInstance, StepKind
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.vocabulary import to_fraction

if TYPE_CHECKING:  # the allocation module loads scikit-learn: only when a report is read
    from cpfleet.planning.allocation import Allocation

__all__ = [
    "CUT_ADVICE",
    "REPORT_SCHEMA",
    "REPORT_SCHEMA_VERSION",
    "ProgressEvent",
    "Result",
    "Status",
    "TracePoint",
    "Visit",
    "cut_text",
    "relative_gap",
    "visits_of",
]

#: Value of the report's top-level ``"schema"`` key.
REPORT_SCHEMA = "cpfleet-report"

#: The report version :meth:`Result.to_dict` writes and :meth:`Result.from_dict` reads.
REPORT_SCHEMA_VERSION = 1


def cut_text(stages: Sequence[str]) -> str:
    """``"the time limit cut STAGES short"``: how every output names the stages cut."""
    return f"the time limit cut {', '.join(stages)} short"


#: What a result the ceiling cut means for its plan (:attr:`Result.clock_cuts`;
#: the summary, the plan file's header and the HTML report say it).
CUT_ADVICE = (
    "another run may give another plan "
    "(a larger limit, or no ceiling, lets every stage do its work)"
)


class Status(StrEnum):
    """Solve status: a proven optimum, a plan, a proof of infeasibility, or none of these.

    ``INTERRUPTED``: the solve was stopped (Ctrl-C, SIGTERM or a
    :class:`~cpfleet.stopping.StopRequest`) before its time limit; the result
    holds the best plan found until then, if any.
    """

    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    UNKNOWN = "unknown"
    INTERRUPTED = "interrupted"


@dataclass(frozen=True, slots=True)
class TracePoint:
    """One point of the anytime trace: the best makespan and bound at ``seconds``."""

    seconds: float
    objective: float
    bound: float


@dataclass(frozen=True, slots=True)
class ProgressEvent:
    """What :func:`cpfleet.solve` reports to its ``progress`` callback.

    Attributes
    ----------
    phase
        The stage: ``"heuristic"``, ``"bound"``, ``"improve"``, ``"cp-sat"`` or ``"export"``.
    elapsed
        Seconds since the solve started.
    objective
        Best makespan so far (``inf`` before the first plan).
    bound
        Best lower bound so far.
    """

    phase: str
    elapsed: float
    objective: float
    bound: float

    @property
    def gap(self) -> float:
        return relative_gap(self.objective, self.bound)


@dataclass(frozen=True, slots=True)
class Visit:
    """A visit group by name: the goals one visit to an observation point achieves.

    Attributes
    ----------
    group
        Index of the group (:attr:`~cpfleet.planning.instance.VisitGroup.index`).
    observation_point, waypoint
        Where the visit happens.
    goals
        The goals it achieves, as the problem's PDDL goal literals
        (``(rexrov_ob_explored wp10 ob_1)``).
    """

    group: int
    observation_point: str
    waypoint: str
    goals: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        return {
            "group": self.group,
            "observation_point": self.observation_point,
            "waypoint": self.waypoint,
            "goals": list(self.goals),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Visit:
        return cls(
            int(data["group"]),
            str(data["observation_point"]),
            str(data["waypoint"]),
            tuple(str(g) for g in data["goals"]),
        )


def visits_of(instance: PlanningInstance) -> tuple[Visit, ...]:
    """The visit groups of a compiled mission, named by their PDDL goal literals."""
    from cpfleet.mission import GoalKind

    mission = instance.mission
    out = []
    for g in instance.groups:
        literals = []
        for goal in g.goals:
            if goal.kind is GoalKind.DATA:
                literals.append(f"({goal.kind.predicate} {goal.target})")
            else:
                literals.append(
                    f"({goal.kind.predicate} {mission.goal_waypoint(goal)} {goal.target})"
                )
        out.append(Visit(g.index, g.observation_point, g.waypoint, tuple(literals)))
    return tuple(out)


def relative_gap(objective: float, bound: float) -> float:
    """``(objective - bound) / objective`` (0 for a zero objective, ``inf`` without one)."""
    if not math.isfinite(objective):
        return math.inf
    if objective <= 0:
        return 0.0
    return max(0.0, (objective - bound) / objective)


@dataclass(frozen=True, repr=False)
class Result:
    """What :func:`cpfleet.solve` found.

    Attributes
    ----------
    status
        See :class:`Status`.
    mission
        Name of the mission.
    mode
        ``"ga"`` (allocation first) or ``"joint"``.
    solver
        Who produced the plan: ``"cp-sat"``, ``"alns"`` (the improvement stage),
        ``"heuristic"`` or ``"none"``.
    plan
        The timed plan (``None`` without one).
    schedule
        The route-level solution the plan was exported from.
    allocation
        The goal allocation (``ga`` mode, and the heuristic's start in ``joint``).
    lower_bound
        A valid lower bound on the makespan (seconds).
    solve_seconds, first_solution_seconds
        Wall-clock time of the whole solve and until the first plan.
    trace
        The anytime trace (seconds, best makespan, best bound).
    energy_used
        Energy drained per AUV along its route (refuels not counted).
    goals
        Number of goals of the mission.
    plan_valid
        cpfleet's checker's verdict on the plan (``None`` when not checked).
    check_report
        The checker's report when the plan was found invalid.
    reason
        Why the mission is infeasible, or why no plan was found: one line per
        distinct cause, capped at
        :data:`~cpfleet.planning.diagnosis.REASON_LIMIT` characters.
    findings
        Every finding of :func:`~cpfleet.planning.diagnosis.diagnose` when it
        proved the mission infeasible (``reason`` groups and caps them).
    clock_cuts
        The stages the time limit's ceiling cut short or kept from running
        (``"heuristic"``, ``"bound"``, ``"improve"``, ``"cp-sat"``, in pipeline
        order): their work then depended on the machine's speed and load, so
        another run with the same seed and workers may give another plan (a
        larger limit, or ``ceiling=False``, lets every stage do its work).
        Empty: every stage did the work the time limit sized.
    domain_name
        The PDDL domain the plan was checked against.
    checked_problem
        The problem the plan was checked against: the user's problem file
        (with a note when the objects cpfleet ignored, and the facts about
        them, were left out of the checked copy), or the problem written from
        the mission; ``None`` when not checked.
    parameters
        The parameters the result was computed with: ``mode`` (as asked; see
        :attr:`mode` for the mode that produced it), ``time_limit``, ``seed``,
        ``workers``, ``deterministic``, ``domain_file`` and ``problem_file``
        (``None``: cpfleet's domain, the problem written from the mission),
        ``check``.
    visits
        The mission's visit groups by name (for the report's allocation and routes).
    exact_plan
        :attr:`plan` with every duration the exact value of its domain
        expression (:func:`cpfleet.plan.exact.exact_durations`; ``None`` when
        the plan was not checked).
    planned_mission
        The :class:`~cpfleet.mission.Mission` that was planned (after a
        current's water distances, when planned for one), so that plots and
        reports need not be given it again; not part of the JSON report.
    """

    status: Status
    mission: str
    mode: str
    solver: str = "none"
    plan: TimedPlan | None = None
    schedule: Schedule | None = None
    allocation: Allocation | None = None
    lower_bound: Fraction = Fraction(0)
    solve_seconds: float = 0.0
    first_solution_seconds: float | None = None
    trace: tuple[TracePoint, ...] = ()
    energy_used: Mapping[str, Fraction] = field(default_factory=dict)
    total_distance_exact: Fraction | None = None
    goals: int = 0
    plan_valid: bool | None = None
    check_report: str | None = None
    reason: str | None = None
    findings: tuple[Finding, ...] = ()
    clock_cuts: tuple[str, ...] = ()
    domain_name: str | None = None
    checked_problem: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict)
    visits: tuple[Visit, ...] = ()
    exact_plan: TimedPlan | None = None
    planned_mission: Mission | None = field(default=None, repr=False, compare=False)

    # -- objective values, from the plan --------------------------------------

    @property
    def makespan(self) -> float:
        """Makespan of the plan in seconds (``inf`` without a plan)."""
        return float(self.plan.makespan) if self.plan is not None else math.inf

    @property
    def makespan_exact(self) -> Fraction | None:
        return self.plan.makespan if self.plan is not None else None

    @property
    def gap(self) -> float:
        """Relative gap ``(makespan - bound) / makespan``."""
        return relative_gap(self.makespan, float(self.lower_bound))

    @property
    def total_distance(self) -> float:
        """Distance travelled in the plan (navigations, refuel legs, ASV legs, explorations)."""
        if self.total_distance_exact is None:
            return math.inf if self.plan is None else 0.0
        return float(self.total_distance_exact)

    @property
    def actions(self) -> int:
        return len(self.plan) if self.plan is not None else 0

    @property
    def has_plan(self) -> bool:
        return self.plan is not None

    @property
    def bound_scope(self) -> str:
        """What the bound and optimality hold for: ``"allocation"`` (``ga``) or ``"mission"``."""
        return "mission" if self.mode == "joint" else "allocation"

    def _status_text(self) -> str:
        if self.status is Status.OPTIMAL and self.bound_scope == "allocation":
            return "optimal for its allocation"
        return self.status.value

    def _bound_text(self) -> str:
        if self.bound_scope == "allocation":
            return "over plans within the chosen goal allocation"
        return "over every goal allocation"

    def timeline(self) -> dict[str, list[TimedAction]]:
        """Actions per vehicle (AUVs and the ASV), in start order."""
        return self.plan.timeline() if self.plan is not None else {}

    # -- output -----------------------------------------------------------------

    def header(self) -> list[str]:
        """Comment lines describing the result (for plan files)."""
        lines = [
            f"cpfleet plan for mission {self.mission} ({self.mode} mode, {self.solver})",
            f"status {self._status_text()}, makespan {self.makespan:.3f} s, "
            f"lower bound {float(self.lower_bound):.3f} s {self._bound_text()}, "
            f"gap {self.gap:.2%}",
        ]
        if self.domain_name is not None and self.plan_valid is not None:
            verdict = "valid" if self.plan_valid else "INVALID"
            lines.append(f"checked against domain {self.domain_name}: {verdict}")
            if self.checked_problem is not None:
                lines.append(f"and problem {self.checked_problem}")
        if self.clock_cuts:
            lines.append(self._cut_text())
        return lines

    def write_plan(self, path: str | Path, *, exact: bool = False) -> None:
        """Write the timed plan (a commented header) to ``path``, atomically.

        By default with 3 decimals, the plan VAL validates; with ``exact`` the
        exact plan (:attr:`exact_plan`: durations as rationals where they
        have no decimal text, see :mod:`cpfleet.plan.exact`).

        Raises
        ------
        ValueError
            When the result has no plan, or no exact plan when ``exact``.
        """
        from cpfleet.files import write_text_atomic

        write_text_atomic(path, self.plan_text(exact=exact))

    def plan_text(self, *, exact: bool = False) -> str:
        """The timed plan text with the header (3 decimals, or exact: see :meth:`write_plan`)."""
        if self.plan is None:
            raise ValueError(f"no plan: the mission is {self.status.value}")
        if not exact:
            return self.plan.to_text(3, header=self.header())
        if self.exact_plan is None:
            raise ValueError("no exact plan: the plan was not checked (check=False)")
        from cpfleet.plan.exact import plan_to_exact_text

        header = [*self.header(), "exact durations: rationals p/q where no decimal text is exact"]
        return plan_to_exact_text(self.exact_plan, header)

    # -- the JSON report ----------------------------------------------------------

    def _visit_index(self) -> dict[int, Visit]:
        return {v.group: v for v in self.visits}

    def _group_record(self, group: int) -> dict[str, Any]:
        visit = self._visit_index().get(group)
        if visit is None:
            return {"group": group}
        return visit.to_dict()

    def _step_record(self, step: Step) -> dict[str, Any]:
        record: dict[str, Any] = {"kind": step.kind.value, "waypoint": step.waypoint}
        if step.kind is StepKind.GOAL:
            assert step.group is not None
            record.update(self._group_record(step.group))
            record["waypoint"] = step.waypoint
        elif step.kind is StepKind.TRANSMIT:
            record["send_image"] = step.send_image
            record["send_sample"] = step.send_sample
        elif step.kind is StepKind.FILL:
            record["fill_image"] = step.fill_image
            record["fill_sample"] = step.fill_sample
        record["start"] = float(step.start) if step.start is not None else None
        return record

    def to_dict(self) -> dict[str, Any]:
        """The JSON report (see the module docstring; infinite values become ``None``)."""
        from cpfleet import __version__

        def num(x: float) -> float | None:
            return x if math.isfinite(x) else None

        routes: dict[str, list[dict[str, Any]]] = {}
        if self.schedule is not None:
            routes = {a: [self._step_record(s) for s in r] for a, r in self.schedule.routes.items()}
        return {
            "schema": REPORT_SCHEMA,
            "schema_version": REPORT_SCHEMA_VERSION,
            "cpfleet_version": __version__,
            "mission": self.mission,
            "mode": self.mode,
            "parameters": _jsonable(self.parameters),
            "solver": self.solver,
            "status": self.status.value,
            "bound_scope": self.bound_scope,
            "bound_relative_to": self._bound_text(),
            "makespan": num(self.makespan),
            "lower_bound": float(self.lower_bound),
            "gap": num(self.gap),
            "total_distance": num(self.total_distance),
            "solve_seconds": self.solve_seconds,
            "first_solution_seconds": self.first_solution_seconds,
            "goals": self.goals,
            "actions": self.actions,
            "plan_valid": self.plan_valid,
            "check_report": self.check_report,
            "domain": self.domain_name,
            "checked_problem": self.checked_problem,
            "reason": self.reason,
            "clock_cuts": list(self.clock_cuts),
            "findings": [f.to_dict() for f in self.findings],
            "energy_used": {a: float(e) for a, e in self.energy_used.items()},
            "allocation": (
                {a: [self._group_record(g) for g in gs] for a, gs in self.allocation.groups.items()}
                if self.allocation is not None
                else None
            ),
            "unassigned": (
                [self._group_record(g) for g in self.allocation.unassigned]
                if self.allocation is not None
                else []
            ),
            "routes": routes,
            "plan": (
                [
                    {
                        "start": float(a.start),
                        "action": a.name,
                        "args": list(a.args),
                        "duration": float(a.duration),
                    }
                    for a in self.plan
                ]
                if self.plan is not None
                else None
            ),
            "trace": [
                {"seconds": p.seconds, "objective": num(p.objective), "bound": p.bound}
                for p in self.trace
            ],
        }

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Result:
        """The result a report of :meth:`to_dict` describes.

        The plan, schedule, allocation, findings and parameters are rebuilt;
        the domain's exact plan and the check report's details are not part
        of the report (:attr:`exact_plan` is ``None``).

        Raises
        ------
        ValueError
            When ``data`` is not a ``cpfleet-report`` of a version this
            cpfleet reads, or a field has the wrong shape (naming it).
        """
        if data.get("schema") != REPORT_SCHEMA:
            raise ValueError(
                f"not a cpfleet report: schema must be {REPORT_SCHEMA!r}, "
                f"got {data.get('schema')!r}"
            )
        version = data.get("schema_version")
        if version != REPORT_SCHEMA_VERSION:
            raise ValueError(
                f"report schema_version {version!r} is not supported "
                f"(this cpfleet reads version {REPORT_SCHEMA_VERSION})"
            )
        key = ""
        try:
            key = "visits"
            visits: dict[int, Visit] = {}
            for records in (data.get("allocation") or {}).values():
                for rec in records:
                    if "observation_point" in rec:
                        visits[int(rec["group"])] = Visit.from_dict(rec)
            for rec in data.get("unassigned") or []:
                if "observation_point" in rec:
                    visits[int(rec["group"])] = Visit.from_dict(rec)
            key = "plan"
            plan = None
            if data.get("plan") is not None:
                plan = TimedPlan(
                    tuple(
                        TimedAction(
                            to_fraction(a["start"]),
                            a["action"],
                            tuple(a["args"]),
                            to_fraction(a["duration"]),
                        )
                        for a in data["plan"]
                    )
                )
            key = "routes"
            schedule = None
            if data.get("routes"):
                schedule = Schedule(
                    {
                        auv: tuple(_step(rec) for rec in steps)
                        for auv, steps in data["routes"].items()
                    }
                )
            key = "allocation"
            from cpfleet.planning.allocation import Allocation

            allocation = None
            if data.get("allocation") is not None:
                allocation = Allocation(
                    groups={
                        a: tuple(int(r["group"]) for r in recs)
                        for a, recs in data["allocation"].items()
                    },
                    unassigned=tuple(int(r["group"]) for r in data.get("unassigned") or []),
                )
            key = "findings"
            findings = tuple(
                Finding(
                    f["kind"], f["message"], bool(f["definite"]), tuple(int(g) for g in f["groups"])
                )
                for f in data.get("findings") or []
            )
            key = "trace"
            trace = tuple(
                TracePoint(
                    float(p["seconds"]),
                    math.inf if p["objective"] is None else float(p["objective"]),
                    float(p["bound"]),
                )
                for p in data.get("trace") or []
            )
            key = "energy_used"
            energy = {a: to_fraction(float(e)) for a, e in (data.get("energy_used") or {}).items()}
            key = "total_distance"
            distance = data.get("total_distance")
            key = "status"
            status = Status(data["status"])
            key = "lower_bound"
            bound = to_fraction(float(data["lower_bound"]))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ValueError(f"report field {key!r} is malformed ({exc})") from None
        return cls(
            status=status,
            mission=str(data["mission"]),
            mode=str(data["mode"]),
            solver=str(data.get("solver", "none")),
            plan=plan,
            schedule=schedule,
            allocation=allocation,
            lower_bound=bound,
            solve_seconds=float(data.get("solve_seconds", 0.0)),
            first_solution_seconds=data.get("first_solution_seconds"),
            trace=trace,
            energy_used=energy,
            total_distance_exact=(
                to_fraction(float(distance)) if plan is not None and distance is not None else None
            ),
            goals=int(data.get("goals", 0)),
            plan_valid=data.get("plan_valid"),
            check_report=data.get("check_report"),
            reason=data.get("reason"),
            findings=findings,
            clock_cuts=tuple(str(c) for c in data.get("clock_cuts") or ()),
            domain_name=data.get("domain"),
            checked_problem=data.get("checked_problem"),
            parameters=dict(data.get("parameters") or {}),
            visits=tuple(visits[g] for g in sorted(visits)),
        )

    @classmethod
    def from_json(cls, text: str) -> Result:
        """The result a JSON report (:meth:`to_json`) describes (see :meth:`from_dict`)."""
        return cls.from_dict(json.loads(text))

    # -- display ------------------------------------------------------------------

    def __repr__(self) -> str:
        fields = [
            f"status={self.status.value!r}",
            f"mission={self.mission!r}",
            f"mode={self.mode!r}",
        ]
        if self.plan is not None:
            fields += [
                f"makespan={self.makespan:.3f}",
                f"lower_bound={float(self.lower_bound):.3f}",
                f"gap={self.gap:.2%}",
                f"actions={self.actions}",
                f"plan_valid={self.plan_valid}",
            ]
        elif self.reason:
            short = self.reason.splitlines()[0]
            fields.append(f"reason={short[:60] + ('...' if len(short) > 60 else '')!r}")
        return f"Result({', '.join(fields)})"

    def _repr_html_(self) -> str:
        """The summary as an HTML table (notebooks display it)."""
        from html import escape

        rows = [("mission", f"{self.mission} ({self.goals} goals, {self.mode} mode)")]
        rows.append(("status", self._status_text() + (f" ({self.solver})" if self.plan else "")))
        if self.plan is not None:
            rows += [
                ("makespan", f"{self.makespan:.3f} s"),
                (
                    "lower bound",
                    f"{float(self.lower_bound):.3f} s (gap {self.gap:.2%}), {self._bound_text()}",
                ),
                ("distance", f"{self.total_distance:.1f} m, {self.actions} actions"),
            ]
        rows.append(("time", f"{self.solve_seconds:.2f} s"))
        if self.plan_valid is not None:
            verdict = "valid" if self.plan_valid else "INVALID"
            rows.append(("plan", f"{verdict} under {self.domain_name} (cpfleet checker)"))
        if self.clock_cuts:
            rows.append(("cut", self._cut_text()))
        if self.reason:
            rows.append(("reason", self.reason))
        body = "".join(
            f"<tr><th style='text-align:left'>{escape(k)}</th>"
            f"<td style='text-align:left'>{escape(v).replace(chr(10), '<br>')}</td></tr>"
            for k, v in rows
        )
        return f"<table class='cpfleet-result'>{body}</table>"

    def summary(self) -> str:
        """A few human-readable lines."""
        lines = [
            f"mission   {self.mission} ({self.goals} goals, {self.mode} mode)",
            f"status    {self._status_text()}" + (f" ({self.solver})" if self.plan else ""),
        ]
        if self.plan is not None:
            lines += [
                f"makespan  {self.makespan:.3f} s",
                f"bound     {float(self.lower_bound):.3f} s (gap {self.gap:.2%}), "
                f"{self._bound_text()}",
                f"distance  {self.total_distance:.1f} m, {self.actions} actions",
            ]
        first = (
            f", first plan after {self.first_solution_seconds:.2f} s"
            if self.first_solution_seconds is not None
            else ""
        )
        lines.append(f"time      {self.solve_seconds:.2f} s{first}")
        if self.plan_valid is not None:
            verdict = "valid" if self.plan_valid else "INVALID"
            lines.append(f"plan      {verdict} under {self.domain_name} (cpfleet checker)")
            if self.checked_problem is not None:
                lines.append(f"checked   against {self.checked_problem}")
        if self.clock_cuts:
            lines.append("cut       " + self._cut_text())
        if self.reason:
            lines.append("reason    " + self.reason.replace("\n", "\n" + " " * 10))
        return "\n".join(lines)

    @property
    def cut_note(self) -> str | None:
        """What the time limit cut and what that means (``None``: it cut nothing)."""
        return self._cut_text() if self.clock_cuts else None

    def _cut_text(self) -> str:
        return f"{cut_text(self.clock_cuts)}: {CUT_ADVICE}"


def _jsonable(value: Any) -> Any:
    """``value`` with paths as strings and fractions as floats (for the report)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, Fraction):
        return float(value)
    return value


def _step(record: Mapping[str, Any]) -> Step:
    """The :class:`Step` a report's route record describes."""
    kind = StepKind(record["kind"])
    start = to_fraction(float(record["start"])) if record.get("start") is not None else None
    if kind is StepKind.GOAL:
        return Step.goal(int(record["group"]), str(record["waypoint"]), start)
    if kind is StepKind.TRANSMIT:
        return Step.transmit(
            str(record["waypoint"]),
            image=bool(record["send_image"]),
            sample=bool(record["send_sample"]),
            start=start,
        )
    if kind is StepKind.NAVIGATE:
        return Step.navigate(str(record["waypoint"]), start)
    if kind is StepKind.FILL:
        return Step.fill(
            str(record["waypoint"]),
            image=int(record.get("fill_image", 0)),
            sample=int(record.get("fill_sample", 0)),
            start=start,
        )
    return Step.refuel(str(record["waypoint"]), start)
