"""``cpfleet plan``: a drop-in for POPF and OPTIC behind ROSPlan and PlanSys2.

::

    cpfleet plan DOMAIN PROBLEM [--time-limit S] [--anytime] [--mode ga|joint]
                 [--seed N] [--workers W] [--[no-]deterministic]

Plans the PDDL problem file PROBLEM for the domain file DOMAIN (an
oil-platform domain: cpfleet's or the published ``domain_surface_auvs``) and
prints the plan on standard output in the format of POPF and OPTIC
(:mod:`cpfleet.integrations.popf`): ``;;;; Solution Found``, ``; Cost``,
``; Time`` and the plan lines ``0.000: (action args)  [duration]``, which
ROSPlan's ``POPFPlannerInterface`` and PlanSys2's POPF plan solver read
unchanged.  With ``--anytime`` every better plan is printed as it is found,
as OPTIC's ``-n`` prints it (``; Plan found with metric M``, ``; Time``, the
plan, a blank line; :mod:`cpfleet.integrations.anytime`), and the best plan
follows ``;;;; Solution Found`` at the end.  Each plan is flushed as soon as
it is printed, so a caller that stops the command (``timeout 10 cpfleet plan
...``) keeps the plans printed so far; on SIGTERM or Ctrl-C the best plan
found is printed as the final one.

Every plan printed has been checked by cpfleet's checker against DOMAIN and
PROBLEM as given (less only objects of types the domain lacks, with a
warning).  Without a plan the output is POPF's ``;; Problem unsolvable!`` and
``; Time``, and standard error says why.  Standard output holds nothing
else: warnings and errors go to standard error, among them a line when
the time limit cut a stage of the final plan's solve short
(:attr:`~cpfleet.result.Result.cut_note`: a rerun may give another plan).
With ``--anytime`` the stages' limits follow the clock, so the plans printed
before the final one depend on the machine's speed as well.

Exit status: 0 with a plan, 1 without one, 2 on bad input, 130 when
interrupted (after printing the best plan found).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from cpfleet.cli.arguments import check_domain_file
from cpfleet.exceptions import CpfleetInputError
from cpfleet.result import Result, Status

__all__ = ["DEFAULT_TIME_LIMIT", "register", "run"]

#: Seconds of planning without ``--time-limit``.
DEFAULT_TIME_LIMIT = 10.0


def register(subparsers: Any) -> None:
    """Add the ``plan`` sub-command to ``subparsers``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "plan",
        help="plan DOMAIN PROBLEM and print the plan as POPF/OPTIC do (for ROSPlan, PlanSys2)",
        description="Plan a PDDL problem of the oil-platform domain family and print the plan "
        "on standard output in POPF/OPTIC's format, which ROSPlan's POPFPlannerInterface and "
        "PlanSys2's POPF plan solver read.",
    )
    p.add_argument("domain", type=Path, metavar="DOMAIN", help="PDDL domain file")
    p.add_argument("problem", type=Path, metavar="PROBLEM", help="PDDL problem file")
    p.add_argument(
        "--time-limit",
        type=float,
        default=DEFAULT_TIME_LIMIT,
        metavar="S",
        help=f"seconds in all (default {DEFAULT_TIME_LIMIT:g})",
    )
    p.add_argument(
        "--anytime",
        action="store_true",
        help="print every better plan as it is found (as OPTIC -n), the best one last",
    )
    p.add_argument(
        "--mode",
        choices=("ga", "joint"),
        default="ga",
        help="ga: goal allocation first (default); joint: CP-SAT chooses the allocation too",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--workers", type=int, default=None, help="CP-SAT workers with --no-deterministic"
    )
    p.add_argument(
        "--deterministic",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="reproducible search (the default)",
    )
    p.set_defaults(func=run)


def _emit(text: str) -> None:
    sys.stdout.write(text)
    sys.stdout.flush()


def run(args: argparse.Namespace) -> int:
    """Run ``cpfleet plan`` with parsed ``args``; returns the exit status."""
    from cpfleet.integrations.popf import plan_block, unsolvable
    from cpfleet.loading import load_mission

    started = time.perf_counter()
    if not args.time_limit > 0:
        raise CpfleetInputError(f"--time-limit must be > 0, got {args.time_limit}")
    if args.workers is not None and args.workers < 1:
        raise CpfleetInputError(f"--workers must be >= 1, got {args.workers}")
    for option, path in (("DOMAIN", args.domain), ("PROBLEM", args.problem)):
        if not path.is_file():
            raise CpfleetInputError(
                f"{option}: {path} is not a file" if path.exists() else f"file not found: {path}"
            )
    check_domain_file(args.domain)
    mission = load_mission(args.problem)
    options: dict[str, Any] = {
        "mode": args.mode,
        "seed": args.seed,
        "workers": args.workers,
        "deterministic": args.deterministic,
        "domain": args.domain,
        "problem": args.problem,
    }

    def seconds() -> float:
        return time.perf_counter() - started

    best: Result | None = None
    last: Result | None = None
    if args.anytime:
        from cpfleet.integrations.anytime import improving_results

        for result in improving_results(mission, args.time_limit, started=started, **options):
            last = result
            if result.plan is not None and result.plan_valid is not False:
                best = result
                _emit(
                    plan_block(result.plan, metric=result.makespan, seconds=seconds(), final=False)
                )
    else:
        from cpfleet.pipeline import solve

        last = solve(mission, time_limit=args.time_limit, started=started, **options)
        if last.plan is not None and last.plan_valid is not False:
            best = last
    assert last is not None
    if best is not None and best.plan is not None:
        _emit(plan_block(best.plan, metric=best.makespan, seconds=seconds(), final=True))
        if best.cut_note is not None:
            print(f"cpfleet: {best.cut_note}", file=sys.stderr)
        return 130 if last.status is Status.INTERRUPTED else 0
    _emit(unsolvable(seconds()))
    print(f"cpfleet: no plan: {_why(last)}", file=sys.stderr)
    if last.plan is not None and last.check_report:
        print(last.check_report, file=sys.stderr)
    return 130 if last.status is Status.INTERRUPTED else 1


def _why(result: Result) -> str:
    if result.plan is not None:
        return "the plan found failed cpfleet's check"
    what = {
        Status.INFEASIBLE: "the mission is infeasible",
        Status.UNKNOWN: "none found within the time limit (infeasibility not proven)",
        Status.INTERRUPTED: "interrupted before the first plan",
    }.get(result.status, result.status.value)
    return f"{what}: {result.reason}" if result.reason else what
