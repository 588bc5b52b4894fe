"""Per-AUV subproblems: a decomposition lower bound and better hints.

With the allocation fixed (every visit group allowed to one AUV), dropping
every other AUV relaxes the mission: the ASV and the TC channel serve the
remaining AUV alone, and the data goal, which another AUV may meet, is
dropped.  Each AUV's subproblem is small enough for CP-SAT to solve, often to
optimality, and

.. math:: \\mathit{makespan}^* \\ge \\max_a \\mathit{OPT}_a

because the full solution's route of ``a`` is a solution of ``a``'s
subproblem: the ASV's path in the full solution, restricted to ``a``'s
refuels, keeps every lag (the ASV's legs obey the triangle inequality on a
Euclidean map, so going through other docks is never faster than going
directly, and the redeploy round trip is the shortest way back to a dock).
The bound is therefore only used when the mission has no explicit distance
table (which could break the triangle inequality).

The subproblems' routes also make a hint: the per-AUV optima put side by side
(timed together by :func:`~cpfleet.solvers.ortools.assignment.assign_schedule`,
the data goal's transmission kept from the original hint when needed) often
beat the constructive heuristic.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction

from ortools.sat.python import cp_model

from cpfleet.planning.instance import PlanningInstance, StepKind
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.solvers.ortools.assignment import assign_schedule, decode_solution, hint_pairs
from cpfleet.solvers.ortools.bounds import CopyCounts, serial_horizon
from cpfleet.solvers.ortools.cpsat import new_solver, run_solver
from cpfleet.solvers.ortools.model import BuiltModel, CpModelBuilder
from cpfleet.solvers.ortools.network import build_network
from cpfleet.solvers.ortools.variables import IntVar

__all__ = ["SubResult", "run", "solve_subproblems"]


#: Constraint count above which presolve skips probing (it dominates on big models).
LARGE_MODEL = 15_000


def run(
    built: BuiltModel,
    pairs: Sequence[tuple[IntVar, int]],
    budget: float,
    seed: int,
    workers: int,
    deterministic: bool,
    callback: cp_model.CpSolverSolutionCallback | None = None,
    on_bound: Callable[[float], None] | None = None,
) -> tuple[cp_model.CpSolver, int]:
    """Solve ``built`` with hints ``pairs``; returns the solver and CP-SAT's status."""
    model = built.model
    model.clear_hints()  # type: ignore[no-untyped-call]
    for var, value in pairs:
        model.add_hint(var, value)
    solver = new_solver(budget, seed=seed, workers=workers, deterministic=deterministic)
    if len(model.proto.constraints) > LARGE_MODEL:
        # measured: probing in presolve took 20 of 30 s on a 44k-constraint model
        solver.parameters.cp_model_probing_level = 0
    if on_bound is not None:
        solver.best_bound_callback = on_bound
    status = run_solver(solver, model, callback)
    return solver, int(status)


def used_time(solver: cp_model.CpSolver, deterministic: bool) -> float:
    return float(solver.deterministic_time if deterministic else solver.wall_time)


def _reader(solver: cp_model.CpSolver) -> Callable[[IntVar], int]:
    def value(var: IntVar) -> int:
        return int(solver.value(var))

    return value


@dataclass(frozen=True)
class SubResult:
    """One AUV's subproblem: its best route, the makespan and the proven bound (ticks)."""

    auv: str
    route: tuple[Step, ...] | None
    makespan: int | None
    bound: int
    optimal: bool
    seconds: float


def solve_subproblems(
    instance: PlanningInstance,
    allowed: Mapping[str, Sequence[int]],
    counts: CopyCounts,
    hint: Schedule | None,
    budget: float,
    seed: int,
    workers: int,
    deterministic: bool,
    lows: Mapping[str, int] | None = None,
) -> list[SubResult]:
    """Solve each working AUV's subproblem with ``budget`` seconds in total.

    The AUV ending last in the hint goes first with half the budget (with
    more than two AUVs), then each gets an equal share of what is left; a
    subproblem solved early leaves its time to the next ones.  ``lows`` are
    known lower bounds (ticks) on the AUVs' subproblems, e.g. the routing
    relaxation's (:mod:`~cpfleet.solvers.ortools.relaxation`).
    """
    working = [a for a, gs in allowed.items() if gs]
    if hint is not None:
        # the AUV that ends last in the hint is the likeliest bottleneck: first
        ends = {
            a: max((s.start or Fraction(0) for s in hint.routes.get(a, ())), default=Fraction(0))
            for a in working
        }
        working.sort(key=lambda a: -ends[a])
    results: list[SubResult] = []
    left = budget
    for k, auv in enumerate(working):
        share = left / 2 if k == 0 and len(working) > 2 else left / (len(working) - k)
        t0 = time.perf_counter()
        network = build_network(
            instance,
            {a: (list(gs) if a == auv else []) for a, gs in allowed.items()},
            {auv: counts.docks.get(auv, {})},
            {auv: counts.tcs.get(auv, 0)},
            horizon=0,
        )
        network = replace(network, needs_transmission=False)
        network = replace(network, horizon=serial_horizon(network))
        pairs: list[tuple[IntVar, int]] = []
        assignment = None
        if hint is not None:
            own = Schedule(
                {a: (tuple(hint.routes.get(a, ())) if a == auv else ()) for a in allowed}
            )
            assignment = assign_schedule(network, own)
            if assignment.feasible:
                network = replace(network, horizon=min(network.horizon, assignment.makespan))
        low = (lows or {}).get(auv, 0)
        if assignment is not None and assignment.feasible:
            low = min(low, assignment.makespan)
        built = CpModelBuilder(network, makespan_low=low).build()
        if assignment is not None:
            pairs = hint_pairs(assignment, network, built.variables)
        solver, status = run(built, pairs, share, seed, workers, deterministic)
        spent = used_time(solver, deterministic)
        left = max(0.0, left - spent)
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            schedule, _ = decode_solution(network, built.variables, _reader(solver))
            makespan = int(solver.value(built.variables.makespan))
            bound = makespan if status == cp_model.OPTIMAL else int(solver.best_objective_bound)
            results.append(
                SubResult(
                    auv,
                    schedule.routes[auv],
                    makespan,
                    max(bound, built.static_bound),
                    status == cp_model.OPTIMAL,
                    time.perf_counter() - t0,
                )
            )
        else:
            bound = built.static_bound
            if status == cp_model.UNKNOWN:
                bound = max(bound, int(solver.best_objective_bound))
            results.append(SubResult(auv, None, None, bound, False, time.perf_counter() - t0))
    return results


def combined_schedule(
    instance: PlanningInstance, results: Sequence[SubResult], hint: Schedule | None
) -> Schedule | None:
    """The subproblems' routes side by side (the hint's route for AUVs without one).

    When the mission has a data goal and no route transmits, the routes of the
    hint that transmit replace the subproblems' routes of those AUVs.
    """
    routes: dict[str, tuple[Step, ...]] = {a.name: () for a in instance.auvs}
    if hint is not None:
        routes.update({a: tuple(r) for a, r in hint.routes.items()})
    improved = False
    for r in results:
        if r.route is not None:
            routes[r.auv] = r.route
            improved = True
    if not improved:
        return None

    def transmits(route: Sequence[Step]) -> bool:
        return any(s.kind is StepKind.TRANSMIT for s in route)

    if instance.needs_transmission and not any(transmits(r) for r in routes.values()):
        if hint is None:
            return None
        for a, steps in hint.routes.items():
            if transmits(steps):
                routes[a] = tuple(steps)
                break
        else:
            return None
    return Schedule(routes)
