"""``cpfleet.pipeline``: plan a mission end to end (:func:`solve`, also ``cpfleet.solve``).

Pipeline
--------
One :class:`~cpfleet.budget.Budget` reads the clock (from ``started``), sets
the search deadline that every stage obeys (none with ``ceiling=False``), and
fixes each stage's work from the time limit and the mission alone:

1. :func:`~cpfleet.planning.instance.compile_instance`; the check's inputs
   (domain and problem) start being read and parsed in a thread beside the
   search;
2. :func:`~cpfleet.planning.diagnosis.diagnose`: a mission proven infeasible is
   reported so, with the reason, without searching;
3. :func:`~cpfleet.planning.allocation.allocate` (the GA step);
4. :func:`~cpfleet.planning.heuristic.construct_schedule`: a first valid plan;
   further allocations (the runs to the transmission centre in the
   workload estimate, the mission's regions) replace it when their
   constructed plan is shorter and the routing relaxation's bound within
   them lower (:func:`_further_allocations`);
   then the bound: :func:`simple_lower_bound` and the routing relaxation
   (:mod:`cpfleet.solvers.ortools.relaxation`, a deterministic search), so
   that the next stage aims at it and the bound is known from here on;
5. :func:`~cpfleet.planning.improve.improve_schedule`: adaptive large-
   neighbourhood search over the routes for the work :func:`improve_work`
   gives :data:`_IMPROVE_SHARE` of the planned seconds, stopping early after
   :data:`_IMPROVE_PATIENCE` iterations without a new best or at the lower
   bound, as ``workers`` independent chains (each a process but the first)
   when the work is at least :data:`_CHAIN_MIN_WORK`; in ``joint`` mode
   first a search within the goal allocation from ``ga`` mode's start for
   :data:`_JOINT_WITHIN_SHARE` of the seconds, then one across the AUVs for
   :data:`_JOINT_IMPROVE_SHARE` (its odd chains from the best
   plan so far, the others from the first allocation's constructed plan,
   :func:`_search_start`); then the polish, a relocation descent
   from the best plan so far (:data:`_POLISH_SHARE`, with a search across
   the AUVs :data:`_JOINT_POLISH_SHARE`; where CP-SAT's proofs do not hold
   under the domain, what CP-SAT would have had but
   :data:`_UNPROVEN_CP_SAT_SHARE`), beside which the other workers
   search from the same plan when its work is at least
   :data:`_CHAIN_MIN_WORK`; under the ceiling a search whose
   work outlasts the clock stops where the later searches' work is expected
   to need the rest (:data:`_IMPROVE_EXPECTED_RATE` of their shares);
6. CP-SAT (``cpfleet.solvers.ortools.solve_cp``) over the allocation (``ga``
   mode) or over every AUV able to perform each group (``joint`` mode), with
   the best schedule so far as its complete hint: the bound, a proof of
   optimality where it can, and last improvements; in deterministic mode
   (the default) its budget is deterministic time, a fixed share of the
   limit at :data:`_DETERMINISTIC_TIME_PER_SECOND`;
7. export of the best schedule (:mod:`cpfleet.planning.export`) and check of
   the plan with cpfleet's checker against the chosen domain and problem.

The makespan and distance of the result are those of the exported plan.  The
lower bound is valid for every plan in which each AUV only does groups it is
allowed (in ``ga`` mode: its allocation) and every refuel follows a visit, a
send, the start or one pure navigation: the largest of the routing
relaxation's bound, :func:`simple_lower_bound` and, when neither pure
navigations nor fills can help (:func:`~cpfleet.planning.diagnosis.navigation_gain`
and :func:`~cpfleet.planning.diagnosis.fill_gain` are ``None``; CP-SAT's
model has neither), CP-SAT's bound.  CP-SAT's optimality and infeasibility
proofs count under the same condition only.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import operator
import os
import threading
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Literal, TypeVar, cast

import numpy as np

from cpfleet.budget import Budget
from cpfleet.checker import check_plan, load_domain, load_problem
from cpfleet.exceptions import CpfleetInputError
from cpfleet.geometry import shortest_path_lengths
from cpfleet.loading import as_mission
from cpfleet.mission import Mission
from cpfleet.pddl.domain import Domain
from cpfleet.pddl.task import Problem
from cpfleet.plan.exact import ExactDurationError, exact_durations
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.planning.allocation import Allocation, allocate
from cpfleet.planning.diagnosis import diagnose, fill_gain, navigation_gain
from cpfleet.planning.export import Export, ScheduleError, export_schedule
from cpfleet.planning.heuristic import HeuristicError, construct_schedule, hint_schedule
from cpfleet.planning.improve import ImproveParameters, improve_schedule
from cpfleet.planning.instance import (
    PlanningInstance,
    StepKind,
    check_energy_options,
    compile_instance,
    least_sends,
)
from cpfleet.planning.routes import coverage_problems, evaluate_route
from cpfleet.planning.schedule import Schedule
from cpfleet.result import ProgressEvent, Result, Status, TracePoint, visits_of
from cpfleet.solvers.ortools import solve_cp
from cpfleet.solvers.ortools.relaxation import RelaxationBound
from cpfleet.solvers.ortools.solve import RELAXATION_MAX, RELAXATION_SHARE, allowed_relaxation
from cpfleet.stopping import StopRequest, active_request, stop_on_signals, stop_requested
from cpfleet.vocabulary import TICKS_PER_SECOND

__all__ = [
    "MAX_SEED",
    "MODES",
    "MODE_ALIASES",
    "SEARCH_STAGES",
    "check_seed",
    "domain_flavour",
    "simple_lower_bound",
    "solve",
]

#: Solve modes: ``"ga"``, goal allocation first (the paper's GA: "goal
#: allocation", not a genetic algorithm), or ``"joint"``, CP-SAT over all AUVs.
MODES = ("ga", "joint")

#: The optional search stages of :func:`solve`, in the order they run.
SEARCH_STAGES = ("bound", "improve", "cp-sat")

#: Other names accepted for a mode: ``"allocate"`` is ``"ga"``.
MODE_ALIASES = {"allocate": "ga"}

Mode = Literal["ga", "allocate", "joint"]

#: Largest seed :func:`solve` accepts: CP-SAT's ``random_seed`` is a 32-bit
#: signed integer (scikit-learn's k-means takes ``[0, 2**32 - 1]``).
MAX_SEED = 2**31 - 1


def check_seed(seed: object, field: str = "seed") -> int:
    """``seed`` as an ``int`` when it is an integer in ``[0, MAX_SEED]``.

    Raises
    ------
    CpfleetInputError
        Otherwise, with ``field`` as the error's field.
    """
    if not isinstance(seed, bool):
        try:
            value = operator.index(seed)  # type: ignore[arg-type]
        except TypeError:
            pass
        else:
            if 0 <= value <= MAX_SEED:
                return value
    raise CpfleetInputError(
        f"{field} must be an integer in [0, {MAX_SEED}] (2**31 - 1), got {seed!r}", field=field
    )


def domain_flavour(domain: str | Path) -> Literal["cpfleet", "icaps2019"]:
    """The problem flavour matching a domain file: ``icaps2019`` for ``domain_surface_auvs``."""
    text = Path(domain).read_text(encoding="utf-8").lower()
    head = text.split("(domain", 1)
    if len(head) == 2 and head[1].split(")", 1)[0].strip() == "domain_surface_auvs":
        return "icaps2019"
    return "cpfleet"


def _domain_name(domain: Path) -> str:
    text = domain.read_text(encoding="utf-8").lower()
    head = text.split("(domain", 1)
    return head[1].split(")", 1)[0].strip() if len(head) == 2 else domain.name


# ---------------------------------------------------------------------------
# lower bound
# ---------------------------------------------------------------------------


def _floor_grid(value: float) -> Fraction:
    """A value at most ``value``, on the ms grid, 1 ms below it (floating-point slack)."""
    return max(Fraction(0), Fraction(math.floor(value * TICKS_PER_SECOND) - 1, TICKS_PER_SECOND))


def simple_lower_bound(
    instance: PlanningInstance, allowed: Mapping[str, Collection[int]]
) -> Fraction:
    """A valid lower bound on the makespan when AUV ``a`` may only do ``allowed[a]``.

    With ``dur_a(g)`` the visit's action durations (each rounded down to the
    ms), ``sp_a(u, w)`` the shortest navigation time of AUV ``a`` and
    ``in(w)`` the least time of a navigation into ``w`` (0 when some AUV
    starts at ``w`` or ``w`` is a dock, where a refuel may bring it):

    .. math::

        LB = \\max\\Big( \\max_g \\min_a \\big(sp_a(s_a, w_g) + dur_a(g)\\big),\\;
             \\max_a \\big(\\textstyle\\sum_{g \\in F_a} dur_a(g)
                   + \\sum_{w \\in W(F_a)} in_a(w)\\big),\\;
             \\frac{1}{K}\\big(\\textstyle\\sum_g \\min_a dur_a(g)
                   + \\sum_w \\min_a in_a(w) + t_{send}\\big) \\Big)

    where ``F_a`` are the groups only ``a`` may do, ``K`` the number of AUVs
    with work and ``t_send`` one send when the mission has a data goal.
    Every AUV's actions are sequential, so each term is at most the makespan.

    The second term also counts the transmissions the stores force: a store
    of capacity ``C`` and initial level ``l_0`` collecting ``U`` units is sent
    ``r >= ceil((l_0 + U) / C) - 1`` times (a send needs it exactly full and
    empties it), each send lasting ``t_send``; no two sends of one store
    happen without a visit in between, so the AUV navigates into the TC at
    least ``max(r_image, r_sample)`` times, each navigation at least
    ``in_a(TC)`` and a different leg from the entries into the goals'
    waypoints.
    """
    mission = instance.mission
    names = [a.name for a in instance.auvs]
    wps = list(mission.waypoint_names)
    index = {w: i for i, w in enumerate(wps)}
    n = len(wps)
    taf = float(mission.constants.time_addition_factor)
    dist = np.full((n, n), np.inf)
    for i, a in enumerate(wps):
        dist[i, i] = 0.0
        for j, b in enumerate(wps):
            if i != j and mission.has_distance(a, b):
                dist[i, j] = mission.distance(a, b)
    sp = shortest_path_lengths(dist)
    starts = {mission.auv(a).start for a in names}
    docks = set(mission.dock_waypoints) if mission.asv is not None else set()

    def grid_down(x: Fraction) -> float:
        return math.floor(x * TICKS_PER_SECOND) / TICKS_PER_SECOND

    def dur(auv: str, g: int) -> float | None:
        o = instance.option(auv, g)
        if o is None:
            return None
        return sum(grid_down(a.duration) for a in o.actions)

    def entry(auv: str, w: str) -> float:
        if w in starts or w in docks:
            return 0.0
        j = index[w]
        col = dist[:, j].copy()
        col[j] = np.inf
        best = float(col.min())
        return 0.0 if not math.isfinite(best) else best / mission.auv(auv).speed * taf

    allowed_by_group: dict[int, list[str]] = {}
    for auv, groups in allowed.items():
        for g in groups:
            if instance.option(auv, g) is not None:
                allowed_by_group.setdefault(g, []).append(auv)
    terms = [0.0]
    # reach each group
    for g, auvs in allowed_by_group.items():
        w = index[instance.groups[g].waypoint]
        best = math.inf
        for auv in auvs:
            d = dur(auv, g)
            assert d is not None
            s = index[mission.auv(auv).start]
            reach = float(sp[s, w])
            if not math.isfinite(reach):
                continue
            best = min(best, reach / mission.auv(auv).speed * taf + d)
        if math.isfinite(best):
            terms.append(best)

    def stations(auv: str, groups: list[int]) -> float:
        # sends forced by the stores, and a navigation into the TC per run of them
        tc = instance.transmission_centre
        v = mission.auv(auv)
        opts = [o for g in groups if (o := instance.option(auv, g)) is not None]
        units_i = sum(o.image_units for o in opts)
        units_s = sum(o.sample_units for o in opts)
        need_i = least_sends(v.initial_image_data, units_i, v.image_capacity)
        need_s = least_sends(v.initial_sample_data, units_s, v.sample_capacity)
        if tc is None or not (need_i or need_s):
            return 0.0
        legs = max(need_i, need_s)
        # one ms less per leg: exported durations are rounded to the nearest ms
        leg = max(0.0, entry(auv, tc) - 0.001)
        return (need_i + need_s) * grid_down(instance.send_duration()) + legs * leg

    # groups only one AUV may do
    for auv in names:
        forced = [g for g, auvs in allowed_by_group.items() if auvs == [auv]]
        if forced:
            work = sum(dur(auv, g) or 0.0 for g in forced)
            work += sum(entry(auv, w) for w in {instance.groups[g].waypoint for g in forced})
            work += stations(auv, forced)
            terms.append(work)
    # total work over the fleet
    busy = {a for auvs in allowed_by_group.values() for a in auvs}
    if busy:
        total = 0.0
        for g, auvs in allowed_by_group.items():
            total += min(dur(a, g) or 0.0 for a in auvs)
        by_wp: dict[str, list[str]] = {}
        for g, auvs in allowed_by_group.items():
            by_wp.setdefault(instance.groups[g].waypoint, []).extend(auvs)
        total += sum(min(entry(a, w) for a in auvs) for w, auvs in by_wp.items())
        if instance.needs_transmission:
            total += float(instance.send_duration())
        terms.append(total / len(busy))
    return _floor_grid(max(terms))


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------


class _PreparedCheck:
    """The check's inputs, read and parsed in a thread beside the search.

    Reading the problem (the user's file, cleaned of ignored objects, or the
    problem written from the mission) and parsing it with the domain takes
    seconds on large missions (a 1 MB problem: about 2 s, three times that on
    a loaded machine), and none of it depends on the plan.  Done in a daemon
    thread while the heuristic and CP-SAT run (CP-SAT's search does not hold
    the interpreter lock), only the plan's simulation is left for the end.
    """

    def __init__(self, work: Callable[[], tuple[Domain, Problem, str]]) -> None:
        self._work = work
        self._out: tuple[Domain, Problem, str] | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="cpfleet-check", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._out = self._work()
        except BaseException as exc:  # handed to the caller of result()
            self._error = exc

    def done(self) -> bool:
        """Whether the inputs are ready."""
        return not self._thread.is_alive()

    def result(self) -> tuple[Domain, Problem, str]:
        """``(domain, problem, what was checked)``; re-raises what the reading raised."""
        self._thread.join()
        if self._error is not None:
            raise self._error
        assert self._out is not None
        return self._out


def _check(domain: Domain, problem: Problem, plan: TimedPlan) -> tuple[bool | None, str | None]:
    result = check_plan(domain, problem, plan)
    return bool(result.valid), None if result.valid else result.report(10)


def _prepare_check(
    mission: Mission, domain_file: Path, flavour: str, problem: str | Path | None
) -> _PreparedCheck:
    """Start reading and parsing what the final plan is checked against."""

    def work() -> tuple[Domain, Problem, str]:
        from cpfleet.pddl.problem_reader import read_clean_problem
        from cpfleet.pddl.problem_writer import problem_to_pddl

        if problem is None:
            text = problem_to_pddl(mission, flavour=cast(Any, flavour))
            what = f"the problem written from mission {mission.name}"
        else:
            cleaned = read_clean_problem(problem)
            text, what = cleaned.text, cleaned.description()
        domain_ast = load_domain(domain_file)
        return domain_ast, load_problem(text, domain_ast), what

    return _PreparedCheck(work)


# ---------------------------------------------------------------------------
# the heuristic's schedules, with and without a warm start
# ---------------------------------------------------------------------------

#: Share of ``time_limit`` the constructive heuristic may use (the rest is CP-SAT's).
_HEURISTIC_SHARE = 0.5

#: Share of ``time_limit`` (less the finishing reserve) for the improvement
#: stage's search within the allocation (the one ``ga`` mode runs); CP-SAT,
#: which proves the bound and may improve further, has the rest.  Measured
#: against 0.5 on six one- and two-AUV paper cells (30 s, 2 workers): 0.65
#: shortened problem_2 and problem_5 with one AUV by 0.6 %, 0.6 the second.
_IMPROVE_SHARE = 0.6

#: In ``joint`` mode, the share of the search across the AUVs that follows the
#: one within the allocation; the polish and CP-SAT have what the two leave.
#: Below 0.25 it costs joint plans: 0.2 lengthened problem_6 with 2 AUVs by
#: 1.4 %.  0.35 against 0.25 on the 12 paper cells with 2 and 3 AUVs (30 s,
#: 2 workers, seed 0, no ceiling): shorter in 3 (problem_4 with 3 AUVs,
#: problem_5 with 2 and 3), never longer; the search wins 7 of the 12 over the
#: one within the allocation, CP-SAT none (it only ties problem_1 with 2
#: AUVs).  0.35 until the polish took 0.05 of it.  Its odd chains (chain 1
#: with 2 workers) start from the best plan so far, the search within the
#: allocation's, its even ones from the constructive plan: on the 12 cells
#: never longer, shorter in 3 (problem_3 with 2 AUVs 17 018 -> 16 830 s,
#: problem_4 with 2 AUVs 21 867 -> 21 773, problem_6 with 2 AUVs
#: 25 378 -> 25 116); every chain from the best plan lengthened 3
#: (problem_2 with 2 AUVs 15 438 -> 15 944, problem_4 with 3 AUVs
#: 15 079 -> 15 642, problem_5 with 2 AUVs 23 114 -> 23 545).  0.30 until
#: the search within the allocation gave it 0.25 of its 0.6
#: (:data:`_JOINT_WITHIN_SHARE`).
_JOINT_IMPROVE_SHARE = 0.55

#: In ``joint`` mode with a search across the AUVs, the share of the search
#: within the allocation before it (``ga`` mode's search, from its start, in
#: less than :data:`_IMPROVE_SHARE`).  So ``joint`` mode no longer repeats
#: ``ga`` mode's search: that it is never worse is measured, not built in.
#: Against 0.6 (with 0.30 across) on the 12 paper cells with 2 and 3 AUVs
#: (30 s, 2 workers, seed 0, no ceiling, domain energy model), with the search
#: across the AUVs taking what it gives up: 0.45 shorter in 3 (problem_4 with
#: 3 AUVs 15 005 -> 14 660 s, problem_4 with 2 AUVs 21 773 -> 21 443), never
#: longer; 0.40 the same 3; 0.35 shorter in 6 (problem_2 with 2 AUVs
#: 15 438 -> 14 443, problem_6 with 2 AUVs 24 528 -> 24 158, problem_5 with 2
#: AUVs 23 114 -> 22 953, and the 3), never longer; 0.30 shorter in 6 but
#: problem_6 with 2 AUVs 24 528 -> 25 282, above ``ga`` mode's 24 877.
_JOINT_WITHIN_SHARE = 0.35

#: Share of the planned seconds for the polish that follows the searches: a
#: relocation descent (``descent_share=1``, see "Descent" in
#: :mod:`cpfleet.planning.improve`) from the best plan so far, across the AUVs
#: in ``joint`` mode; CP-SAT's share shrinks by as much.  Measured on the 36
#: paper cells (30 s, 2 workers, seed 0, no ceiling, domain energy model)
#: against the searches alone (the search across then 0.35): never longer,
#: shorter in 9 (problem_3 with
#: 2 AUVs in joint mode 16 962.5 -> 16 908.4 s, ga mode's plan; problem_5
#: with one AUV 45 846 -> 45 629; problem_6 with 2 AUVs in joint mode
#: 25 331 -> 25 218).  A descent inside each search instead (a quarter of its
#: work) lengthened problem_2 with 2 AUVs in ga mode by 3.3 %: the search
#: needs its work.  0.20 against 0.10 (the descent taking the route that ends
#: last first, same cells and settings): never longer, shorter in 3
#: (problem_5 with one AUV 45 629 -> 45 585, problem_5 with 2 AUVs in ga mode
#: 25 207 -> 25 147); CP-SAT's share in ga mode goes from 0.3 to 0.2.
#: With several workers the other chains search from the same plan beside the
#: descent (chain 0): on the same cells never longer, shorter in 9 (problem_4
#: with one AUV 43 345 -> 43 060 s, problem_5 with 3 AUVs in ga mode
#: 16 041 -> 15 938), where the second core idled before.
_POLISH_SHARE = 0.20

#: In ``joint`` mode with a search across the AUVs, the polish's share (it and
#: the search across shared what the search across had alone, 0.35).
_JOINT_POLISH_SHARE = 0.05

#: Where CP-SAT's optimum, bound and infeasibility do not hold under the
#: domain (pure navigations or fills may help: several docks, stores that a
#: take can top up), CP-SAT can only add plans; it keeps this share of the
#: planned seconds and the polish has the rest of what CP-SAT would have had
#: (in ``ga`` mode 0.35 instead of 0.20).  Measured on the 18 ``ga`` cells
#: (30 s, 2 workers, seed 0, no ceiling, domain energy model; all have
#: several docks): never longer, shorter in 3 (problem_3 with 2 AUVs
#: 17 018 -> 16 845 s, problem_3 with 3 AUVs 11 723 -> 11 677, problem_5 with
#: 3 AUVs 15 938 -> 15 840); CP-SAT's plans only tied there (problem_1 with 2
#: and 3 AUVs, problem_2 with 3: the hint it was given).
_UNPROVEN_CP_SAT_SHARE = 0.05

#: Share of the planned seconds of which the routing relaxation's
#: deterministic budget is :data:`RELAXATION_SHARE` (at most
#: :data:`RELAXATION_MAX`).
_RELAXATION_BASE = 0.5

#: Seconds one unit of the improvement stage's work takes
#: (:attr:`~cpfleet.planning.improve.ImproveResult.work`), an upper estimate:
#: measured on a 2-core machine at 8.6-14.8 microseconds over the 30 searches
#: of the paper's presets (``benchmarks/improve.py --calibrate``,
#: ``benchmarks/results/optimiser/improve_calibration.md``).  Just above the largest
#: (a search then overshoots its share by at most a few per cent, which the
#: stages after it absorb), since a larger figure costs the large one-AUV
#: searches iterations: 20 microseconds lost problem_4 with one AUV 1.4 %.
_IMPROVE_SECONDS_PER_WORK = 1.5e-5

#: The share of its seconds an improvement search's work is expected to take
#: on an idle machine (its work at :data:`_IMPROVE_SECONDS_PER_WORK` is an upper
#: estimate): under the ceiling a search stops where the later searches' work,
#: at this rate, needs the seconds left.  Measured in the pipeline (30 s, no
#: ceiling, one worker, two solves side by side on a 2-core AMD EPYC), over the
#: searches of at least 50 000 units: the 36 paper cells' 60 at 3.8 to 12.8 us
#: per unit, median 7.8; three large generated missions' at 9.8 to 16.1 us, and
#: their polishes (relocation descents with 4 and 8 AUVs) at 11 to 31 us.
#: Reserving the later searches' nominal seconds instead (rate 1) cut the first
#: search of a 181-goal mission with 8 AUVs in ``ga`` mode although the whole
#: solve took 22 s of 30 without the ceiling.
_IMPROVE_EXPECTED_RATE = 2 / 3

#: Work of an improvement search below which it runs one chain whatever
#: ``workers`` says: each further chain is a fresh process that takes about
#: 0.4 s to start (importing cpfleet, compiling the mission) on a 2-core
#: machine, beside the first chain's work.  1 s against 2 s on the 12 paper
#: cells with 2 and 3 AUVs in ``joint`` mode (30 s, 2 workers, seed 0, no
#: ceiling), whose polish (0.05 of the seconds) then gets its second chain:
#: never longer, shorter in 2 (problem_1 with 2 AUVs 12 186 -> 11 968 s,
#: problem_4 with 3 AUVs 15 079 -> 15 005).
_CHAIN_MIN_WORK = math.floor(1.0 / _IMPROVE_SECONDS_PER_WORK)

#: Iterations of one improvement search at most (its work budget ends it first).
_IMPROVE_MAX_ITERATIONS = 10**7

#: The improvement stage stops after this many iterations without a new best
#: (two and a half of its cooling cycles), or once it reaches the lower bound.
_IMPROVE_PATIENCE = 5000

#: Deterministic seconds CP-SAT is given per second of its share with
#: ``deterministic=True``: below what one worker does on an idle 2-core
#: machine (about 0.3 deterministic seconds per wall-clock second measured on
#: problem_3's model), so that the work ends before the wall-clock ceiling.
_DETERMINISTIC_TIME_PER_SECOND = 0.15


def _as_sets(allowed: Mapping[str, Collection[int]]) -> dict[str, frozenset[int]]:
    """``allowed`` with every AUV's groups as a set (AUVs with none left out)."""
    return {a: frozenset(g) for a, g in allowed.items() if g}


def _search_start(
    polish: bool, index: int, best: Schedule, start: Schedule, first: Schedule | None
) -> Schedule:
    """Where an improvement search starts (its even chains): the polish from the
    best plan so far, the search across the AUVs (``index > 0``) from the first
    allocation's constructed plan, the search within the allocation from the
    constructed plan (the allocation taken's)."""
    if polish:
        return best
    if index > 0 and first is not None:
        return first
    return start


def improve_work(seconds: float) -> int:
    r"""An improvement search's work budget for ``seconds`` of its share.

    .. math:: W = \left\lfloor \frac{s}{c} \right\rfloor

    with ``c`` :data:`_IMPROVE_SECONDS_PER_WORK`.  Work units (the states the
    station programme expands, plus a cost per visit and iteration; see
    :attr:`~cpfleet.planning.improve.ImproveResult.work`), not seconds, so
    that a run does the same work on any machine and returns the same plan;
    ``c`` is set above what an idle machine of the kind it was measured on
    needs, so the work is done before the share's seconds run out.
    """
    return max(0, math.floor(seconds / _IMPROVE_SECONDS_PER_WORK))


#: Seconds kept at the end of ``time_limit`` for exporting and checking the plan.
_FINISH_RESERVE = 2.0

#: Seconds the checker needs per fact of the problem file it parses (measured
#: on a 2-core machine: 2 s for the ~90 000 distance facts of 300 waypoints).
_CHECK_SECONDS_PER_FACT = 2.5e-5


def _finish_reserve(mission: Mission, time_limit: float, parsing: bool) -> float:
    """Seconds to keep for export and check: ``min(2, 0.1 T)``, plus ``c * |W|^2``
    while the check's problem is still being parsed (``parsing``)."""
    base = min(_FINISH_RESERVE, 0.1 * time_limit)
    if not parsing:
        return base
    return base + _CHECK_SECONDS_PER_FACT * len(mission.waypoints) ** 2


@dataclass(frozen=True)
class _Candidate:
    makespan: Fraction
    schedule: Schedule
    export: Export
    assignment: dict[str, set[int]]
    hinted: bool = False


def _complete(
    instance: PlanningInstance, schedule: Schedule, hinted: bool = False
) -> _Candidate | None:
    """``schedule`` exported, when its routes are valid and it covers the goals."""
    if coverage_problems(instance, schedule):
        return None
    try:
        exported = export_schedule(instance, schedule)
    except ScheduleError:
        return None
    timed = exported.timed_schedule(schedule)
    return _Candidate(
        exported.makespan,
        timed,
        exported,
        {a: set(g) for a, g in schedule.allocation().items()},
        hinted,
    )


def _hinted_assignment(
    instance: PlanningInstance, hinted: Schedule, allocation: Mapping[str, Collection[int]]
) -> dict[str, set[int]]:
    """Visit groups per AUV: the hint's owner when it can do the group, else the allocation's."""
    owner: dict[int, str] = {}
    for auv, groups in allocation.items():
        for g in groups:
            owner[g] = auv
    for auv, groups in hinted.allocation().items():
        for g in groups:
            if instance.option(auv, g) is not None:
                owner[g] = auv
    out: dict[str, set[int]] = {a.name: set() for a in instance.auvs}
    for g, auv in owner.items():
        out[auv].add(g)
    return out


def _clock_cuts(cuts: Sequence[str], budget: Budget) -> tuple[str, ...]:
    """The stages in ``cuts``, once each in pipeline order; none after a signal's
    stop (the solve is then interrupted, not cut by the clock)."""
    return () if budget.request.is_set else tuple(dict.fromkeys(cuts))


def _heuristic_candidates(
    instance: PlanningInstance,
    allocation: Mapping[str, Collection[int]],
    hint: TimedPlan | Schedule | None,
    remaining: Callable[[], float],
    reasons: list[str],
    cuts: list[str] | None = None,
) -> list[_Candidate]:
    """The heuristic's complete schedules: the hint as it is, hinted, and from ``allocation``.

    With a hint, its steps that apply to ``instance`` (:func:`hint_schedule`)
    are taken as they are when they make a complete valid schedule, and its
    visit orders start a construction over the hint's assignment (groups it
    lacks go where ``allocation`` puts them).  The plain construction from
    ``allocation`` follows while ``remaining()`` seconds are left (always
    without a hint).  Failures are appended to ``reasons``, and
    ``"heuristic"`` to ``cuts`` when a construction ran out of those seconds.
    """
    out: list[_Candidate] = []
    if hint is not None:
        hinted = hint_schedule(instance, hint)
        direct = _complete(instance, hinted, True)
        if direct is not None:
            out.append(direct)
        try:
            found = construct_schedule(
                instance,
                _hinted_assignment(instance, hinted, allocation),
                time_limit=max(0.0, remaining()),
                orders=hinted.allocation(),
            )
            if found.budget_exhausted and cuts is not None:
                cuts.append("heuristic")
            candidate = _complete(instance, found.schedule, True)
            if candidate is not None:
                out.append(candidate)
        except HeuristicError as exc:
            reasons.append(f"heuristic from the hint: {exc}")
        if out and remaining() <= 0:
            return out
    try:
        found = construct_schedule(instance, allocation, time_limit=max(0.0, remaining()))
        if found.budget_exhausted and cuts is not None:
            cuts.append("heuristic")
        problems = coverage_problems(instance, found.schedule)
        if problems:
            raise ScheduleError("; ".join(problems))
        candidate = _complete(instance, found.schedule)
        if candidate is None:
            raise ScheduleError("the heuristic's schedule cannot be exported")
        out.append(candidate)
    except (HeuristicError, ScheduleError) as exc:
        if not out:
            reasons.append(f"heuristic: {exc}")
    return out


#: A further allocation must construct a plan this much shorter (relative) than
#: the one it would replace: constructed plans lie 20 to 50 % above the searched
#: ones, and on the paper's missions with 3 AUVs the allocations by regions
#: differ from k-means' by a group or two, constructing within 0.05 %.
_ALLOCATION_MARGIN = Fraction(1, 200)


def _further_allocations(
    instance: PlanningInstance,
    seed: int,
    allocation: Allocation,
    found: list[_Candidate],
    remaining: Callable[[], float],
    relax: Callable[[Mapping[str, Collection[int]]], RelaxationBound | None],
    cuts: list[str],
) -> list[_Candidate]:
    """``found``, or the plans of a further allocation first when it is better at both ends.

    The further allocations, in this order: with the runs to the
    transmission centre the stores force in the workload estimate
    (``allocate(..., transmissions=True)``), by the mission's regions
    (``by_regions=True``), and by the regions with the runs.  A constructed
    plan is an upper bound on what the search within its allocation
    reaches, the routing relaxation's bound within its assignment a lower
    bound: an allocation replaces the best so far only when both are below
    that one's, its plan by :data:`_ALLOCATION_MARGIN` at least.  Measured
    (30 s, 2 workers, seed 0, no ceiling): with the first alone and taken on
    the shorter construction alone, problem_6 with 2 AUVs in ``ga`` mode went
    25 378 -> 24 877 s but problem_3 with 2 AUVs 16 845 -> 17 768 (its bound
    within the allocation 16 220 -> 17 051); on the lower bound alone, a
    generated mission of 6 AUVs in 8 regions went 8 876 -> 9 349 s.  With all
    three, on that mission the allocation by regions is taken (constructed
    5 965 s, bound 5 964) and ``ga`` mode ends at 5 965 s; on 8 generated
    missions of 2 to 8 AUVs ``ga`` mode is shorter in 7 (by up to 33 %; with
    3 AUVs in 6 regions 9 481 -> 6 669 s, once the allocation by regions left
    out the balance of single groups) and the same in 1, and on the 36 paper
    cells the same but for problem_6 with 2 AUVs (above).  When the
    heuristic's seconds run out before the allocations are through,
    ``"heuristic"`` is appended to ``cuts``.
    """
    best_plans = found
    best = min(found, key=lambda c: c.makespan)
    seen = [_as_sets(allocation.groups)]
    for options in ({"transmissions": True}, {"by_regions": True},
                    {"by_regions": True, "transmissions": True}):  # fmt: skip
        if remaining() <= 0 or stop_requested():
            cuts.append("heuristic")
            break
        further = allocate(instance, seed=seed, **options)
        if _as_sets(further.groups) in seen:
            continue
        seen.append(_as_sets(further.groups))
        plans = _heuristic_candidates(instance, further.groups, None, remaining, [], cuts)
        if not plans:
            continue
        shortest = min(plans, key=lambda c: c.makespan)
        if shortest.makespan >= best.makespan * (1 - _ALLOCATION_MARGIN):
            continue
        if remaining() <= 0:
            cuts.append("heuristic")
            continue
        bound, its_bound = relax(best.assignment), relax(shortest.assignment)
        if bound is None or its_bound is None or its_bound.makespan >= bound.makespan:
            continue
        best_plans, best = plans, shortest
    return best_plans if best_plans is found else [*best_plans, *found]


# ---------------------------------------------------------------------------
# ga mode's fallback to joint mode
# ---------------------------------------------------------------------------

#: Least seconds left for ``ga`` mode to fall back to ``joint`` mode by itself.
_FALLBACK_MIN_SECONDS = 1.0

#: Which of two plans with the same makespan is reported: CP-SAT's (it comes
#: with the proof), then the improvement stage's, then the heuristic's.
_SOLVER_RANK = {"cp-sat": 0, "alns": 1, "heuristic": 2}


def _joint_fallback(
    solver: Callable[..., Result],
    mission: Mission,
    left: float,
    offset: float,
    *,
    progress: Callable[[ProgressEvent], None] | None,
    **options: Any,
) -> Result:
    """``joint`` mode in the ``left`` seconds a ``ga`` solve without a plan has left
    (its whole time limit again without a ceiling).

    Called when CP-SAT proved that cpfleet's route model has no plan within
    the goal allocation: the mission may still have plans with another
    allocation, which ``joint`` mode lets CP-SAT choose.  The result is the
    joint solve's (its mode is ``"joint"``, its bound holds for the whole
    mission), with a first reason saying so; its times count from the start
    of the ``ga`` solve (``offset`` seconds before).
    """
    forward = None
    if progress is not None:
        report = progress

        def forward(event: ProgressEvent) -> None:
            report(dataclasses.replace(event, elapsed=event.elapsed + offset))

    joint = solver(mission, mode="joint", time_limit=left, progress=forward, **options)
    within = f"in the {left:.1f} s left" if options.get("ceiling", True) else f"for {left:g} s"
    note = (
        "ga mode: cpfleet's route model has no plan within the goal allocation, so the "
        f"mission was solved in joint mode (CP-SAT chooses the allocation) {within}"
    )
    return dataclasses.replace(
        joint,
        reason="\n".join([note, joint.reason]) if joint.reason else note,
        solve_seconds=offset + joint.solve_seconds,
        first_solution_seconds=(
            None if joint.first_solution_seconds is None else offset + joint.first_solution_seconds
        ),
        trace=tuple(TracePoint(p.seconds + offset, p.objective, p.bound) for p in joint.trace),
    )


# ---------------------------------------------------------------------------
# solve
# ---------------------------------------------------------------------------


_Solve = TypeVar("_Solve", bound=Callable[..., Result])


def _stoppable(function: _Solve) -> _Solve:
    """Make ``function`` stop early on SIGINT or SIGTERM and say so in its result.

    The call runs inside :func:`cpfleet.stopping.stop_on_signals`: the first
    signal stops the heuristic and every CP-SAT search within a fraction of a
    second, the best plan found so far is exported and checked as usual, and
    the result's status becomes :attr:`~cpfleet.result.Status.INTERRUPTED`.
    A second signal raises :class:`KeyboardInterrupt`.
    """

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Result:
        with stop_on_signals() as request:
            result = function(*args, **kwargs)
        if request.is_set and result.status is not Status.INFEASIBLE:
            return dataclasses.replace(result, status=Status.INTERRUPTED)
        return result

    return cast(_Solve, wrapper)


@_stoppable
def solve(
    mission: Mission | str | os.PathLike[str],
    mode: Mode = "ga",
    time_limit: float = 30.0,
    seed: int = 0,
    workers: int | None = None,
    deterministic: bool = True,
    progress: Callable[[ProgressEvent], None] | None = None,
    *,
    domain: str | Path | None = None,
    problem: str | Path | None = None,
    check: bool = True,
    hint: TimedPlan | Schedule | None = None,
    started: float | None = None,
    energy_model: str = "safe",
    energy_margin: float = 0.0,
    current: object = None,
    stages: Collection[str] = SEARCH_STAGES,
    ceiling: bool = True,
) -> Result:
    """Plan ``mission`` and return the best plan found within ``time_limit``.

    Parameters
    ----------
    mission
        The mission: a :class:`~cpfleet.mission.Mission`, or what
        :func:`cpfleet.loading.load_mission` resolves (a preset name such as
        ``"demo"``, or the path of a ``.json`` or ``.pddl`` mission file, as a
        string or :class:`~pathlib.Path`).  ``None`` is not the default
        preset here: it raises :class:`TypeError`, as does any other type.
    mode
        ``"ga"`` (goal allocation, also spelled ``"allocate"``): allocate
        goals first (k-means, capability condition, assignment), then
        schedule each AUV's share jointly with CP-SAT; ``"joint"``: CP-SAT
        chooses the allocation as well.  The result's ``mode`` is ``"ga"``
        or ``"joint"``.
    time_limit
        Seconds for the whole solve (> 0).
    seed
        Seed of k-means and of CP-SAT: an integer in ``[0, MAX_SEED]``
        (CP-SAT's ``random_seed`` is a 32-bit signed integer).
    workers
        Independent chains of the improvement stage (the first in this
        process, each other in a process of its own; one chain when a
        search's share is under 1 s), the routing relaxation's pools bounded
        at once (each pool's bound is the same with any number), and CP-SAT's
        workers when not ``deterministic`` (default: the machine's cores, at
        most 2).  The plan
        depends on it: the same seed with another ``workers`` may give
        another plan.
    deterministic
        Reproducible search (the default): every stage's budget is a count of
        work fixed by ``time_limit`` and the mission (the improvement stage's
        iterations, CP-SAT's deterministic time on one worker), so two runs
        with the same seed give the same plan on an idle machine.  The
        wall-clock limit stays a ceiling: on a loaded machine a stage may be
        cut short by it, and the plan may then differ (the result's
        :attr:`~cpfleet.result.Result.clock_cuts` names such stages).  ``False``: CP-SAT
        runs ``workers`` workers for the seconds left, which is not
        reproducible.
    progress
        Called with a :class:`~cpfleet.result.ProgressEvent` whenever the best
        plan or bound improves.
    domain
        The PDDL domain the plan is checked against (default: cpfleet's
        bundled domain; the published ``domain_surface_auvs`` is checked with
        an ``icaps2019`` problem).
    problem
        The PDDL problem file the plan must be valid for, e.g. the file the
        mission was read from (:func:`cpfleet.loading.problem_file` gives it
        for a MISSION argument).  The verdict (:attr:`Result.plan_valid`) is
        computed against this file as given, never against a rewrite of it;
        only objects of types the domain lacks, and the facts, fluents and
        goals about them, which the mission leaves out, are left out of the
        checked copy (:func:`cpfleet.pddl.problem_reader.clean_problem`), and
        :attr:`Result.checked_problem` then says so.  ``None``: the problem
        written from ``mission`` for ``domain``
        (:func:`~cpfleet.pddl.problem_writer.problem_to_pddl`).  A file that
        cannot be read leaves the plan unchecked, with the reason.
    check
        Check the returned plan with cpfleet's checker.
    hint
        A warm start: a plan or schedule of this mission or of a version of
        it (e.g. the rest of an old plan after replanning; goals it has that
        the mission lacks are ignored, goals it lacks are added).  Its visit
        orders start the heuristic, which repairs its refuels and
        transmissions; the best complete schedule (the hint itself when it is
        valid as it is) is CP-SAT's hint, so a valid hint is never worsened.
    started
        The :func:`time.perf_counter` reading from which ``time_limit``
        counts (default: the call).  The command line passes the moment it
        began reading the mission, so that parsing a PDDL file counts too.
    energy_model
        ``"safe"`` (the default): no route goes below the navigation reserve
        in still water, so every refuel from ``p`` needs ``d(p, dock) * rate
        + reserve`` at its start; ``"domain"``: the published conditions only
        (a refuel may start nearly empty), for comparison with the paper and
        other planners.  See :mod:`cpfleet.planning.instance`.
    energy_margin
        Fraction ``F`` of each AUV's capacity, in ``[0, 1)``, held back beyond
        the reserve in every minimum-energy condition the planner enforces.
    current
        The forecast sea current to plan for: ``None`` (still water), a pair
        ``(u, v)`` in m/s, a :class:`~cpfleet.currents.SeaCurrent`
        or a :class:`~cpfleet.currents.CurrentField`.  The mission planned is
        then :func:`cpfleet.currents.current_aware_mission` of ``mission``
        (direction-dependent water distances), and the plan is checked
        against the problem written from it (``problem`` is not used: its
        distances are those of still water).
    stages
        The search stages to run after the heuristic's first plan, of
        :data:`SEARCH_STAGES` (``"bound"``: the routing relaxation,
        ``"improve"``: the large-neighbourhood search, ``"cp-sat"``); the
        default runs them all, ``()`` plans with the heuristic alone (as the
        simulator's fast replanner does).  Diagnosis, allocation,
        construction and export always run, the check when ``check``.
    ceiling
        Whether ``time_limit`` is a ceiling (the default): every stage stops
        there, whatever work it has left.  ``False`` (with ``deterministic``
        only): the limit only sizes the stages' work, no stage is cut by the
        clock, and the plan is the same on any machine, however fast or
        busy, for the same mission, seed, ``workers`` and ``time_limit``
        (and versions of cpfleet and OR-Tools); the solve then takes as long
        as that work does, longer than ``time_limit`` on a slower machine
        than the one the work rates were measured on.  ``ga`` mode's
        fallback to ``joint`` mode then has a ``time_limit`` of its own.

    Returns
    -------
    Result
        Status, plan, bound, statistics; an infeasible mission is a result
        with the reason, not an exception.

    Raises
    ------
    CpfleetInputError
        On a bad ``mode``, ``time_limit``, ``seed`` or ``workers`` (naming the
        field), or a mission name or file that cannot be loaded.
    TypeError
        When ``mission`` is neither a mission, a preset name nor a path.
    """
    mode = cast(Mode, MODE_ALIASES.get(mode, mode))
    if mode not in MODES:
        raise CpfleetInputError(
            f"mode must be one of {', '.join([*MODES, *MODE_ALIASES])}, got {mode!r}"
        )
    if not (isinstance(time_limit, int | float) and math.isfinite(time_limit) and time_limit > 0):
        raise CpfleetInputError(f"time_limit must be a number > 0, got {time_limit!r}")
    if workers is None:
        workers = max(1, min(2, os.cpu_count() or 1))
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise CpfleetInputError(f"workers must be an integer >= 1, got {workers!r}")
    seed = check_seed(seed)
    if isinstance(stages, str):
        raise CpfleetInputError(f"stages: a collection of stage names, not the string {stages!r}")
    unknown_stages = sorted(set(stages) - set(SEARCH_STAGES))
    if unknown_stages:
        raise CpfleetInputError(
            f"stages: unknown stage {unknown_stages[0]!r}; "
            f"expected some of {', '.join(SEARCH_STAGES)}"
        )
    check_energy_options(energy_model, energy_margin)
    if not ceiling and not deterministic:
        raise CpfleetInputError(
            "ceiling=False needs deterministic=True: without a ceiling the budgets "
            "must be counts of work"
        )
    given: object = mission
    mission = as_mission(given)
    if current is not None:
        from cpfleet.currents import current_aware_mission

        mission = current_aware_mission(mission, current)
        problem = None  # the user's file holds still-water distances
    from cpfleet.resources import domain_path

    domain_file = Path(domain) if domain is not None else domain_path()
    flavour = domain_flavour(domain_file)
    budget = Budget(
        time_limit, request=active_request() or StopRequest(), started=started, ceiling=ceiling
    )
    elapsed = budget.elapsed
    # search stages stop at the ceiling less the finishing reserve (refined below)
    reserve = _finish_reserve(mission, time_limit, check)
    budget.keep(reserve)
    # the stages' seconds as planned, fixed by the limit and the mission alone:
    # the work counts of the improvement stage and of deterministic CP-SAT
    # follow from them, never from how fast the machine is right now
    planned = max(0.0, time_limit - reserve)
    prepared = _prepare_check(mission, domain_file, flavour, problem) if check else None

    instance = compile_instance(mission, energy_model, energy_margin)
    goals = len(mission.goals)
    base: dict[str, Any] = {
        "mission": mission.name,
        "planned_mission": mission,
        "mode": mode,
        "goals": goals,
        "domain_name": _domain_name(domain_file),
        "visits": visits_of(instance),
        "parameters": {
            "mode": mode,
            "time_limit": time_limit,
            "seed": seed,
            "workers": workers,
            "deterministic": deterministic,
            "domain_file": str(domain) if domain is not None else None,
            "problem_file": str(problem) if problem is not None else None,
            "check": check,
            "energy_model": energy_model,
            "energy_margin": energy_margin,
            "current": None if current is None else str(current),
            "stages": list(stages),
            "ceiling": ceiling,
        },
    }
    diagnosis = diagnose(instance)
    if diagnosis.infeasible:
        return Result(
            status=Status.INFEASIBLE,
            reason=diagnosis.reason,
            findings=diagnosis.findings,
            solve_seconds=elapsed(),
            **base,
        )

    allocation = allocate(instance, seed=seed)
    trace: list[TracePoint] = []
    best_objective = math.inf
    best_bound = 0.0

    def report(phase: str, objective: float | None, new_bound: float | None) -> None:
        nonlocal best_objective, best_bound
        changed = False
        if objective is not None and objective < best_objective:
            best_objective = objective
            changed = True
        if new_bound is not None and new_bound > best_bound:
            best_bound = new_bound
            changed = True
        if changed:
            trace.append(TracePoint(elapsed(), best_objective, best_bound))
            if progress is not None:
                progress(ProgressEvent(phase, elapsed(), best_objective, best_bound))

    reasons: list[str] = []
    candidates: list[tuple[Fraction, str, Schedule, Export]] = []
    first_solution: float | None = None
    heuristic_schedule: Schedule | None = None
    # the stages the ceiling cut short or kept from running: their results
    # depend on the machine's speed and load (none are reported after a
    # signal's stop, which makes the result interrupted: _clock_cuts)
    cuts: list[str] = []

    heuristic_left = budget.until(budget.share(_HEURISTIC_SHARE))
    found = _heuristic_candidates(instance, allocation.groups, hint, heuristic_left, reasons, cuts)
    relaxation_limit = min(RELAXATION_SHARE * _RELAXATION_BASE * planned, RELAXATION_MAX)
    # the routing relaxation's bounds computed so far, by the groups allowed
    relaxations: dict[tuple[tuple[str, frozenset[int]], ...], RelaxationBound | None] = {}

    def relax(groups: Mapping[str, Collection[int]]) -> RelaxationBound | None:
        key = tuple(sorted(_as_sets(groups).items()))
        if key not in relaxations:
            before = budget.request.cuts
            relaxations[key] = allowed_relaxation(
                instance, groups, time_limit=relaxation_limit, seed=seed, workers=workers
            )
            if budget.request.cuts > before:
                cuts.append("bound")
        return relaxations[key]

    # the first allocation's constructed plan: the search across the AUVs
    # starts its even chains from it (see below)
    first_construct = min(found, key=lambda c: c.makespan).schedule if found else None
    if found:
        first_solution = elapsed()
    # further allocations (the runs to the transmission centre in the
    # workload estimate, the mission's regions): one replaces the best so far
    # only when it is better at both ends, a shorter constructed plan and a
    # lower bound within its assignment (either alone misleads, see
    # _further_allocations)
    if found and "bound" in stages:
        if heuristic_left() > 0 and not stop_requested():
            found = _further_allocations(
                instance, seed, allocation, found, heuristic_left, relax, cuts
            )
        else:
            cuts.append("heuristic")
    if found:
        candidates.extend((c.makespan, "heuristic", c.schedule, c.export) for c in found)
        best_found = min(found, key=lambda c: c.makespan)
        heuristic_schedule = best_found.schedule
        moved = {
            a.name: tuple(sorted(best_found.assignment.get(a.name, ()))) for a in instance.auvs
        }
        if moved != {
            a.name: tuple(sorted(allocation.groups.get(a.name, ()))) for a in instance.auvs
        }:
            # The heuristic moved groups (to fit energy or storage, or from a
            # hint): CP-SAT's ga mode, the bound and the reported allocation
            # follow the schedule's assignment, so the plan stays within them.
            allocation = Allocation(groups=moved, unassigned=allocation.unassigned)
    if mode == "ga":
        allowed: dict[str, tuple[int, ...]] = allocation.allowed()
    else:
        allowed = {
            a.name: tuple(g.index for g in instance.groups if instance.option(a.name, g.index))
            for a in instance.auvs
        }
    bound = simple_lower_bound(instance, allowed)
    best_bound = float(bound)
    best_heuristic = min((c[0] for c in candidates), default=None)
    report(
        "heuristic",
        float(best_heuristic) if best_heuristic is not None else None,
        float(bound),
    )

    # bound: the routing relaxation, a deterministic search, before the
    # improvement stage so that its target is the stronger bound
    relaxation = None
    if "bound" in stages and stop_requested() and instance.group_count:
        cuts.append("bound")
    elif "bound" in stages and instance.group_count:
        relaxation = relax(allowed)
        if relaxation is not None and relaxation.makespan > bound:
            bound = relaxation.makespan
            report("bound", None, float(bound))

    # improve: adaptive large-neighbourhood search over the routes, a fixed
    # amount of work (reproducible), stopped early only at the deadline.
    # In joint mode a search within the goal allocation comes first, from
    # ga mode's start, in a smaller share than ga mode's; then one across the
    # AUVs in the larger share (its odd chains from the best plan so far, its
    # even ones from the first allocation's constructed plan: _search_start),
    # unless no group may move (one AUV): it would repeat the first, which
    # then has ga mode's share, and the polish and CP-SAT keep ga mode's.
    searched = 0.0  # the shares of the planned seconds the searches were given
    # CP-SAT's route model has no pure navigations nor fills: its optimum,
    # bound and infeasibility hold under the domain only when they cannot help
    beyond_cp = navigation_gain(instance) or fill_gain(instance)
    if "improve" in stages and heuristic_schedule is not None and stop_requested():
        cuts.append("improve")
    elif "improve" in stages and heuristic_schedule is not None:
        # (allowed groups, share of the planned seconds, polish)
        searches = [(allowed, _IMPROVE_SHARE, False)]
        across_search = False  # joint mode's search across the AUVs after the one within
        if mode != "ga":
            within = allocation.allowed()
            searches = [(within, _IMPROVE_SHARE, False)]
            if _as_sets(within) != _as_sets(allowed):
                across_search = True
                searches = [(within, _JOINT_WITHIN_SHARE, False),
                            (allowed, _JOINT_IMPROVE_SHARE, False)]  # fmt: skip
        # polish: the relocation descent from the best plan of the searches
        # (with one search, ga mode's share, so that joint mode repeats ga's)
        polish_share = _JOINT_POLISH_SHARE if across_search else _POLISH_SHARE
        if beyond_cp is not None:
            # CP-SAT can only add plans: the polish has most of its share
            taken = sum(share for _, share, _ in searches)
            polish_share = max(polish_share, 1.0 - taken - _UNPROVEN_CP_SAT_SHARE)
        searches.append((allowed, polish_share, True))
        start_schedule = heuristic_schedule
        best_alns: Fraction | None = None
        for index, (search_allowed, share, polish) in enumerate(searches):
            work = improve_work(share * planned)
            if work > 0 and stop_requested():
                cuts.append("improve")
            if stop_requested() or work <= 0:
                break
            searched += share
            # under the ceiling, a search whose work outlasts the clock (a
            # slow or busy machine, or stages before it that took long) stops
            # where the later searches' work is expected to need the rest, so
            # that they still run; idle, its work ends first
            later = sum(later_share for _, later_share, _ in searches[index + 1 :])
            expected = later * planned * _IMPROVE_EXPECTED_RATE
            stage_left = budget.until(max(0.0, budget.search_left() - expected))

            def search_over(left: Callable[[], float] = stage_left) -> bool:
                return stop_requested() or left() <= 0

            try:
                improved = improve_schedule(
                    instance,
                    _search_start(
                        polish, index, heuristic_schedule, start_schedule, first_construct
                    ),
                    # the search across the AUVs: odd chains from the best plan
                    odd_start=heuristic_schedule if index > 0 and not polish else None,
                    allowed=search_allowed,
                    seed=seed,
                    iterations=_IMPROVE_MAX_ITERATIONS,
                    # a polish's descent is chain 0; the other chains search
                    workers=workers if work >= _CHAIN_MIN_WORK else 1,
                    should_stop=search_over,
                    params=ImproveParameters(
                        patience=_IMPROVE_PATIENCE,
                        target=float(bound),
                        max_work=work,
                        descent_share=1.0 if polish else 0.0,
                        # with a search across the AUVs only the polish hands
                        # the send over: the search across would start from a
                        # plan whose send it keeps on the AUV it was handed to
                        # (measured on the demo: 5 533.0 -> 5 785.6 s)
                        hand_send=polish or not across_search,
                    ),
                    progress=lambda _it, makespan: report("improve", float(makespan), None),
                )
            except ScheduleError as exc:  # pragma: no cover - the start schedule exports
                reasons.append(f"improvement stage failed: {exc}")
                continue
            reasons.extend(improved.failures)
            if improved.stopped:
                cuts.append("improve")
            if improved.makespan < improved.start_makespan:
                candidate = _complete(instance, improved.schedule)
                if candidate is not None:
                    candidates.append((candidate.makespan, "alns", candidate.schedule,
                                       candidate.export))  # fmt: skip
                    if best_alns is None or candidate.makespan < best_alns:
                        best_alns = candidate.makespan
                        heuristic_schedule = candidate.schedule
                    report("improve", float(candidate.makespan), None)

    cp_status: str | None = None
    cp_bound = Fraction(0)
    # Export and check of the final plan follow CP-SAT; keep time for them so
    # the whole solve stays within ``time_limit`` (less once the check's
    # problem is parsed).
    budget.keep(_finish_reserve(mission, time_limit, prepared is not None and not prepared.done()))
    remaining = budget.search_left()
    cp_limit = remaining
    if deterministic:
        # CP-SAT's work, not its seconds: a fixed share of the limit at a fixed
        # rate, so that the run does the same work on any machine (what the
        # improvement searches did not use: all of it without a first plan)
        cp_limit = _DETERMINISTIC_TIME_PER_SECOND * (1 - searched) * planned
    live = [0]
    cp_start = elapsed()
    outcome: Any = None
    cut_before = budget.request.cuts
    if "cp-sat" in stages and remaining <= 0.05:
        cuts.append("cp-sat")
    if "cp-sat" in stages and remaining > 0.05:

        def on_progress(event: ProgressEvent) -> None:
            live[0] += 1
            objective = event.objective if math.isfinite(event.objective) else None
            report("cp-sat", objective, event.bound if beyond_cp is None else None)

        try:
            outcome = solve_cp(
                instance,
                allowed=allowed,
                hint=heuristic_schedule,
                time_limit=cp_limit,
                relaxation_limit=relaxation_limit,
                relaxation=relaxation,
                seed=seed,
                workers=workers,
                deterministic=deterministic,
                progress=on_progress,
            )
        except Exception as exc:  # a model failure must not lose the heuristic's plan
            outcome = None
            reasons.append(f"CP-SAT failed ({type(exc).__name__}: {exc})")
    if budget.request.cuts > cut_before:
        cuts.append("cp-sat")
    if outcome is not None:
        cp_status = str(outcome.status)
        cp_bound = Fraction(outcome.lower_bound) if outcome.lower_bound is not None else Fraction(0)
        if outcome.schedule is not None:
            try:
                exported = export_schedule(instance, outcome.schedule)
                problems = coverage_problems(instance, outcome.schedule)
                if problems:
                    raise ScheduleError("; ".join(problems))
                candidates.append((exported.makespan, "cp-sat", outcome.schedule, exported))
                if first_solution is None:
                    first = getattr(outcome, "first_solution_seconds", None)
                    first_solution = elapsed() if first is None else float(first)
            except ScheduleError as exc:
                reasons.append(f"the CP-SAT schedule cannot be exported: {exc}")
        elif outcome.infeasibility_reason:
            navigations = (
                0 if heuristic_schedule is None else heuristic_schedule.count(StepKind.NAVIGATE)
            )
            if navigations:
                reasons.append(
                    f"CP-SAT's route model has no pure navigations, and the plan needs "
                    f"{navigations}: {outcome.infeasibility_reason}"
                )
            else:
                reasons.append(str(outcome.infeasibility_reason))
        if not live[0]:
            for point in outcome.trace:
                point_bound = point.bound if beyond_cp is None else 0.0
                if point.objective < best_objective or point_bound > best_bound:
                    best_objective = min(best_objective, point.objective)
                    best_bound = max(best_bound, point_bound)
                    trace.append(TracePoint(cp_start + point.seconds, best_objective, best_bound))

    if beyond_cp is None:
        bound = max(bound, cp_bound)
    candidates.sort(key=lambda c: (c[0], _SOLVER_RANK[c[1]]))
    if not candidates:
        if cp_status == "infeasible":
            status = Status.INFEASIBLE if mode == "joint" and beyond_cp is None else Status.UNKNOWN
            if mode == "joint" and beyond_cp is not None:
                reasons.insert(
                    0,
                    "no plan in cpfleet's route model, infeasibility not proven: pure "
                    "navigations or fills, which CP-SAT's model has not, may give one "
                    f"({beyond_cp})",
                )
            if mode == "ga":
                left = budget.limit_left()
                if len(mission.auvs) > 1 and left >= _FALLBACK_MIN_SECONDS:
                    fallback = _joint_fallback(
                        solve,
                        mission,
                        left,
                        elapsed(),
                        seed=seed,
                        workers=workers,
                        deterministic=deterministic,
                        progress=progress,
                        domain=domain,
                        problem=problem,
                        check=check,
                        hint=hint,
                        energy_model=energy_model,
                        energy_margin=energy_margin,
                        ceiling=ceiling,
                    )
                    # the parameters as asked (the result's mode says joint)
                    return dataclasses.replace(fallback, parameters=base["parameters"])
                advice = ""
                if len(mission.auvs) > 1:
                    advice = (
                        f" (too little time left to fall back to joint mode by itself: "
                        f"{max(left, 0.0):.1f} s; try mode='joint')"
                    )
                reasons.insert(
                    0, f"cpfleet's route model has no plan within the goal allocation{advice}"
                )
        else:
            status = Status.UNKNOWN
        open_findings = [f for f in diagnosis.findings if not f.definite]
        if open_findings:
            # stranded in cpfleet's route model, not under the domain: a plan
            # that begins with pure navigations may exist, so nothing is proven
            status = Status.UNKNOWN
            causes = list(dict.fromkeys(f.cause or f.message for f in open_findings))
            shown = "; ".join(causes[:3]) + (
                f" (and {len(causes) - 3} more)" if len(causes) > 3 else ""
            )
            reasons.insert(
                0, f"no plan in cpfleet's route model, infeasibility not proven: {shown}"
            )
        return Result(
            status=status,
            allocation=allocation,
            lower_bound=bound,
            solve_seconds=elapsed(),
            trace=tuple(trace),
            reason="; ".join(reasons) or None,
            findings=diagnosis.findings,
            clock_cuts=_clock_cuts(cuts, budget),
            **base,
        )

    makespan, solver, schedule, exported = candidates[0]
    plan = exported.plan
    status = Status.FEASIBLE
    cp_best = min((c[0] for c in candidates if c[1] == "cp-sat"), default=None)
    if cp_status == "optimal" and cp_best is not None and cp_best >= makespan:
        if beyond_cp is None:
            status = Status.OPTIMAL
        elif makespan > bound and cp_best == makespan:
            reasons.append(
                "CP-SAT proved the plan optimal among plans without pure navigations and "
                f"fills; not proven under the domain, where they may help ({beyond_cp})"
            )
        elif makespan > bound:
            reasons.append(
                f"CP-SAT proved {float(cp_best):.3f} s optimal among plans without pure "
                "navigations and fills; the plan is shorter, and not proven optimal under "
                f"the domain ({beyond_cp})"
            )
    if makespan <= bound:
        status = Status.OPTIMAL
    report("export", float(makespan), float(bound))
    energy = {
        a.name: evaluate_route(instance, a.name, schedule.routes.get(a.name, ())).energy_used
        for a in instance.auvs
    }
    plan_valid: bool | None = None
    check_report: str | None = None
    if prepared is not None:
        try:
            checked_domain, checked_problem, what = prepared.result()
            base["checked_problem"] = what
            plan_valid, check_report = _check(checked_domain, checked_problem, plan)
            if plan_valid:  # the durations of a valid plan have values
                try:
                    base["exact_plan"] = exact_durations(plan, checked_domain, checked_problem)
                except ExactDurationError as exc:  # a duration reading a changing fluent
                    reasons.append(f"no exact plan: {exc}")
        except CpfleetInputError as exc:
            plan_valid, check_report = None, None
            reasons.append(f"plan not checked: {exc}")
    timed = exported.timed_schedule(schedule)
    followed = {a.name: tuple(sorted(schedule.allocation().get(a.name, []))) for a in instance.auvs}
    if followed != {a.name: tuple(allocation.groups.get(a.name, ())) for a in instance.auvs}:
        allocation = Allocation(groups=followed, unassigned=allocation.unassigned)
    return Result(
        status=status,
        solver=solver,
        plan=plan,
        schedule=timed,
        allocation=allocation,
        lower_bound=bound,
        solve_seconds=elapsed(),
        first_solution_seconds=first_solution,
        trace=tuple(trace),
        energy_used=energy,
        total_distance_exact=plan.total_distance(mission),
        plan_valid=plan_valid,
        check_report=check_report,
        reason="; ".join(reasons) or None,
        clock_cuts=_clock_cuts(cuts, budget),
        **base,
    )
