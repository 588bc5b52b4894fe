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

``--calibrate`` measures instead what the pipeline's work budget rests on: for
every preset of the paper (problems 1-6 with 1-3 AUVs), the search within the
k-means allocation and, with several AUVs, the one across them, each for
``--calibrate-iterations`` iterations from the heuristic's schedule; it prints
each search's work (:attr:`~cpfleet.planning.improve.ImproveResult.work`),
seconds and microseconds per work unit, and the largest of these, which
``cpfleet.pipeline._IMPROVE_SECONDS_PER_WORK`` must stay above.  With
``--missions FILE ...`` it measures those missions (``.json`` or ``.pddl``,
e.g. from ``cpfleet generate``) instead of the presets: where their rate is
above the budgeted one, their solves' improvement stage runs to the ceiling
(the result's ``clock_cuts`` then names it) and their plans depend on the load.

Usage::

    python benchmarks/improve.py [--budgets 1000 5000 20000] [--seed 0] [--workers 2]
    python benchmarks/improve.py --calibrate [--calibrate-iterations 1500] [--missions F ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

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
    parser.add_argument("--calibrate", action="store_true", help="seconds per work unit")
    parser.add_argument("--calibrate-iterations", type=int, default=1500)
    parser.add_argument(
        "--missions", nargs="+", default=None, help="with --calibrate: these mission files"
    )
    args = parser.parse_args(argv)

    print(describe())
    if args.calibrate:
        return _calibrate(args.calibrate_iterations, args.seed, args.missions)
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


def _calibrate(iterations: int, seed: int, missions: list[str] | None = None) -> int:
    """Seconds per unit of work of every preset's (or mission file's) searches
    (see the module docstring)."""
    from cpfleet.loading import load_mission
    from cpfleet.pipeline import _IMPROVE_SECONDS_PER_WORK

    print(
        f"{'mission':14s} {'search':>7s} {'iterations':>10s} {'work':>9s} "
        f"{'wall s':>7s} {'us/unit':>8s}"
    )
    worst = 0.0
    if missions:
        cases = [(Path(f).stem, load_mission(f)) for f in missions]
    else:
        cases = [
            (f"problem_{p} {robots} AUV", load_preset(f"problem_{p}", robots=robots))
            for p in range(1, 7)
            for robots in (1, 2, 3)
        ]
    for name, mission in cases:
        instance = compile_instance(mission)
        robots = len(instance.auvs)
        allocation = allocate(instance, seed=0)
        start = construct_schedule(instance, allocation.groups).schedule
        everyone = {
            a.name: tuple(g.index for g in instance.groups if instance.option(a.name, g.index))
            for a in instance.auvs
        }
        searches = [("ga", allocation.allowed())]
        if robots > 1:
            searches.append(("joint", everyone))
        for label, allowed in searches:
            t0 = time.perf_counter()
            result = improve_schedule(
                instance, start, allowed=allowed, seed=seed, iterations=iterations
            )
            wall = time.perf_counter() - t0
            per = 1e6 * wall / max(1, result.work)
            worst = max(worst, per)
            print(
                f"{name:14s} {label:>7s} {result.iterations:10d} "
                f"{result.work:9d} {wall:7.2f} {per:8.2f}",
                flush=True,
            )
    print(
        f"largest: {worst:.2f} us per work unit; the pipeline budgets "
        f"{1e6 * _IMPROVE_SECONDS_PER_WORK:.2f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
