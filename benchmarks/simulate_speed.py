"""How fast the kinematic simulator executes a ~500-action plan.

The script generates a uniform oil-platform mission (``--regions`` regions,
``--robots`` AUVs), plans it with the greedy heuristic, then times
:func:`cpfleet.simulator.simulate` (``--repeat`` runs, best and median) at
each ``--step``, in still water and with a sea current, and one
:func:`cpfleet.simulator.execute` with replanning under a current and a
battery fault (heuristic replanner).

Usage::

    python benchmarks/simulate_speed.py [--regions 30] [--robots 6] [--repeat 5]
                                        [--step 0.5 0.1]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import TypeVar

from _machine import describe

from cpfleet.scenarios import generate
from cpfleet.simulator import (
    ExecutionReport,
    PlanRequest,
    SimulationResult,
    execute,
    heuristic_planner,
    simulate,
)

T = TypeVar("T")


def _timed(fn: Callable[[], T], repeat: int) -> tuple[float, float, T]:
    times = []
    out = fn()
    for _ in range(repeat - 1):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    if not times:
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--regions", type=int, default=30)
    parser.add_argument("--robots", type=int, default=6)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--step", type=float, nargs="+", default=[0.5, 0.1])
    args = parser.parse_args()

    print(describe())
    mission = generate(None, regions=args.regions, robots=args.robots)
    t0 = time.perf_counter()
    plan = heuristic_planner(mission, PlanRequest(5.0))
    if plan is None:
        raise SystemExit("the heuristic found no plan")
    print(
        f"mission {mission.name}: {len(mission.goals)} goals, {len(mission.auvs)} AUVs; "
        f"plan of {len(plan)} actions, makespan {float(plan.makespan):.1f} s "
        f"(planned in {time.perf_counter() - t0:.2f} s)"
    )
    for step in args.step:
        for label, current in (("still water", (0.0, 0.0)), ("current 0.05,0.02", (0.05, 0.02))):

            def run(c: tuple[float, float] = current, h: float = step) -> SimulationResult:
                return simulate(mission, plan, current=c, step=h)

            best, median, sim = _timed(run, args.repeat)
            samples = sum(len(tr.t) for tr in sim.traces.values())
            print(
                f"simulate step {step:g} s, {label:17s}: best {best:.3f} s, median {median:.3f} s "
                f"({best / len(plan) * 1e6:.0f} us/action, {samples} samples)"
            )

    def replanned() -> ExecutionReport:
        return execute(
            mission,
            plan,
            current=(0.05, 0.02),
            faults=["battery:rexrov1:1.8@2000"],
            planner=heuristic_planner,
            time_limit=2.0,
        )

    t0 = time.perf_counter()
    report = replanned()
    best = time.perf_counter() - t0
    planning = sum(r.planning_time for r in report.replans)
    d = report.to_dict(events=False)
    print(
        f"execute with replanning (current + battery fault): {best:.2f} s "
        f"({planning:.2f} s in the planner), "
        f"{d['replans']} replans ({d['replans_adopted']} adopted), "
        f"goals lost {d['goals_lost']}, executed {d['executed_makespan']:.1f} s "
        f"vs planned {d['planned_makespan']:.1f} s"
    )


if __name__ == "__main__":
    main()
