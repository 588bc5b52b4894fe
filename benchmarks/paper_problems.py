"""Solve the paper's problems (Table 1) with 1, 2 and 3 AUVs in both modes; print a table.

Usage::

    python benchmarks/paper_problems.py [--time-limit S] [--workers W] [--problems p1 p2 ...]
        [--robots 1 2 3] [--modes ga joint] [--seed N] [--deterministic]

For each run it prints the status, the time to the first plan and of the whole
solve, the makespan, the lower bound, the gap and the verdict of cpfleet's
checker on the exported plan.  This is a measurement, not a test.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from cpfleet.pipeline import solve
from cpfleet.scenarios import load_preset

PROBLEMS = tuple(f"problem_{i}" for i in range(1, 7))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--problems", nargs="*", default=list(PROBLEMS))
    parser.add_argument("--robots", nargs="*", type=int, default=[1, 2, 3])
    parser.add_argument("--modes", nargs="*", default=["ga", "joint"])
    parser.add_argument(
        "--deterministic", action="store_true", help="reproducible CP-SAT search (one worker)"
    )
    args = parser.parse_args(argv)
    header = (
        f"{'problem':10s} {'auvs':>4s} {'mode':5s} {'status':10s} {'solver':9s} "
        f"{'first[s]':>8s} {'total[s]':>8s} {'makespan[s]':>12s} {'bound[s]':>10s} "
        f"{'gap':>7s} {'plan':>7s}"
    )
    print(header)
    print("-" * len(header))
    for name in args.problems:
        for robots in args.robots:
            mission = load_preset(name, robots)
            for mode in args.modes:
                r = solve(
                    mission,
                    mode=mode,
                    time_limit=args.time_limit,
                    seed=args.seed,
                    workers=args.workers,
                    deterministic=args.deterministic,
                )
                first = (
                    f"{r.first_solution_seconds:8.2f}"
                    if r.first_solution_seconds is not None
                    else f"{'-':>8s}"
                )
                verdict = {True: "valid", False: "INVALID", None: "-"}[r.plan_valid]
                print(
                    f"{name:10s} {robots:4d} {mode:5s} {r.status.value:10s} {r.solver:9s} "
                    f"{first} {r.solve_seconds:8.2f} {r.makespan:12.3f} "
                    f"{float(r.lower_bound):10.3f} {r.gap:7.1%} {verdict:>7s}",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
