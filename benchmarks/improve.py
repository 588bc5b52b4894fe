"""How far and how fast the ALNS improvement stage takes the heuristic's schedules.

For problem_1 .. problem_4 with one AUV and problem_3, problem_6 with three
AUVs (default presets, ``ga`` mode: moves within the k-means allocation), the
script prints the constructive heuristic's makespan, then per budget of
:func:`cpfleet.planning.improve.improve_schedule` (``--budgets`` iterations,
each a separate run from the heuristic's schedule, seed ``--seed``, one
worker): the makespan reached, the improvement over the start, the station
programmes run, the wall time and the iterations per second.  With
``--workers 2`` the ``--workers-budget`` (default 5000) is run again with two
chains in two processes (the first run of a program also starts the
process server).  Every result is exported and checked by cpfleet's plan checker
(``valid``).

Budgets are iterations, so the makespans are reproducible on any machine; the
seconds are this machine's, and depend on its load.

Usage::

    python benchmarks/improve.py [--budgets 1000 5000 20000] [--seed 0] [--workers 2]
"""

from __future__ import annotations

import argparse
import time

from _machine import describe

from cpfleet.checker import check_plan
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import export_schedule
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.improve import improve_schedule
from cpfleet.planning.instance import compile_instance
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset

CASES = (
    ("problem_1", 1),
    ("problem_2", 1),
    ("problem_3", 1),
    ("problem_4", 1),
    ("problem_3", 3),
    ("problem_6", 3),
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budgets", type=int, nargs="+", default=[1000, 5000, 20000])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--workers-budget", type=int, default=5000)
    parser.add_argument("--only", nargs="*", default=None, help="e.g. problem_3:1 problem_6:3")
    args = parser.parse_args(argv)

    print(describe())
    header = (
        f"{'mission':14s} {'start s':>9s} {'budget':>7s} {'makespan s':>11s} {'gain':>6s} "
        f"{'evals':>6s} {'wall s':>7s} {'it/s':>6s} {'workers':>7s}  valid"
    )
    print(header)
    print("-" * len(header))
    domain = domain_path()
    for name, robots in CASES:
        if args.only and f"{name}:{robots}" not in args.only:
            continue
        mission = load_preset(name, robots=robots)
        instance = compile_instance(mission)
        allocation = allocate(instance, seed=0)
        start = construct_schedule(instance, allocation.groups)
        problem = problem_to_pddl(mission)
        label = f"{name} {robots} AUV"
        runs = [(b, 1) for b in args.budgets]
        if args.workers > 1:
            runs.append((args.workers_budget, args.workers))
        for budget, workers in runs:
            t0 = time.perf_counter()
            result = improve_schedule(
                instance,
                start.schedule,
                allowed=allocation.allowed(),
                seed=args.seed,
                iterations=budget,
                workers=workers,
            )
            wall = time.perf_counter() - t0
            plan = export_schedule(instance, result.schedule).plan
            valid = check_plan(domain, problem, plan).valid
            gain = 1 - float(result.makespan / result.start_makespan)
            print(
                f"{label:14s} {float(start.makespan):9.0f} {budget:7d} "
                f"{float(result.makespan):11.0f} {gain:6.1%} {result.evaluations:6d} "
                f"{wall:7.1f} {result.iterations / wall:6.0f} {workers:7d}  {valid}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
