"""Running CP-SAT on the mission model: hints, two phases, progress, outcome.

:func:`solve_cp` is the planner core's entry point.  It

1. checks what can be decided without search (visit groups nobody may
   perform, a data goal no AUV can serve, visits unreachable even with a full
   battery), reporting those missions infeasible with the reason;
2. bounds the makespan from below with the routing relaxation
   (:mod:`~cpfleet.solvers.ortools.relaxation`: travel, forced transmissions
   and refuels, per AUV and for the fleet); the bound is the model's makespan
   floor and is reported whenever CP-SAT's own bound is lower;
3. improves the hint: each AUV's storage-aware relaxed order
   (:mod:`~cpfleet.solvers.ortools.ordering`) is completed by the
   constructive heuristic, and the result (or its routes mixed with the
   hint's) replaces the hint when its exported makespan is smaller;
4. derives the copy counts (:func:`~cpfleet.solvers.ortools.bounds.copy_counts`),
   builds the graphs and the model;
5. with several AUVs, solves each AUV's subproblem
   (:mod:`~cpfleet.solvers.ortools.decomposition`): with a fixed allocation
   the largest subproblem bound is a lower bound of the whole mission; when
   CP-SAT assigns the groups, the subproblems follow the hint's allocation
   and only improve the hint; the subproblems' routes side by side replace
   the hint when they are better;
6. turns the hint into a complete assignment of every variable
   (:mod:`~cpfleet.solvers.ortools.assignment`) and uses its makespan as the
   horizon when it is feasible in the model;
7. minimises the makespan, then, with the remaining time, the total distance
   at that makespan (:mod:`~cpfleet.solvers.ortools.objective`);
8. decodes the schedule, and reports a lower bound valid for the exact times.

Time budget: the relaxation's bound 5 % of the limit (at most 2 s), the
relaxed orders 15 %, the subproblems 40 % of what is left with a fixed
allocation (20 % when CP-SAT assigns the groups), the makespan phase 85 % of
the rest unless it finishes earlier, the distance phase what is left.

Determinism
-----------
With ``deterministic=True`` CP-SAT runs one worker and the time limit is
counted in CP-SAT's *deterministic* time, so two runs with the same seed give
the same schedule; a wall-clock backstop of ten times the limit guards
against a stalled search, and the solve's deadline caps it (see
:func:`~cpfleet.solvers.ortools.cpsat.new_solver` for why the interleaved
multi-worker search is not used).
"""

from __future__ import annotations

import itertools
import math
import threading
import time
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Literal

from ortools.sat.python import cp_model

from cpfleet.planning.export import Export, ScheduleError, export_schedule
from cpfleet.planning.heuristic import HeuristicError, construct_schedule
from cpfleet.planning.instance import ENERGY_MARGIN, PlanningInstance
from cpfleet.planning.routes import coverage_problems
from cpfleet.planning.schedule import Schedule
from cpfleet.result import ProgressEvent, TracePoint
from cpfleet.solvers.ortools.assignment import (
    Assignment,
    Visit,
    assign_schedule,
    decode_solution,
    hint_pairs,
)
from cpfleet.solvers.ortools.bounds import (
    CopyCounts,
    copy_counts,
    rounding_error,
    serial_horizon,
)
from cpfleet.solvers.ortools.constraints import GATED_FAMILIES
from cpfleet.solvers.ortools.cpsat import new_solver, run_solver
from cpfleet.solvers.ortools.decomposition import (
    combined_schedule,
    run,
    solve_subproblems,
    used_time,
)
from cpfleet.solvers.ortools.model import BuiltModel, CpModelBuilder
from cpfleet.solvers.ortools.network import (
    TICKS_PER_SECOND,
    Network,
    build_network,
)
from cpfleet.solvers.ortools.objective import minimise_distance
from cpfleet.solvers.ortools.ordering import relaxed_orders
from cpfleet.solvers.ortools.relaxation import RelaxationBound, relaxation_bound
from cpfleet.stopping import stop_requested
from cpfleet.vocabulary import to_fraction

__all__ = [
    "CpOutcome",
    "CpStatus",
    "ProgressEvent",
    "TracePoint",
    "allowed_relaxation",
    "build_model",
    "check_hint",
    "solve_cp",
]

CpStatus = Literal["optimal", "feasible", "infeasible", "unknown"]

#: Share of the time limit given to the per-AUV subproblems (several AUVs only),
#: with a fixed allocation and when CP-SAT chooses who does what.
DECOMPOSITION_SHARE = 0.4
DECOMPOSITION_SHARE_JOINT = 0.2

#: Share of the remaining time given to the makespan phase when it does not finish.
MAKESPAN_SHARE = 0.85

#: Share of the time limit (and most seconds) for the routing relaxation's bound,
#: in deterministic seconds: the plain walks first, the walks that keep the
#: stores in what the plain ones leave, the walks with refuels on their legs in
#: what is left then (``benchmarks/bounds.py``).
RELAXATION_SHARE = 0.1
RELAXATION_MAX = 3.0

#: Seconds building the network and the CP-SAT model takes per estimated arc
#: (measured on a 2-core machine: 8.5 s for about 111 000 estimated arcs).
BUILD_SECONDS_PER_ARC = 7.5e-5

#: CP-SAT is skipped when building its model would take more than this share
#: of the time left (the hint is then the answer).
BUILD_MAX_SHARE = 0.5


#: Share of the time limit for the storage-aware relaxed orders (hint improvement).
ORDERING_SHARE = 0.15


def estimated_arcs(allowed: Mapping[str, Collection[int]], counts: CopyCounts) -> int:
    """Arcs of the model before pruning: ``sum_a (1 + |G_a| + K_a + T_a)^2 + (1 + K)^2``.

    ``G_a`` the groups AUV ``a`` may perform, ``K_a`` its dock copies, ``T_a`` its
    TC copies and ``K`` all dock copies (the ASV's graph).
    """
    total = 0
    asv = 0
    for a, groups in allowed.items():
        k = sum(counts.docks.get(a, {}).values())
        n = 1 + len(groups) + k + counts.tcs.get(a, 0)
        total += n * n
        asv += k
    return total + (1 + asv) ** 2


def _point(seconds: float, objective: Fraction | None, bound: Fraction) -> TracePoint:
    """A trace point of the search (:class:`cpfleet.result.TracePoint`, seconds as floats)."""
    return TracePoint(seconds, math.inf if objective is None else float(objective), float(bound))


@dataclass(frozen=True)
class CpOutcome:
    """What CP-SAT made of a mission.

    Attributes
    ----------
    status
        ``"optimal"`` (makespan proven optimal within the model), ``"feasible"``,
        ``"infeasible"`` or ``"unknown"`` (no solution within the time limit).
    schedule
        Steps per AUV in route order with planned starts (seconds), or ``None``.
    objective_makespan
        The model's makespan of the schedule (seconds; the exported plan,
        with exact durations, is never longer).
    total_distance
        The schedule's travelled distance (AUV navigations and refuelling
        legs, exploration circles, ASV navigations).
    lower_bound
        A lower bound on the makespan of every schedule within the model's
        copy counts, valid for exact and exported times (tick rounding
        subtracted).
    trace
        Best makespan and bound over time.
    first_solution_seconds
        Seconds to the first solution, ``None`` without one.
    solve_seconds
        Total seconds spent.
    infeasibility_reason
        Why the mission is infeasible (or why no solution was found).
    hint_used
        Whether a hint was given to CP-SAT.
    hint_feasible
        Whether the hint satisfied every rule of the model (``None``: no hint).
    notes
        Remarks: capped copy counts, hint problems, phase-2 result.
    """

    status: CpStatus
    schedule: Schedule | None
    objective_makespan: Fraction | None
    total_distance: Fraction | None
    lower_bound: Fraction
    trace: list[TracePoint] = field(default_factory=list)
    first_solution_seconds: float | None = None
    solve_seconds: float = 0.0
    infeasibility_reason: str | None = None
    hint_used: bool = False
    hint_feasible: bool | None = None
    notes: tuple[str, ...] = ()

    @property
    def gap(self) -> float | None:
        if self.objective_makespan is None or self.objective_makespan <= 0:
            return None
        return float((self.objective_makespan - self.lower_bound) / self.objective_makespan)


# ---------------------------------------------------------------------------
# pre-checks
# ---------------------------------------------------------------------------


def _clean_allowed(
    instance: PlanningInstance, allowed: Mapping[str, Collection[int]]
) -> tuple[dict[str, list[int]], str | None]:
    """Allowed groups each AUV can really perform, and a reason when the mission is infeasible."""
    names = {a.name for a in instance.auvs}
    unknown = sorted(set(allowed) - names)
    if unknown:
        raise ValueError(f"allowed names unknown AUV {unknown[0]!r}")
    if instance.unassignable:
        group, why = instance.unassignable[0]
        return {}, f"no AUV can perform visit group {group.index} ({group.name}): {why}"
    clean: dict[str, list[int]] = {}
    dropped: dict[int, list[str]] = {}
    for vehicle in instance.auvs:
        a = vehicle.name
        keep: list[int] = []
        for g in sorted(set(allowed.get(a, ()))):
            if not 0 <= g < instance.group_count:
                raise ValueError(f"allowed names unknown visit group {g} for {a}")
            option = instance.option(a, g)
            if option is None:
                dropped.setdefault(g, []).append(f"{a} cannot perform it")
                continue
            if option.energy_required + ENERGY_MARGIN > to_fraction(vehicle.energy_capacity):
                dropped.setdefault(g, []).append(f"{a}'s battery is too small for it")
                continue
            if (
                option.image_units > vehicle.image_capacity
                or option.sample_units > vehicle.sample_capacity
            ):
                dropped.setdefault(g, []).append(f"{a}'s stores are too small for it")
                continue
            keep.append(g)
        clean[a] = keep
    covered = {g for gs in clean.values() for g in gs}
    for group in instance.groups:
        if group.index not in covered:
            why = "; ".join(dropped.get(group.index, [])) or "it is allowed to no AUV"
            return clean, f"visit group {group.index} ({group.name}) cannot be performed: {why}"
    if instance.needs_transmission:
        able = False
        for vehicle in instance.auvs:
            if not instance.can_transmit(vehicle.name):
                continue
            opts = [instance.option(vehicle.name, g) for g in clean[vehicle.name]]
            img = vehicle.initial_image_data + sum(o.image_units for o in opts if o)
            smp = vehicle.initial_sample_data + sum(o.sample_units for o in opts if o)
            if img >= vehicle.image_capacity or smp >= vehicle.sample_capacity:
                able = True
        if not able:
            return clean, (
                "the data goal needs an AUV at the transmission centre with a full store; "
                "no AUV may act there with enough units to fill one"
            )
    return clean, None


def _structural_reason(network: Network) -> str | None:
    """A visit group no allowed AUV can reach, even with a full battery."""
    for g, members in sorted(network.groups.items()):
        if all(not network.auvs[a].incoming(i) for a, i in members):
            group = network.instance.groups[g]
            who = ", ".join(a for a, _ in members)
            return (
                f"visit group {g} ({group.name}) at {group.waypoint} cannot be reached by "
                f"{who} (no distance, no rexrov_can_act, or too little energy even with a "
                "full battery)"
            )
    return None


# ---------------------------------------------------------------------------
# search
# ---------------------------------------------------------------------------


class _Observer(cp_model.CpSolverSolutionCallback):
    """Records the trace and forwards progress events."""

    def __init__(
        self,
        t0: float,
        bound_of: Callable[[float], Fraction],
        progress: Callable[[ProgressEvent], None] | None,
        phase: int,
        trace: list[TracePoint],
    ) -> None:
        super().__init__()
        self.t0 = t0
        self.bound_of = bound_of
        self.progress = progress
        self.phase = phase
        self.trace = trace
        self.first: float | None = None
        self.best: Fraction | None = None
        self.best_bound = Fraction(0)
        self.lock = threading.Lock()

    def on_solution_callback(self) -> None:
        elapsed = time.perf_counter() - self.t0
        with self.lock:
            if self.first is None:
                self.first = elapsed
            if self.phase == 1:
                obj = Fraction(round(self.objective_value), TICKS_PER_SECOND)
                self.best = obj
                self.best_bound = max(self.best_bound, self.bound_of(self.best_objective_bound))
                self.trace.append(_point(elapsed, obj, self.best_bound))
            self._emit(elapsed)

    def on_bound(self, bound: float) -> None:
        elapsed = time.perf_counter() - self.t0
        with self.lock:
            if self.phase != 1:
                return
            self.best_bound = max(self.best_bound, self.bound_of(bound))
            self.trace.append(_point(elapsed, self.best, self.best_bound))
            self._emit(elapsed)

    def _emit(self, elapsed: float) -> None:
        if self.progress is None:
            return
        best = math.inf if self.best is None else float(self.best)
        self.progress(ProgressEvent("cp-sat", elapsed, best, float(self.best_bound)))


def build_model(
    instance: PlanningInstance,
    allowed: Mapping[str, Collection[int]],
    hint: Schedule | None = None,
    *,
    counts: CopyCounts | None = None,
    diagnose: bool = False,
) -> tuple[BuiltModel, Assignment | None]:
    """Build the model (and the hint's assignment) without solving.

    Raises
    ------
    ValueError
        When the mission fails a pre-check (the message says why).
    """
    clean, reason = _clean_allowed(instance, allowed)
    if reason is not None:
        raise ValueError(reason)
    counts = counts or copy_counts(instance, clean, hint)
    network = build_network(instance, clean, counts.docks, counts.tcs, horizon=0)
    network = replace(network, horizon=serial_horizon(network))
    assignment = assign_schedule(network, hint) if hint is not None else None
    if assignment is not None and assignment.feasible:
        network = replace(network, horizon=min(network.horizon, assignment.makespan))
    built = CpModelBuilder(network, diagnose=diagnose).build()
    return built, assignment


def check_hint(
    instance: PlanningInstance,
    allowed: Mapping[str, Collection[int]],
    hint: Schedule,
    *,
    time_limit: float = 5.0,
) -> str:
    """CP-SAT's status with every variable fixed to the hint's value.

    ``"OPTIMAL"`` (or ``"FEASIBLE"``) means the hint is complete and satisfies
    the model; ``"INFEASIBLE"`` that it breaks a constraint.
    """
    built, assignment = build_model(instance, allowed, hint)
    assert assignment is not None
    for var, value in hint_pairs(assignment, built.network, built.variables):
        built.model.add_hint(var, value)
    solver = new_solver(time_limit)
    solver.parameters.fix_variables_to_their_hinted_value = True
    return str(solver.status_name(run_solver(solver, built.model)))


def _diagnose(network: Network, budget: float, seed: int) -> str:
    """Families whose rules together make the model infeasible."""
    built = CpModelBuilder(network, diagnose=True).build()
    solver = new_solver(max(budget, 0.1), seed=seed)
    status = run_solver(solver, built.model)
    if status != cp_model.INFEASIBLE:
        return (
            "CP-SAT proved the model infeasible; the diagnosis could not single out "
            "a family of rules in the time left"
        )
    core = solver.sufficient_assumptions_for_infeasibility()
    names = {v.index: family for family, v in built.variables.gates.items()}
    families = [names[i] for i in core if i in names]
    if not families:
        return (
            "infeasible even without the battery levels, storage, inspection, data and ASV "
            "rules: no route links the visits, the steps between them being ruled out by "
            "permissions, distances or the energy a step needs even with a full battery "
            "(or by too few refuel and transmission copies)"
        )
    parts = [f"{f} ({GATED_FAMILIES[f]})" for f in sorted(families)]
    return "infeasible because of: " + "; ".join(parts)


def _total_distance(network: Network, visits: Mapping[str, list[Visit]]) -> Fraction:
    perimeter = to_fraction(network.instance.mission.constants.circle_perimeter)
    total = Fraction(0)
    for auv, seq in visits.items():
        net = network.auvs[auv]
        prev = 0
        for visit in seq:
            arc = net.arc(prev, visit.node)
            if arc is not None:
                total += arc.distance
            if net.nodes[visit.node].must_navigate_in:
                total += perimeter
            prev = visit.node
    return total


def _reorder_hint(
    instance: PlanningInstance,
    allocation: Mapping[str, Collection[int]],
    hint: Schedule,
    budget: float,
    seed: int,
    workers: int,
    deterministic: bool,
) -> tuple[Schedule | None, float]:
    """A better schedule than ``hint`` over ``allocation``, and the deterministic time used.

    Each AUV's storage-aware relaxed order (:mod:`~cpfleet.solvers.ortools.ordering`)
    is completed by the constructive heuristic; of the hint, the new
    schedule and the two mixed route by route (each AUV keeping whichever of
    its two routes ends first), the one with the smallest exported makespan
    is returned, or ``None`` when that is the hint.
    """
    try:
        current = export_schedule(instance, hint)
    except ScheduleError:
        return None, 0.0
    ends = _route_ends(current)
    slowest = sorted(ends, key=lambda a: -ends[a])
    results = relaxed_orders(
        instance,
        {a: sorted(gs) for a, gs in allocation.items()},
        hint.routes,
        time_limit=budget,
        seed=seed,
        workers=workers,
        deterministic=deterministic,
        first=slowest[:1],
    )
    used = sum(r.deterministic_time for r in results)
    orders = {r.auv: r.order for r in results if r.order}
    if not orders:
        return None, used
    try:
        built = construct_schedule(
            instance, {a: sorted(gs) for a, gs in allocation.items()}, orders=orders
        )
        fresh = export_schedule(instance, built.schedule)
    except (HeuristicError, ScheduleError):
        return None, used
    fresh_ends = _route_ends(fresh)
    mixed = Schedule(
        {
            a: (
                built.schedule.routes.get(a, ())
                if fresh_ends.get(a, Fraction(0)) < ends.get(a, Fraction(0))
                else hint.routes.get(a, ())
            )
            for a in {*hint.routes, *built.schedule.routes}
        }
    )
    best, best_makespan = None, current.makespan
    for candidate in (built.schedule, mixed):
        if coverage_problems(instance, candidate):
            continue
        # the routes' planned starts may come from different schedules, so
        # the ASV and the channel serve in planned order or first come first served
        for order in ("auto", "dispatch"):
            try:
                exported = export_schedule(instance, candidate, order=order)
            except ScheduleError:
                continue
            if exported.makespan < best_makespan:
                best, best_makespan = exported.timed_schedule(candidate), exported.makespan
    return best, used


def _route_ends(exported: Export) -> dict[str, Fraction]:
    """When each AUV's last step ends in an exported plan."""
    ends: dict[str, Fraction] = {}
    for (auv, _), (_, end) in exported.step_times.items():
        ends[auv] = max(ends.get(auv, Fraction(0)), end)
    return ends


def _asv_distance(network: Network, order: list[int]) -> Fraction:
    if network.asv is None:
        return Fraction(0)
    dist = {(a.tail, a.head): a.distance for a in network.asv.arcs}
    chain = [0, *order]
    return sum((dist.get(pq, Fraction(0)) for pq in itertools.pairwise(chain)), Fraction(0))


def allowed_relaxation(
    instance: PlanningInstance,
    allowed: Mapping[str, Collection[int]],
    *,
    time_limit: float,
    seed: int,
    workers: int = 1,
) -> RelaxationBound | None:
    """The routing relaxation's bound for the groups :func:`solve_cp` would allow.

    ``allowed`` is cleaned as :func:`solve_cp` cleans it (groups an AUV
    cannot perform, or whose energy its battery cannot hold, are dropped);
    ``None`` when that leaves the mission infeasible.  ``time_limit`` is in
    deterministic seconds; ``workers`` pools are bounded at once (the same
    bound, sooner).
    """
    clean, reason = _clean_allowed(instance, allowed)
    if reason is not None:
        return None
    return relaxation_bound(instance, clean, time_limit=time_limit, seed=seed, workers=workers)


def solve_cp(
    instance: PlanningInstance,
    *,
    allowed: Mapping[str, Collection[int]],
    hint: Schedule | None,
    time_limit: float,
    seed: int,
    workers: int,
    deterministic: bool,
    progress: Callable[[ProgressEvent], None] | None = None,
    relaxation_limit: float | None = None,
    relaxation: RelaxationBound | None = None,
) -> CpOutcome:
    """Plan the mission with CP-SAT (see the module docstring).

    Parameters
    ----------
    instance
        The compiled mission.
    allowed
        Visit groups each AUV may perform; a group allowed to one AUV is that
        AUV's, one allowed to several is assigned by CP-SAT.
    hint
        A complete schedule to start from (e.g. the constructive heuristic's).
    time_limit
        Seconds for both phases together (deterministic seconds when
        ``deterministic``).
    seed, workers, deterministic
        CP-SAT's random seed, number of workers, and whether the run must be
        reproducible.
    progress
        Called with a :class:`ProgressEvent` on every new solution and bound.
    relaxation_limit
        Deterministic seconds for the routing relaxation's bound (always a
        deterministic search); default ``min(RELAXATION_SHARE * time_limit,
        RELAXATION_MAX)``.
    relaxation
        The routing relaxation's bound when already computed for these
        ``allowed`` groups (:func:`allowed_relaxation`); it is then not
        computed again.

    Returns
    -------
    CpOutcome
        Status, schedule, makespan, distance, bound, trace and timings.

    Raises
    ------
    ValueError
        On misuse: unknown AUVs or groups, a non-positive time limit or
        worker count.
    """
    if time_limit <= 0:
        raise ValueError(f"time_limit must be > 0, got {time_limit}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    t0 = time.perf_counter()

    def elapsed() -> float:
        return time.perf_counter() - t0

    def no_plan(
        status: Literal["infeasible", "unknown"],
        reason: str,
        bound: Fraction = Fraction(0),
        extra: Mapping[str, object] | None = None,
    ) -> CpOutcome:
        return CpOutcome(
            status,
            None,
            None,
            None,
            bound,
            first_solution_seconds=None,
            solve_seconds=elapsed(),
            infeasibility_reason=reason,
            **(extra or {}),  # type: ignore[arg-type]
        )

    def infeasible(reason: str, **extra: object) -> CpOutcome:
        return no_plan("infeasible", reason, extra=extra)

    clean, reason = _clean_allowed(instance, allowed)
    if reason is not None:
        return infeasible(reason)
    spent = 0.0  # budget used so far (deterministic seconds when deterministic)

    def wall(spent: float) -> float:
        """Budget used so far: wall-clock seconds (model building included) unless
        deterministic, where only deterministic seconds count."""
        return spent if deterministic else max(spent, time.perf_counter() - t0)

    notes: list[str] = []

    # the routing relaxation's bound (valid for every schedule of the allowed groups)
    relax = relaxation
    if relax is None:
        t_relax = time.perf_counter()
        relax = relaxation_bound(
            instance,
            clean,
            time_limit=(
                relaxation_limit
                if relaxation_limit is not None
                else min(RELAXATION_SHARE * time_limit, RELAXATION_MAX)
            ),
            seed=seed,
            workers=1 if deterministic else workers,
        )
        spent += relax.deterministic_time if deterministic else time.perf_counter() - t_relax
    relax_ticks = math.floor(relax.makespan * TICKS_PER_SECOND)

    # better visit orders from the storage-aware relaxation, completed by the heuristic
    fixed = all(
        len([a for a, gs in clean.items() if g in gs]) == 1 for g in range(instance.group_count)
    )
    if hint is not None:
        t_order = time.perf_counter()
        improved, used = _reorder_hint(
            instance,
            clean if fixed else hint.allocation(),
            hint,
            time_limit * ORDERING_SHARE,
            seed,
            workers,
            deterministic,
        )
        spent += used if deterministic else time.perf_counter() - t_order
        if improved is not None:
            hint = improved
            notes.append("hint improved by the storage-aware routing relaxation")

    if stop_requested():
        return no_plan(
            "unknown",
            "CP-SAT not started: the solve was stopped",
            relax.makespan,
            {"notes": tuple(notes)},
        )
    counts = copy_counts(instance, clean, hint)
    notes += list(counts.notes)
    arcs = estimated_arcs(clean, counts)
    build_cost = arcs * BUILD_SECONDS_PER_ARC
    left = time_limit - wall(spent)
    if build_cost > BUILD_MAX_SHARE * max(left, 0.0):
        # the model alone would eat the budget: leave the hint as the answer
        return no_plan(
            "unknown",
            f"CP-SAT skipped: building its model (about {arcs} arcs) would take about "
            f"{build_cost:.1f} s, more than the {BUILD_MAX_SHARE:.0%} of CP-SAT's "
            f"{max(left, 0.0):.1f} s left that a build may use (the rest is for the search); "
            "raise the time limit",
            relax.makespan,
            {"notes": tuple(notes)},
        )
    network = build_network(instance, clean, counts.docks, counts.tcs, horizon=0)
    network = replace(network, horizon=serial_horizon(network))
    reason = _structural_reason(network)
    if reason is not None:
        return infeasible(reason)

    # decomposition: per-AUV subproblems for a bound (fixed allocation) and a
    # better hint; when CP-SAT assigns the groups, over the hint's allocation
    working = [a for a, gs in clean.items() if gs]
    sub_bound = relax_ticks
    sub_allowed: Mapping[str, Collection[int]] | None = clean if fixed else None
    if not fixed and hint is not None:
        sub_allowed = {a: list(gs) for a, gs in hint.allocation().items()}
    if len(working) > 1 and sub_allowed is not None:
        share = DECOMPOSITION_SHARE if fixed else DECOMPOSITION_SHARE_JOINT
        lows = (
            {a: math.floor(b * TICKS_PER_SECOND) for a, b in relax.per_auv.items()} if fixed else {}
        )
        subs = solve_subproblems(
            instance,
            {a: list(gs) for a, gs in sub_allowed.items()},
            counts,
            hint,
            max(time_limit - wall(spent), 0.01) * share,
            seed,
            workers,
            deterministic,
            lows=lows,
        )
        spent += sum(r.seconds for r in subs) if not deterministic else 0.0
        if deterministic:
            spent += time_limit * share
        if fixed and instance.mission.distance_table is None:
            # one tick per ASV leg for distances rounded to 4 decimals, which
            # may break the triangle inequality by a fraction of a tick
            slack = len(network.asv.copies) if network.asv is not None else 0
            sub_bound = max(sub_bound, max(r.bound for r in subs) - slack)
        combined = combined_schedule(instance, subs, hint)
        if combined is not None:
            candidate = assign_schedule(network, combined)
            current = assign_schedule(network, hint) if hint is not None else None
            if candidate.feasible and (
                current is None or not current.feasible or candidate.makespan < current.makespan
            ):
                hint = combined
                notes.append("hint improved by the per-AUV subproblems")

    assignment = assign_schedule(network, hint) if hint is not None else None
    hint_feasible: bool | None = None
    if assignment is not None:
        hint_feasible = assignment.feasible
        if assignment.feasible:
            network = replace(network, horizon=min(network.horizon, assignment.makespan))
        else:
            notes.append("hint breaks the model's rules: " + "; ".join(assignment.problems[:3]))
    built = CpModelBuilder(network, makespan_low=sub_bound).build()
    err = rounding_error(network)
    static = built.static_bound

    def bound_of(raw: float) -> Fraction:
        ticks = max(math.ceil(raw - 1e-6), static)
        model_bound = max(Fraction(0), (Fraction(ticks) - err) / TICKS_PER_SECOND)
        return max(model_bound, relax.makespan)

    pairs = hint_pairs(assignment, network, built.variables) if assignment is not None else []
    hint_used = bool(pairs)
    trace: list[TracePoint] = []
    observer = _Observer(t0, bound_of, progress, 1, trace)
    spent = wall(spent)
    budget1 = max(time_limit - spent, 0.01) * MAKESPAN_SHARE
    solver, status = run(
        built, pairs, budget1, seed, workers, deterministic, observer, observer.on_bound
    )
    spent += used_time(solver, deterministic)
    common = {
        "trace": trace,
        "hint_used": hint_used,
        "hint_feasible": hint_feasible,
        "notes": tuple(notes),
    }

    if status == cp_model.INFEASIBLE and counts.notes:
        # capped copies may be what cuts every solution off: not a proof
        return no_plan(
            "unknown",
            "CP-SAT found its model infeasible, but the model's copy counts were capped ("
            + "; ".join(counts.notes)
            + "), so no plan was found and none is ruled out",
            extra=common,
        )
    if status == cp_model.INFEASIBLE:
        why = _diagnose(network, min(5.0, max(time_limit - spent, 0.5)), seed)
        return infeasible(why, **common)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        why = "no solution within the time limit"
        if status == cp_model.MODEL_INVALID:
            why = "CP-SAT rejected the model: " + built.model.validate()
        if counts.notes:
            why += " (copy counts were capped: " + "; ".join(counts.notes) + ")"
        lb = observer.best_bound
        if status == cp_model.UNKNOWN:
            lb = max(lb, bound_of(solver.best_objective_bound))
        if assignment is not None and assignment.feasible:
            # CP-SAT found nothing in time (e.g. presolve of a big model): the
            # hint is a solution of the model, return it rather than nothing
            hinted = {var.index: value for var, value in pairs}
            schedule, visits = decode_solution(
                network, built.variables, lambda var: hinted[var.index]
            )
            makespan = assignment.makespan
            distance = _total_distance(network, visits) + _asv_distance(
                network, assignment.asv_order
            )
            notes.append("CP-SAT found no solution in time; the hint is returned")
            lb = min(lb, Fraction(makespan, TICKS_PER_SECOND))
            trace.append(_point(elapsed(), Fraction(makespan, TICKS_PER_SECOND), lb))
            return CpOutcome(
                "feasible",
                schedule,
                Fraction(makespan, TICKS_PER_SECOND),
                distance,
                lb,
                trace=trace,
                first_solution_seconds=elapsed(),
                solve_seconds=elapsed(),
                hint_used=hint_used,
                hint_feasible=hint_feasible,
                notes=tuple(notes),
            )
        return no_plan("unknown", why, lb, common)

    optimal = status == cp_model.OPTIMAL
    makespan = int(solver.value(built.variables.makespan))
    raw_bound = float(makespan) if optimal else solver.best_objective_bound
    lower = max(bound_of(raw_bound), observer.best_bound)
    lower = min(lower, Fraction(makespan, TICKS_PER_SECOND))
    trace.append(_point(elapsed(), Fraction(makespan, TICKS_PER_SECOND), lower))
    schedule, visits = decode_solution(network, built.variables, lambda v: int(solver.value(v)))
    asv_order = _asv_order(built, solver)
    first = observer.first

    # phase 2: total distance at this makespan
    spent = wall(spent)
    remaining = time_limit - spent
    if remaining > 0.05 and not stop_requested():
        model = built.model
        all_vars = [
            model.get_int_var_from_proto_index(i) for i in range(len(model.proto.variables))
        ]
        values = [(v, int(solver.value(v))) for v in all_vars]
        minimise_distance(model, network, built.variables, makespan)
        observer2 = _Observer(t0, bound_of, progress, 2, trace)
        observer2.best = Fraction(makespan, TICKS_PER_SECOND)
        observer2.best_bound = lower
        solver2, status2 = run(built, values, remaining, seed, workers, deterministic, observer2)
        if status2 in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            schedule, visits = decode_solution(
                network, built.variables, lambda v: int(solver2.value(v))
            )
            asv_order = _asv_order(built, solver2)
            if status2 == cp_model.OPTIMAL:
                notes.append("total distance optimal at this makespan")
        else:
            notes.append("distance phase found no solution; keeping the makespan phase's")
    distance = _total_distance(network, visits) + _asv_distance(network, asv_order)
    return CpOutcome(
        "optimal" if optimal else "feasible",
        schedule,
        Fraction(makespan, TICKS_PER_SECOND),
        distance,
        lower,
        trace=trace,
        first_solution_seconds=first,
        solve_seconds=elapsed(),
        hint_used=hint_used,
        hint_feasible=hint_feasible,
        notes=tuple(notes),
    )


def _asv_order(built: BuiltModel, solver: cp_model.CpSolver) -> list[int]:
    """ASV nodes in service order."""
    asv = built.variables.asv
    if asv is None:
        return []
    succ = {t: h for (t, h), lit in asv.arcs.items() if solver.value(lit)}
    order: list[int] = []
    cur = succ.get(0, 0)
    while cur != 0 and len(order) <= len(succ):
        order.append(cur)
        cur = succ.get(cur, 0)
    return order
