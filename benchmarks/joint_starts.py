"""Where ``joint`` mode's gap lies on the paper cells: the plans, from another start.

For each paper cell with several AUVs (``--problems``, ``--robots``; the
domain's energy model), the script runs the same improvement searches from
two allocations and prints where each ends:

* **first**: the pipeline's first allocation (k-means, :func:`allocate`), its
  constructed plan, the search within it, then the search across the AUVs
  from that search's plan;
* **balanced**: the allocation of the min-max zone-walk model in
  ``_balance.py`` (CP-SAT, ``--model-time`` deterministic seconds, one
  worker, hinted at the first allocation), then the same two searches.

Each search is :func:`improve_schedule` with ``--iterations`` iterations,
one chain, seed ``--seed``, so every figure is reproducible on any machine.
The columns give the model's estimate of both allocations (its makespan
with the groups fixed, and its own optimum), the constructed and the
searched makespans, and the ``joint`` bound of the routing relaxation
(every group open to every AUV, 1.4 deterministic seconds as a 30 s solve
has).  Every searched plan is exported and checked by cpfleet's checker.

With ``--missions FILE ...`` (``.json`` or ``.pddl``, e.g. from ``cpfleet
generate``) it runs those missions instead of the paper cells; a mission
whose model would hold more than ``--most-choices`` zone walks is skipped
(``2^zones`` zone sets times the runs, per AUV).

    python benchmarks/joint_starts.py [--problems 1 2 ...] [--robots 2 3]
                                      [--iterations 3000] [--model-time 2]
    python benchmarks/joint_starts.py --missions F ... [--most-choices 40000]
"""

from __future__ import annotations

import argparse
from fractions import Fraction
from pathlib import Path

from _balance import allocation_estimate, balanced_allocation, model_size
from _machine import describe

from cpfleet.checker import check_plan
from cpfleet.loading import load_mission
from cpfleet.mission import Mission
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import export_schedule
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.improve import improve_schedule
from cpfleet.planning.instance import PlanningInstance, compile_instance
from cpfleet.planning.schedule import Schedule
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset
from cpfleet.solvers.ortools.relaxation import relaxation_bound


def _search(
    instance: PlanningInstance,
    groups: dict[str, list[int]],
    iterations: int,
    seed: int,
) -> tuple[float, float, Schedule]:
    """``(constructed, searched, schedule)``: within ``groups``, then across the AUVs."""
    built = construct_schedule(instance, groups)
    within = improve_schedule(
        instance, built.schedule, allowed=groups, seed=seed, iterations=iterations
    )
    every = {v.name: list(range(instance.group_count)) for v in instance.auvs}
    across = improve_schedule(
        instance, within.schedule, allowed=every, seed=seed, iterations=iterations
    )
    return float(built.makespan), float(across.makespan), across.schedule


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    parser.add_argument("--robots", type=int, nargs="+", default=[2, 3])
    parser.add_argument("--iterations", type=int, default=3000)
    parser.add_argument("--model-time", type=float, default=2.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--missions", type=Path, nargs="*", default=None)
    parser.add_argument("--most-choices", type=int, default=40_000)
    args = parser.parse_args(argv)
    print(describe())
    print(
        f"searches of {args.iterations} iterations (within, then across), seed {args.seed}; "
        f"model {args.model_time} deterministic s; energy model: domain"
    )
    print(
        "| cell | bound | estimate first | estimate balanced | constructed first | "
        "constructed balanced | searched first | gap | searched balanced | gap | valid |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    domain = domain_path().read_text(encoding="utf-8")
    cases: list[tuple[str, Mission]] = []
    if args.missions:
        cases = [(path.stem, load_mission(path)) for path in args.missions]
    else:
        cases = [
            (f"problem_{p} {robots} AUV", load_preset(f"problem_{p}", robots))
            for p in args.problems
            for robots in args.robots
        ]
    for name, mission in cases:
        instance = compile_instance(mission, "domain")
        choices = model_size(instance)
        if choices > args.most_choices:
            print(f"| {name} | skipped: {choices} zone walks in the model |")
            continue
        problem = problem_to_pddl(mission)
        first = {k: list(v) for k, v in allocate(instance, seed=args.seed).groups.items()}
        every = {v.name: list(range(instance.group_count)) for v in instance.auvs}
        bound = relaxation_bound(instance, every, time_limit=1.4, seed=args.seed).makespan
        est_first = allocation_estimate(instance, first, time_limit=args.model_time)
        balanced = balanced_allocation(
            instance, time_limit=args.model_time, seed=args.seed, hint=first
        )
        if balanced is None or est_first is None:
            why = "no allocation from the model (no regions, or none found in its budget)"
            print(f"| {name} | {float(bound):.0f} | {why} |")
            continue
        built_f, found_f, plan_f = _search(instance, first, args.iterations, args.seed)
        groups = {k: list(v) for k, v in balanced.groups.items()}
        built_b, found_b, plan_b = _search(instance, groups, args.iterations, args.seed)
        valid = all(
            check_plan(domain, problem, export_schedule(instance, s).plan).valid
            for s in (plan_f, plan_b)
        )

        def gap(found: float, bound: Fraction = bound) -> str:
            return f"{100 * (1 - float(bound) / found):.1f}%"

        print(
            f"| {name} | {float(bound):.0f} | {float(est_first):.0f} | "
            f"{float(balanced.estimate):.0f} | {built_f:.0f} | {built_b:.0f} | "
            f"{found_f:.0f} | {gap(found_f)} | {found_b:.0f} | {gap(found_b)} | {valid} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
