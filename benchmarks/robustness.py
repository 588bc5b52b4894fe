"""Random generated missions through the whole pipeline: a status and a valid plan, or a reason.

Each mission is drawn at random (``--seed``): a preset's task mix or the
uniform family (``cpfleet generate``), 1-5 regions, 1-4 AUVs, a layout seed,
one of the paper's Table 3 variants or none, static refuelling or dynamic,
solved in ``ga`` or ``joint`` mode from the mission itself or from its PDDL
problem file read back (``load_mission``, with ``problem=`` so that the check
reads the user's file).  Every plan is checked by cpfleet's checker (inside
the solve) and by VAL (``Validate -t 0.001``) against the problem written
for cpfleet's domain; a mission without a plan must say why.  The script
prints one line per mission and the counts per status; ``invalid`` and
``crash`` should be 0.

    python benchmarks/robustness.py [--missions 60] [--seed 7] [--time-limit 3] [--workers 1]
                                    [--energy-model safe|domain] [--no-ceiling]

``--no-ceiling`` gives every stage its whole work however long it takes, so
that two runs (two trees, say) give the same plans.
"""

from __future__ import annotations

import argparse
import random
import tempfile
import traceback
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal, cast

from _machine import describe

import cpfleet
from cpfleet.loading import load_mission
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.resources import domain_path
from cpfleet.scenarios import apply_variant, generate, variant_names, with_static_refuelling
from cpfleet.val import run_val


@dataclass(frozen=True)
class _Case:
    """One mission's settings."""

    problem: int | None
    regions: int
    robots: int
    seed: int
    mode: Literal["ga", "joint"]
    variant: str | None
    static: bool
    pddl: bool


def _draw(rng: random.Random) -> _Case:
    return _Case(
        problem=rng.choice([None, 1, 2, 3, 4, 5, 6]),
        regions=rng.randint(1, 5),
        robots=rng.randint(1, 4),
        seed=rng.randint(0, 10**6),
        mode=cast(Literal["ga", "joint"], rng.choice(["ga", "joint"])),
        variant=rng.choice([None, *variant_names()]),
        static=rng.random() < 0.3,
        pddl=rng.random() < 0.5,
    )


def _solve(
    case: _Case, time_limit: float, workers: int, energy_model: str = "safe", ceiling: bool = True
) -> tuple[str, str]:
    """``(outcome, detail)``: the status (with VAL's verdict on a plan), ``invalid``
    (a plan cpfleet's checker or VAL rejects, or no plan and no reason) or, from
    :func:`main`, ``crash``."""
    mission = generate(case.problem, regions=case.regions, robots=case.robots, seed=case.seed)
    if case.variant is not None:
        mission = apply_variant(mission, case.variant)
    if case.static:
        mission = with_static_refuelling(mission)
    with tempfile.TemporaryDirectory(prefix="cpfleet-robustness-") as tmp:
        path = Path(tmp, "problem.pddl")
        path.write_text(problem_to_pddl(mission), encoding="utf-8")
        result = cpfleet.solve(
            load_mission(path) if case.pddl else mission,
            mode=case.mode,
            time_limit=time_limit,
            seed=0,
            workers=workers,
            problem=path if case.pddl else None,
            energy_model=energy_model,
            ceiling=ceiling,
        )
        status = result.status.value
        if result.plan is None:
            if not result.reason:
                return "invalid", f"{status} without a reason"
            return status, result.reason[:160]
        plan = Path(tmp, "plan.txt")
        result.write_plan(plan)
        val = run_val(domain_path(), path, plan).valid
        if not (val and result.plan_valid):
            return "invalid", f"checker {result.plan_valid}, VAL {val}"
        return status, f"makespan {result.makespan:.1f} s, checker and VAL valid"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--missions", type=int, default=60)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--time-limit", type=float, default=3.0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--energy-model", choices=["safe", "domain"], default="safe")
    parser.add_argument("--no-ceiling", action="store_true")
    args = parser.parse_args(argv)
    print(describe())
    print(
        f"{args.missions} missions (seed {args.seed}), {args.time_limit} s, "
        f"{args.workers} workers, energy model {args.energy_model}"
        + (", no ceiling" if args.no_ceiling else "")
    )
    rng = random.Random(args.seed)
    counts: Counter[str] = Counter()
    for i in range(args.missions):
        case = _draw(rng)
        settings = " ".join(f"{k}={v}" for k, v in asdict(case).items())
        try:
            outcome, detail = _solve(
                case, args.time_limit, args.workers, args.energy_model, not args.no_ceiling
            )
        except Exception:  # a crash is what this looks for
            outcome, detail = "crash", traceback.format_exc(limit=3).strip().splitlines()[-1]
        counts[outcome] += 1
        print(f"{i + 1:3d} {settings}: {outcome}: {detail}", flush=True)
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return 1 if counts["invalid"] or counts["crash"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
