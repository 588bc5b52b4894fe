"""One measured planner run: solve, check the plan twice, keep the figures.

Every plan a benchmark counts is checked by cpfleet's own checker
(:func:`cpfleet.checker.check_plan`) and by VAL (:func:`cpfleet.val.run_val`,
tolerance 0.001) against the very domain and problem files the run was about;
a plan that either of them rejects counts as *unsolved*.  When VAL is not
installed its verdict is ``None`` and only the checker's counts.

:func:`run_cpfleet` solves a mission with :func:`cpfleet.pipeline.solve` and
returns a :class:`RunRecord`, the row every paper table is made of.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Literal

from cpfleet.bench.tables import Row, as_bool, as_float, as_int
from cpfleet.exceptions import CpfleetError
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.result import Result

__all__ = [
    "RUN_COLUMNS",
    "CpfleetRun",
    "RunRecord",
    "Verdict",
    "error_record",
    "first_makespan",
    "problem_text",
    "record_of",
    "run_cpfleet",
    "verify_plan",
]

Flavour = Literal["cpfleet", "icaps2019"]


@dataclass(frozen=True, slots=True)
class Verdict:
    """What cpfleet's checker and VAL said about one plan.

    Attributes
    ----------
    checker_valid
        cpfleet's checker's verdict (``None`` when the checker could not read
        the inputs, see ``checker_reason``).
    checker_reason
        The checker's first failure, or why it could not check.
    val_valid
        VAL's verdict (``None`` when VAL is not installed or did not finish).
    val_reason
        VAL's explanation of a failure.
    seconds
        Time both checks took.
    """

    checker_valid: bool | None
    checker_reason: str
    val_valid: bool | None
    val_reason: str
    seconds: float = 0.0

    @property
    def accepted(self) -> bool:
        """The checker accepts the plan and VAL does not reject it."""
        return self.checker_valid is True and self.val_valid is not False

    @property
    def reason(self) -> str:
        """Why the plan is rejected (empty when accepted)."""
        parts = []
        if self.checker_valid is not True:
            parts.append(f"checker: {self.checker_reason or 'not checked'}")
        if self.val_valid is False:
            parts.append(f"VAL: {self.val_reason or 'rejected'}")
        return "; ".join(parts)


def _one_line(text: str, limit: int = 300) -> str:
    flat = " ".join(text.split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


def verify_plan(
    domain: str | Path,
    problem: str | Path,
    plan: TimedPlan | str | Path,
    *,
    use_val: bool = True,
) -> Verdict:
    """Check ``plan`` with cpfleet's checker and with VAL.

    Parameters
    ----------
    domain, problem
        Paths of the PDDL domain and problem files.
    plan
        The plan, a plan file, or timed-plan text.
    use_val
        Also run VAL (when installed).

    Returns
    -------
    Verdict
        Both verdicts; an unreadable plan is rejected by the checker with the
        parse error as reason.
    """
    from cpfleet.checker import check_plan
    from cpfleet.val import find_validate, run_val

    t0 = time.perf_counter()
    checker_valid: bool | None
    try:
        result = check_plan(domain, problem, plan)
    except CpfleetError as exc:
        checker_valid, checker_reason = False, _one_line(f"cannot check: {exc}")
    else:
        checker_valid = bool(result.valid)
        first = result.first_failure
        checker_reason = "" if first is None else _one_line(f"[{first.kind.value}] {first}")
    val_valid: bool | None = None
    val_reason = ""
    if use_val and find_validate() is not None:
        with tempfile.TemporaryDirectory(prefix="cpfleet-bench-") as tmp:
            if isinstance(plan, TimedPlan):
                plan_file = Path(tmp, "plan.txt")
                plan.write(plan_file)
            elif isinstance(plan, str) and ("(" in plan or "\n" in plan):
                plan_file = Path(tmp, "plan.txt")
                plan_file.write_text(plan, encoding="utf-8")
            else:
                plan_file = Path(plan)
            try:
                val = run_val(domain, problem, plan_file)
            except (OSError, TimeoutError) as exc:
                val_reason = _one_line(f"VAL did not finish: {exc}")
            else:
                val_valid = val.valid
                val_reason = "" if val.valid else _one_line(val.reason)
    elif use_val:
        val_reason = "VAL not installed"
    return Verdict(checker_valid, checker_reason, val_valid, val_reason, time.perf_counter() - t0)


def problem_text(
    mission: Mission,
    flavour: Flavour = "cpfleet",
    can_act: dict[str, frozenset[str]] | None = None,
) -> str:
    """The PDDL problem of ``mission`` in ``flavour``, with ``can_act`` permissions if given."""
    from cpfleet.pddl.problem_writer import problem_to_pddl

    return problem_to_pddl(mission, flavour=flavour, can_act=can_act)


def first_makespan(result: Result) -> float | None:
    """Makespan of the first plan of a solve (its anytime trace), ``None`` without a plan."""
    for point in result.trace:
        if math.isfinite(point.objective):
            return float(point.objective)
    return result.makespan if result.plan is not None else None


#: Columns of a :class:`RunRecord` row, in order.
RUN_COLUMNS: tuple[str, ...] = (
    "experiment",
    "problem",
    "robots",
    "variant",
    "refuelling",
    "mode",
    "time_limit",
    "seed",
    "ceiling",
    "status",
    "solved",
    "first_plan_s",
    "solve_s",
    "makespan_s",
    "first_makespan_s",
    "lower_bound_s",
    "gap",
    "distance_m",
    "actions",
    "reach_violations",
    "checker_valid",
    "val_valid",
    "reason",
)


@dataclass(frozen=True, slots=True)
class RunRecord:
    """The figures of one cpfleet run of a paper experiment.

    Attributes
    ----------
    experiment
        Which table or figure the run belongs to (``table2``, ...).
    problem
        Preset or mission name.
    robots
        Number of AUVs.
    variant
        Table 3 variant (``baseline``: the mission as it is).
    refuelling
        ``dynamic`` or ``static``.
    mode
        cpfleet's solve mode, ``ga`` or ``joint``.
    time_limit, seed
        The budget (s) and seed of the solve.
    ceiling
        Whether the time limit was a ceiling on the wall clock (``False``:
        it only sized the stages' work; :func:`cpfleet.pipeline.solve`'s
        ``ceiling``).  Rows of files written before the column read ``True``:
        every solve had the ceiling then.
    status
        cpfleet's status (``optimal``, ``feasible``, ``infeasible``, ``unknown``).
    solved
        A plan was found and neither the checker nor VAL rejects it.
    first_plan_s, solve_s
        Seconds to the first plan and of the whole solve.
    makespan_s, first_makespan_s
        Makespan of the best and of the first plan (``None`` without a plan).
    lower_bound_s, gap
        cpfleet's lower bound and the relative gap of the best plan.
    distance_m
        Distance travelled in the plan.
    actions
        Number of plan actions.
    reach_violations
        Energy-reach problems of the mission's layout
        (:func:`cpfleet.scenarios.reach_violations`): a mission with some
        cannot be flown whatever the plan.
    checker_valid, val_valid
        The two verdicts on the best plan.
    reason
        Why the run is unsolved (cpfleet's reason or the verdicts').
    """

    experiment: str
    problem: str
    robots: int
    variant: str
    refuelling: str
    mode: str
    time_limit: float
    seed: int
    ceiling: bool
    status: str
    solved: bool
    first_plan_s: float | None
    solve_s: float
    makespan_s: float | None
    first_makespan_s: float | None
    lower_bound_s: float
    gap: float | None
    distance_m: float | None
    actions: int
    reach_violations: int
    checker_valid: bool | None
    val_valid: bool | None
    reason: str

    def to_row(self) -> Row:
        """The record as a table row."""
        row: Row = {}
        for key, value in asdict(self).items():
            row[key] = value
        return row

    @classmethod
    def from_row(cls, row: dict[str, str]) -> RunRecord:
        """A record from a CSV row written by :meth:`to_row`."""
        return cls(
            experiment=row["experiment"],
            problem=row["problem"],
            robots=int(row["robots"]),
            variant=row["variant"],
            refuelling=row["refuelling"],
            mode=row["mode"],
            time_limit=float(row["time_limit"]),
            seed=int(row["seed"]),
            ceiling=_ceiling(row.get("ceiling")),
            status=row["status"],
            solved=bool(as_bool(row["solved"])),
            first_plan_s=as_float(row["first_plan_s"]),
            solve_s=float(row["solve_s"]),
            makespan_s=as_float(row["makespan_s"]),
            first_makespan_s=as_float(row["first_makespan_s"]),
            lower_bound_s=float(row["lower_bound_s"]),
            gap=as_float(row["gap"]),
            distance_m=as_float(row["distance_m"]),
            actions=as_int(row["actions"]) or 0,
            reach_violations=as_int(row.get("reach_violations")) or 0,
            checker_valid=as_bool(row["checker_valid"]),
            val_valid=as_bool(row["val_valid"]),
            reason=row.get("reason", ""),
        )

    def relabel(self, experiment: str) -> RunRecord:
        """The same run filed under another experiment."""
        return replace(self, experiment=experiment)


assert tuple(f.name for f in fields(RunRecord)) == RUN_COLUMNS


def _ceiling(cell: str | None) -> bool:
    """A row's ``ceiling``: ``True`` when the column is absent or empty."""
    try:
        value = as_bool(cell)
    except ValueError as exc:
        raise ValueError(f"ceiling: {exc}") from None
    return True if value is None else value


@dataclass(frozen=True)
class CpfleetRun:
    """A solve with the plan's two verdicts and the problem file it was checked on."""

    result: Result
    verdict: Verdict | None
    problem_path: Path | None
    mission: Mission

    @property
    def solved(self) -> bool:
        """A plan was found and accepted by both checks."""
        return self.result.plan is not None and self.verdict is not None and self.verdict.accepted


def run_cpfleet(
    mission: Mission,
    *,
    mode: Literal["ga", "joint"] = "ga",
    time_limit: float = 10.0,
    seed: int = 0,
    workers: int = 1,
    deterministic: bool = True,
    ceiling: bool = True,
    domain: str | Path | None = None,
    problem: str | Path | None = None,
    use_val: bool = True,
    check: bool = True,
) -> CpfleetRun:
    """Solve ``mission`` with cpfleet and check the plan with the checker and VAL.

    Parameters
    ----------
    mission
        The mission.
    mode, time_limit, seed, workers, deterministic, ceiling
        Passed to :func:`cpfleet.pipeline.solve`.
    domain
        The PDDL domain the plan must be valid under (default: cpfleet's).
    problem
        The problem file to check the plan against (default: ``mission``
        written in the domain's flavour, in a temporary folder).
    use_val
        Also check with VAL.
    check
        Check the plan at all (``False``: :attr:`CpfleetRun.verdict` is ``None``,
        for callers that check it against a problem of their own).
    """
    from cpfleet.pipeline import domain_flavour, solve
    from cpfleet.resources import domain_path

    domain_file = Path(domain) if domain is not None else domain_path()
    result = solve(
        mission,
        mode=mode,
        time_limit=time_limit,
        seed=seed,
        workers=workers,
        deterministic=deterministic,
        ceiling=ceiling,
        domain=domain_file,
        check=False,
    )
    if result.plan is None or not check:
        return CpfleetRun(result, None, Path(problem) if problem is not None else None, mission)
    if problem is not None:
        verdict = verify_plan(domain_file, problem, result.plan, use_val=use_val)
        return CpfleetRun(result, verdict, Path(problem), mission)
    with tempfile.TemporaryDirectory(prefix="cpfleet-bench-") as tmp:
        path = Path(tmp, f"{mission.name}.pddl")
        path.write_text(problem_text(mission, domain_flavour(domain_file)), encoding="utf-8")
        verdict = verify_plan(domain_file, path, result.plan, use_val=use_val)
    return CpfleetRun(result, verdict, None, mission)


def record_of(
    run: CpfleetRun,
    *,
    experiment: str,
    problem: str,
    robots: int,
    variant: str = "baseline",
    refuelling: str = "dynamic",
    time_limit: float,
    seed: int,
) -> RunRecord:
    """The :class:`RunRecord` of a :func:`run_cpfleet` run."""
    from cpfleet.scenarios import reach_violations

    r = run.result
    has_plan = r.plan is not None
    reasons = []
    if r.reason and not run.solved:
        reasons.append(r.reason)
    if run.verdict is not None and not run.verdict.accepted:
        reasons.append(run.verdict.reason)
    if not has_plan and not reasons:
        reasons.append(f"no plan ({r.status.value})")
    return RunRecord(
        experiment=experiment,
        problem=problem,
        robots=robots,
        variant=variant,
        refuelling=refuelling,
        mode=r.mode,
        time_limit=float(time_limit),
        seed=seed,
        ceiling=bool(r.parameters.get("ceiling", True)),
        status=r.status.value,
        solved=run.solved,
        first_plan_s=r.first_solution_seconds if has_plan else None,
        solve_s=r.solve_seconds,
        makespan_s=r.makespan if has_plan else None,
        first_makespan_s=first_makespan(r) if has_plan else None,
        lower_bound_s=float(r.lower_bound),
        gap=r.gap if has_plan else None,
        distance_m=r.total_distance if has_plan else None,
        actions=r.actions,
        reach_violations=len(reach_violations(run.mission)),
        checker_valid=run.verdict.checker_valid if run.verdict is not None else None,
        val_valid=run.verdict.val_valid if run.verdict is not None else None,
        reason=_one_line("; ".join(reasons)) if reasons else "",
    )


def error_record(
    exc: BaseException,
    *,
    experiment: str,
    problem: str,
    robots: int,
    variant: str = "baseline",
    refuelling: str = "dynamic",
    mode: str,
    time_limit: float,
    seed: int,
    seconds: float,
    ceiling: bool = True,
) -> RunRecord:
    """The record of a run whose solve raised ``exc``: status ``error``, unsolved.

    ``ceiling`` is the one the solve was asked for (there is no result to
    read it from).
    """
    return RunRecord(
        experiment=experiment,
        problem=problem,
        robots=robots,
        variant=variant,
        refuelling=refuelling,
        mode=mode,
        time_limit=float(time_limit),
        seed=seed,
        ceiling=ceiling,
        status="error",
        solved=False,
        first_plan_s=None,
        solve_s=seconds,
        makespan_s=None,
        first_makespan_s=None,
        lower_bound_s=0.0,
        gap=None,
        distance_m=None,
        actions=0,
        reach_violations=0,
        checker_valid=None,
        val_valid=None,
        reason=_one_line(f"{type(exc).__name__}: {exc}"),
    )
