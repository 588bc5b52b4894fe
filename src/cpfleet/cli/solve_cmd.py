"""``cpfleet solve``: plan a mission and write the timed plan.

::

    cpfleet solve [MISSION] [--domain D] [--robots R] [--mode ga|joint]
                  [--time-limit S] [--seed N] [--workers W] [--deterministic]
                  [--plan-out FILE] [--report-out FILE.json] [--problem-out FILE.pddl]
                  [--quiet]

MISSION is a preset name, a ``.json`` or ``.pddl`` mission file, or nothing
for the bundled default preset.  The timed plan is written to ``plan.txt`` in
the current folder unless ``--plan-out`` names another file (``-`` prints it
on standard output).  ``--domain`` names the PDDL domain the plan must be
valid under (cpfleet's bundled domain by default; with the published
``domain_surface_auvs`` file the problem is written in the ``icaps2019``
flavour); the plan is checked against it and ``--problem-out`` writes the
matching problem.  A live progress line (elapsed time, best makespan, bound,
gap) goes to standard error unless ``--quiet``.

Exit status: 0 with a valid plan, 1 when no plan was found (infeasible or
unknown) or the plan failed its check, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from cpfleet.exceptions import CpfleetInputError
from cpfleet.result import ProgressEvent, Result

__all__ = ["DEFAULT_PLAN_FILE", "register", "run"]

#: Where the plan goes without ``--plan-out``.
DEFAULT_PLAN_FILE = "plan.txt"


def register(subparsers: Any) -> None:
    """Add the ``solve`` sub-command to ``subparsers``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "solve",
        help="plan a mission and write its timed plan",
        description="Plan a mission (goal allocation, heuristic, CP-SAT) and write the "
        "timed plan, checked against a PDDL domain.",
    )
    p.add_argument(
        "mission",
        nargs="?",
        default=None,
        metavar="MISSION",
        help="preset name, .json or .pddl mission file (default: the bundled default preset)",
    )
    p.add_argument(
        "--domain",
        type=Path,
        default=None,
        help="PDDL domain the plan must be valid under (default: cpfleet's domain)",
    )
    p.add_argument("--robots", type=int, default=None, help="number of AUVs")
    p.add_argument("--mode", choices=("ga", "joint"), default="ga", help="solve mode")
    p.add_argument(
        "--time-limit", type=float, default=30.0, metavar="S", help="seconds (default 30)"
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--workers", type=int, default=None, help="CP-SAT workers (default: 2)")
    p.add_argument(
        "--deterministic",
        action="store_true",
        help="reproducible CP-SAT search (one worker; the limit counts deterministic time)",
    )
    p.add_argument(
        "--plan-out",
        default=DEFAULT_PLAN_FILE,
        metavar="FILE",
        help=f"timed plan file (default {DEFAULT_PLAN_FILE}; '-' for standard output)",
    )
    p.add_argument("--report-out", type=Path, default=None, metavar="FILE.json")
    p.add_argument("--problem-out", type=Path, default=None, metavar="FILE.pddl")
    p.add_argument(
        "--plot-out",
        type=Path,
        default=None,
        metavar="DIR",
        help="write the mission map, Gantt chart and energy/storage profiles to DIR",
    )
    p.add_argument("--quiet", action="store_true", help="no summary or progress output")
    p.set_defaults(func=run)


class _ProgressLine:
    """A progress line on standard error, rewritten in place."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr is not None
        self.width = 0

    def __call__(self, event: ProgressEvent) -> None:
        if not self.enabled:
            return
        objective = f"{event.objective:.3f} s" if event.objective != float("inf") else "-"
        gap = f"{event.gap:.1%}" if event.gap != float("inf") else "-"
        text = (
            f"[{event.elapsed:7.2f} s] {event.phase:9s} makespan {objective}  "
            f"bound {event.bound:.3f} s  gap {gap}"
        )
        pad = max(0, self.width - len(text))
        sys.stderr.write("\r" + text + " " * pad)
        sys.stderr.flush()
        self.width = len(text)

    def close(self) -> None:
        if self.enabled and self.width:
            sys.stderr.write("\n")
            sys.stderr.flush()


def run(args: argparse.Namespace) -> int:
    """Run ``cpfleet solve`` with parsed ``args``; returns the exit status."""
    from cpfleet.loading import load_mission
    from cpfleet.pddl.problem_writer import write_problem
    from cpfleet.solve import domain_flavour, solve

    if args.time_limit <= 0:
        raise CpfleetInputError(f"--time-limit must be > 0, got {args.time_limit}")
    if args.workers is not None and args.workers < 1:
        raise CpfleetInputError(f"--workers must be >= 1, got {args.workers}")
    if args.domain is not None and not args.domain.is_file():
        raise FileNotFoundError(2, "no such file", str(args.domain))
    mission = load_mission(args.mission, robots=args.robots)
    flavour = domain_flavour(args.domain) if args.domain is not None else "cpfleet"
    line = _ProgressLine(not args.quiet)
    try:
        result = solve(
            mission,
            mode=args.mode,
            time_limit=args.time_limit,
            seed=args.seed,
            workers=args.workers,
            deterministic=args.deterministic,
            progress=line,
            domain=args.domain,
        )
    finally:
        line.close()

    if args.problem_out is not None:
        write_problem(mission, args.problem_out, flavour=flavour)
    if result.plan is not None:
        if args.plan_out == "-":
            sys.stdout.write(result.plan_text())
        else:
            result.write_plan(args.plan_out)
    if args.report_out is not None:
        args.report_out.write_text(result.to_json() + "\n", encoding="utf-8")
    plots: list[Path] = []
    if args.plot_out is not None and result.plan is not None:
        from cpfleet.plotting import save_solution_plots

        plots = save_solution_plots(mission, result, args.plot_out)
    if not args.quiet:
        _print_summary(result, args)
        for path in plots:
            print(f"plot      written to {path}")
    if result.plan is None or result.plan_valid is False:
        return 1
    return 0


def _print_summary(result: Result, args: argparse.Namespace) -> None:
    out = sys.stderr if args.plan_out == "-" else sys.stdout
    print(result.summary(), file=out)
    if result.plan is not None and args.plan_out != "-":
        print(f"plan      written to {args.plan_out}", file=out)
    if result.plan_valid is False and result.check_report:
        print(result.check_report, file=out)
