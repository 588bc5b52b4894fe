"""How fast the constructive heuristic builds a first schedule.

The script times :func:`cpfleet.planning.heuristic.construct_schedule`
(``--repeat`` runs, best and median, each on a freshly compiled instance;
allocation and compilation not included)
on every bundled preset with 1, 2 and 3 AUVs, and on the Fig. 4 sweep mission
with ``--regions`` regions and ``--robots`` AUVs, with its default (unlimited)
budget and with a zero budget.  Next to the seconds it prints the work the
tests assert on instead (station programmes run, legs computed), and the
wall-clock targets these figures are held to: under 2 s per preset, under 1 s
on ``problem_6``, under 5 s with a zero budget on the sweep mission.

Usage::

    python benchmarks/heuristic_speed.py [--repeat 3] [--regions 30] [--robots 6]
"""

from __future__ import annotations

import argparse
import statistics
import time

from _machine import describe

from cpfleet.mission import Mission
from cpfleet.planning.allocation import allocate
from cpfleet.planning.heuristic import HeuristicResult, construct_schedule
from cpfleet.planning.instance import compile_instance
from cpfleet.scenarios import load_preset, preset_names, sweep_mission


def _line(label: str, times: list[float], res: HeuristicResult, target: float) -> str:
    best, median = min(times), statistics.median(times)
    return (
        f"{label:26s} best {best:6.3f} s  median {median:6.3f} s  "
        f"{res.programmes:3d} programmes {res.legs:6d} legs  "
        f"exhausted={res.budget_exhausted!s:5s}  target < {target:g} s: "
        f"{'met' if best < target else 'MISSED'}"
    )


def _run(
    mission: Mission, repeat: int, time_limit: float | None = None
) -> tuple[list[float], HeuristicResult]:
    """Seconds of ``repeat`` constructions, each on a freshly compiled instance
    (its caches empty, as in a solve), and the last result."""
    times: list[float] = []
    result = None
    for _ in range(repeat):
        inst = compile_instance(mission)
        groups = allocate(inst, seed=0).groups
        t0 = time.perf_counter()
        result = construct_schedule(inst, groups, time_limit=time_limit)
        times.append(time.perf_counter() - t0)
    assert result is not None
    return times, result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--regions", type=int, default=30)
    parser.add_argument("--robots", type=int, default=6)
    args = parser.parse_args(argv)

    print(describe())
    for name in preset_names():
        for robots in (1, 2, 3):
            times, res = _run(load_preset(name, robots), args.repeat)
            target = 1.0 if name == "problem_6" else 2.0
            print(_line(f"{name} {robots} AUV", times, res, target))
    sweep = sweep_mission(args.regions, args.robots)
    label = f"sweep {args.regions}x{args.robots}"
    for time_limit in (None, 0.0):
        times, res = _run(sweep, args.repeat, time_limit)
        budget = "no limit" if time_limit is None else f"limit {time_limit:g} s"
        print(_line(f"{label} {budget}", times, res, 5.0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
