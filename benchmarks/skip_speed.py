"""How close to its time limit a solve stays when its models are too big to build.

On the Fig. 4 sweep mission with ``--regions`` regions and one AUV (150 visit
groups) the script times:

* :func:`cpfleet.solvers.ortools.ordering.relaxed_orders` with a share of 0.9
  times the one at which its model is built (so the model is skipped; target:
  under half the share), and with 1.1 times it (the model is built and solved:
  the measured seconds per arc set against ``ORDER_SECONDS_PER_ARC``);
* :func:`cpfleet.solve` with ``--time-limit`` seconds, one worker (CP-SAT and
  the relaxed orders skipped; target: ``solve_seconds`` under 1.5 times the
  limit), ``--repeat`` times.

The tests assert that the skips happen, not these seconds.

Usage::

    python benchmarks/skip_speed.py [--regions 30] [--time-limit 4] [--repeat 3] [--no-build]
"""

from __future__ import annotations

import argparse
import statistics
import time

from _machine import describe

from cpfleet.pipeline import solve
from cpfleet.planning.allocation import allocate
from cpfleet.planning.instance import compile_instance
from cpfleet.scenarios import sweep_mission
from cpfleet.solvers.ortools.ordering import (
    ORDER_MAX_BUILD_SHARE,
    ORDER_SECONDS_PER_ARC,
    order_arcs,
    relaxed_orders,
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--regions", type=int, default=30)
    parser.add_argument("--time-limit", type=float, default=4.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--no-build", action="store_true", help="skip the relaxed-orders run that builds its model"
    )
    args = parser.parse_args(argv)

    print(describe())
    mission = sweep_mission(args.regions, 1)
    inst = compile_instance(mission)
    groups = sorted(allocate(inst, seed=0).groups["rexrov1"])
    arcs = order_arcs(inst, "rexrov1", groups)
    threshold = arcs * ORDER_SECONDS_PER_ARC / ORDER_MAX_BUILD_SHARE
    print(
        f"mission {mission.name}: {len(groups)} visit groups, {len(mission.waypoints)} waypoints; "
        f"relaxed-orders model {arcs} arcs, built from a share of {threshold:.2f} s"
    )
    factors = (0.9,) if args.no_build else (0.9, 1.1)
    for factor in factors:
        share = factor * threshold
        t0 = time.perf_counter()
        (result,) = relaxed_orders(
            inst,
            {"rexrov1": groups},
            {},
            time_limit=share,
            seed=0,
            workers=1,
            deterministic=False,
        )
        seconds = time.perf_counter() - t0
        if factor < 1:
            verdict = "met" if seconds < share / 2 else "MISSED"
            print(
                f"relaxed orders, share {share:.2f} s (skipped): {seconds:.4f} s "
                f"(target < {share / 2:.2f} s: {verdict})"
            )
        else:
            print(
                f"relaxed orders, share {share:.2f} s (built): {seconds:.2f} s, "
                f"{seconds / share:.2f} x the share, {result.deterministic_time:.2f} "
                f"deterministic s in CP-SAT, order of {len(result.order)} groups"
            )

    times: list[float] = []
    for _ in range(args.repeat):
        r = solve(mission, time_limit=args.time_limit, seed=0, workers=1)
        times.append(r.solve_seconds)
        skipped = r.reason is not None and "CP-SAT skipped" in r.reason
        print(
            f"solve, time limit {args.time_limit:g} s: solve_seconds {r.solve_seconds:.2f} s "
            f"({r.solve_seconds / args.time_limit:.2f} x the limit), plan valid {r.plan_valid}, "
            f"CP-SAT skipped {skipped}"
        )
    target = 1.5 * args.time_limit
    print(
        f"solve over {args.repeat} runs: best {min(times):.2f} s, median "
        f"{statistics.median(times):.2f} s, worst {max(times):.2f} s "
        f"(target < {target:g} s: {'met' if max(times) < target else 'MISSED'})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
