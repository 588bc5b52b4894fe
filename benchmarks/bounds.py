"""The routing relaxation's lower bound on the paper's 36 cells, with and without its new terms.

For every cell (problems 1-6 x 1-3 AUVs x ga/joint) the relaxation of
:mod:`cpfleet.solvers.ortools.relaxation` is computed for the groups the
pipeline allows (``ga``: the goal allocation; ``joint``: every capable AUV),
with the deterministic budget a solve of ``--time-limit`` seconds gives it,
with the refuels on the walk's legs and the ASV's term (the bound now), and
as it was before them: the least detour per refuel only
(``refuel_legs=False``) at the budget of the former share
(``--before-share``, 5 % of the CP-SAT half of the limit, at most 2 s).  The
ASV's term is printed beside.  The bound is deterministic: the figures do not depend
on the machine's load.

    python benchmarks/bounds.py [--time-limit 30] [--problems 1 2 3 4 5 6] [--robots 1 2 3]
        [--energy-model safe|domain]

Columns: the bound without and with the new terms, the ASV's term, the least
refuels of the fleet, and the gain.  (In ``ga`` mode the pipeline may move a
group the heuristic could not fit; this script uses the allocation as it is.)
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe

from cpfleet.planning.allocation import allocate
from cpfleet.planning.instance import compile_instance
from cpfleet.scenarios import load_preset
from cpfleet.solvers.ortools.relaxation import relaxation_bound
from cpfleet.solvers.ortools.solve import RELAXATION_MAX, RELAXATION_SHARE

#: The share of the time limit of which the relaxation's budget is
#: ``RELAXATION_SHARE`` (the pipeline's ``_RELAXATION_BASE``).
_IMPROVE_SHARE = 0.5


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--problems", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--energy-model", choices=("safe", "domain"), default="safe")
    parser.add_argument("--before-share", type=float, default=0.05)
    parser.add_argument("--before-max", type=float, default=2.0)
    args = parser.parse_args()
    budget = min(RELAXATION_SHARE * (1 - _IMPROVE_SHARE) * args.time_limit, RELAXATION_MAX)
    old_budget = min(args.before_share * (1 - _IMPROVE_SHARE) * args.time_limit, args.before_max)
    print(describe())
    print(
        f"relaxation budget {budget:.2f} deterministic s now, {old_budget:.2f} before "
        f"(a {args.time_limit:g} s solve), energy model {args.energy_model}"
    )
    print("| cell | bound before | bound now | ASV term | fleet refuels | gain |")
    print("|---|---|---|---|---|---|")
    gains: dict[str, list[float]] = {"ga": [], "joint": []}
    for number in args.problems:
        for robots in args.robots:
            mission = load_preset(f"problem_{number}", robots)
            instance = compile_instance(mission, energy_model=args.energy_model)
            for mode in ("ga", "joint"):
                if mode == "ga":
                    allowed = allocate(instance, seed=0).allowed()
                else:
                    allowed = {
                        a.name: tuple(
                            g.index for g in instance.groups if instance.option(a.name, g.index)
                        )
                        for a in instance.auvs
                    }
                before = relaxation_bound(
                    instance, allowed, time_limit=old_budget, refuel_legs=False
                )
                now = relaxation_bound(instance, allowed, time_limit=budget)
                gain = float(now.makespan / before.makespan - 1) if before.makespan else 0.0
                gains[mode].append(gain)
                print(
                    f"| problem_{number} {robots} AUV {mode} | {float(before.makespan):.0f} | "
                    f"{float(now.makespan):.0f} | {float(now.asv):.0f} | {now.fleet_refuels} | "
                    f"{gain:+.1%} |",
                    flush=True,
                )
    for mode, values in gains.items():
        if values:
            print(
                f"{mode}: bound raised in {sum(v > 0 for v in values)} of {len(values)} cells, "
                f"median {statistics.median(values):+.2%}, most {max(values):+.2%}"
            )


if __name__ == "__main__":
    main()
