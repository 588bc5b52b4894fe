"""The outcome of :func:`cpfleet.solve`: status, plan, bound and statistics.

As in PyJobShop, the objective values of a :class:`Result` are recomputed
from the exported timed plan itself, never copied from the solver: the
makespan is the latest end of an action of the plan and the total distance
is :meth:`~cpfleet.plan.timed_plan.TimedPlan.total_distance`.  A result without
a plan has ``makespan = inf`` and ``gap = inf``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from fractions import Fraction
from pathlib import Path
from typing import Any

from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.planning.allocation import Allocation
from cpfleet.planning.diagnosis import Finding
from cpfleet.planning.schedule import Schedule

__all__ = ["ProgressEvent", "Result", "Status", "TracePoint", "relative_gap"]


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
        The stage: ``"heuristic"``, ``"improve"``, ``"cp-sat"`` or ``"export"``.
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


def relative_gap(objective: float, bound: float) -> float:
    """``(objective - bound) / objective`` (0 for a zero objective, ``inf`` without one)."""
    if not math.isfinite(objective):
        return math.inf
    if objective <= 0:
        return 0.0
    return max(0.0, (objective - bound) / objective)


@dataclass(frozen=True)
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
    domain_name
        The PDDL domain the plan was checked against.
    checked_problem
        The problem the plan was checked against: the user's problem file
        (with a note when the objects cpfleet ignored, and the facts about
        them, were left out of the checked copy), or the problem written from
        the mission; ``None`` when not checked.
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
    domain_name: str | None = None
    checked_problem: str | None = None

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

    def timeline(self) -> dict[str, list[TimedAction]]:
        """Actions per vehicle (AUVs and the ASV), in start order."""
        return self.plan.timeline() if self.plan is not None else {}

    # -- output -----------------------------------------------------------------

    def header(self) -> list[str]:
        """Comment lines describing the result (for plan files)."""
        lines = [
            f"cpfleet plan for mission {self.mission} ({self.mode} mode, {self.solver})",
            f"status {self.status.value}, makespan {self.makespan:.3f} s, "
            f"lower bound {float(self.lower_bound):.3f} s, gap {self.gap:.2%}",
        ]
        if self.domain_name is not None and self.plan_valid is not None:
            verdict = "valid" if self.plan_valid else "INVALID"
            lines.append(f"checked against domain {self.domain_name}: {verdict}")
            if self.checked_problem is not None:
                lines.append(f"and problem {self.checked_problem}")
        return lines

    def write_plan(self, path: str | Path) -> None:
        """Write the timed plan (3 decimals, a commented header) to ``path``.

        Raises
        ------
        ValueError
            When the result has no plan.
        """
        if self.plan is None:
            raise ValueError(f"no plan to write: the mission is {self.status.value}")
        self.plan.write(path, decimals=3, header=self.header())

    def plan_text(self) -> str:
        """The timed plan text (3 decimals, with the header)."""
        if self.plan is None:
            raise ValueError(f"no plan: the mission is {self.status.value}")
        return self.plan.to_text(3, header=self.header())

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready report (infinite values become ``None``)."""

        def num(x: float) -> float | None:
            return x if math.isfinite(x) else None

        routes: dict[str, list[str]] = {}
        if self.schedule is not None:
            routes = {a: [str(s) for s in r] for a, r in self.schedule.routes.items()}
        return {
            "mission": self.mission,
            "mode": self.mode,
            "solver": self.solver,
            "status": self.status.value,
            "makespan": num(self.makespan),
            "lower_bound": float(self.lower_bound),
            "gap": num(self.gap),
            "total_distance": num(self.total_distance),
            "solve_seconds": self.solve_seconds,
            "first_solution_seconds": self.first_solution_seconds,
            "goals": self.goals,
            "actions": self.actions,
            "plan_valid": self.plan_valid,
            "domain": self.domain_name,
            "checked_problem": self.checked_problem,
            "reason": self.reason,
            "findings": [f.to_dict() for f in self.findings],
            "energy_used": {a: float(e) for a, e in self.energy_used.items()},
            "allocation": (
                {a: list(g) for a, g in self.allocation.groups.items()}
                if self.allocation is not None
                else None
            ),
            "routes": routes,
            "trace": [
                {"seconds": p.seconds, "objective": num(p.objective), "bound": p.bound}
                for p in self.trace
            ],
        }

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)

    def summary(self) -> str:
        """A few human-readable lines."""
        lines = [
            f"mission   {self.mission} ({self.goals} goals, {self.mode} mode)",
            f"status    {self.status.value}" + (f" ({self.solver})" if self.plan else ""),
        ]
        if self.plan is not None:
            lines += [
                f"makespan  {self.makespan:.3f} s",
                f"bound     {float(self.lower_bound):.3f} s (gap {self.gap:.2%})",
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
        if self.reason:
            lines.append("reason    " + self.reason.replace("\n", "\n" + " " * 10))
        return "\n".join(lines)
