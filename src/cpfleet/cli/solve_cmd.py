"""``cpfleet solve``: plan a mission and write the timed plan.

::

    cpfleet solve [MISSION] [--domain D] [--robots R] [--mode ga|allocate|joint]
                  [--time-limit S] [--seed N] [--workers W] [--[no-]deterministic]
                  [--no-ceiling] [--plan-out FILE] [--exact-plan FILE] [--report-out FILE.json]
                  [--problem-out FILE.pddl]
                  [--plot-out DIR] [--plot-format png|svg|pdf] [--report-html FILE.html]
                  [--energy-model safe|domain] [--energy-margin F]
                  [--current U,V | --current-field FILE] [--quiet]

``--energy-model safe`` (the default) keeps every vehicle at or above the
navigation reserve in still water (a refuel from ``p`` needs ``d(p, dock) *
rate + reserve``); ``domain`` plans with the published conditions only.
``--energy-margin F`` holds back ``F`` of each capacity beyond the reserve.
``--current U,V`` (``--current -0.05,0`` works without ``=``) or
``--current-field FILE`` plans the current-aware mission
(:func:`cpfleet.currents.current_aware_mission`); the plan is then checked
against, and ``--problem-out`` writes, the problem of that mission, with its
direction-dependent distances.

``--mode ga`` (goal allocation; ``allocate`` is the same mode) allocates the
goals to AUVs first and then schedules each AUV's share with CP-SAT;
``--mode joint`` lets CP-SAT choose the allocation as well.

MISSION is a preset name, a ``.json`` or ``.pddl`` mission file, or nothing
for the bundled default preset.  The timed plan is written to ``plan.txt`` in
the current folder unless ``--plan-out`` names another file (``-`` prints it
on standard output).  ``--domain`` names the PDDL domain the plan must be
valid under (cpfleet's bundled domain by default; with the published
``domain_surface_auvs`` file the problem is written in the ``icaps2019``
flavour).  The plan is checked against that domain and, for a ``.pddl``
MISSION, against that file as given (less only the objects of types the
domain lacks, and the facts about them, which cpfleet ignores with a warning;
the summary and the report's ``checked_problem`` say so), otherwise against
the problem written from the mission.  ``--problem-out`` writes the problem
the plan was checked against: for a ``.pddl`` MISSION the file's cleaned copy
(the file itself when nothing was ignored), otherwise the mission written for
the domain.  A live progress line (elapsed time, best makespan, bound,
gap) goes to standard error unless ``--quiet``.

Before any solving, every input is read and every output location checked:
a missing, unreadable or malformed ``--domain``, an output in a folder that
does not exist or is not writable, an output path that is a directory or
empty, and an output path that is the same file as an input or as another
output (after resolving symbolic links) are errors (exit 2).  Outputs are
written atomically (a temporary file in the same folder, then renamed), so an
interrupted or failed run never leaves a half-written file.  When no plan is
found the ``--plan-out`` file is not touched: an old file there stays as it
was, standard error says ``no plan: PATH left unchanged`` and the JSON report
says ``"plan_written": false``.

The time limit counts from the moment the command starts reading its inputs
(so parsing a large PDDL problem is part of it) to the moment the plan is
written; the search stops early enough for export, check and output to fit.
``--no-ceiling`` makes the limit a size only: every stage does the work the
limit gives it, however long it takes, so the plan is the same on any machine
and the run may take longer than the limit on a slow or busy one.

SIGINT (Ctrl-C) or SIGTERM stops the search within a second; the best plan
found so far is exported, checked and written like any result, with status
``interrupted``, and the exit status is 130 (nothing is written when there is
no plan yet).  A second signal abandons the run at once.

Exit status: 0 with a valid plan, 1 when no plan was found (infeasible or
unknown) or the plan failed its check, 2 on bad input, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from cpfleet.cli.arguments import allow_negative_pairs, check_domain_file
from cpfleet.exceptions import CpfleetInputError
from cpfleet.result import ProgressEvent, Result, Status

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
    p.add_argument(
        "--robots",
        type=int,
        default=None,
        help="number of AUVs (default: the mission's own fleet: a preset's AUVs, as "
        "'cpfleet list' shows, or the AUVs of the mission file)",
    )
    p.add_argument(
        "--mode",
        choices=("ga", "allocate", "joint"),
        default="ga",
        help="ga (or allocate, the same): goal allocation first, then CP-SAT schedules "
        "each AUV's goals; joint: CP-SAT also chooses the allocation (default ga)",
    )
    p.add_argument(
        "--time-limit", type=float, default=30.0, metavar="S", help="seconds (default 30)"
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="CP-SAT workers with --no-deterministic (default: 2)",
    )
    p.add_argument(
        "--deterministic",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="reproducible search (the default): every stage counts work, not seconds, and "
        "CP-SAT runs one worker; --no-deterministic gives CP-SAT --workers workers and the "
        "seconds left",
    )
    p.add_argument(
        "--no-ceiling",
        dest="ceiling",
        action="store_false",
        help="the time limit only sizes each stage's work and no stage is cut by the clock, "
        "so the plan is the same on any machine; the solve may then take longer than "
        "--time-limit (needs --deterministic)",
    )
    p.add_argument(
        "--plan-out",
        default=DEFAULT_PLAN_FILE,
        metavar="FILE",
        help=f"timed plan file (default {DEFAULT_PLAN_FILE}; '-' for standard output)",
    )
    p.add_argument(
        "--exact-plan",
        type=Path,
        default=None,
        metavar="FILE",
        help="also write the plan with exact durations (rationals p/q where no decimal "
        "is exact), which unified-planning's validator accepts without tolerance; the "
        "--plan-out plan keeps 3 decimals for VAL",
    )
    p.add_argument(
        "--report-out",
        type=Path,
        default=None,
        metavar="FILE.json",
        help="write a JSON report of the solve: status, makespan, bound, gap, the "
        "parameters, allocation and plan",
    )
    p.add_argument(
        "--problem-out",
        type=Path,
        default=None,
        metavar="FILE.pddl",
        help="write the problem the plan was checked against (for a .pddl MISSION: that "
        "file, less the objects of unknown types cpfleet ignored and their facts)",
    )
    p.add_argument(
        "--plot-out",
        type=Path,
        default=None,
        metavar="DIR",
        help="write the mission map (planned routes), Gantt chart, energy and storage "
        "profiles and the anytime curve to DIR",
    )
    p.add_argument(
        "--plot-format",
        choices=("png", "svg", "pdf"),
        default="png",
        help="file format of --plot-out (default png; svg keeps text as text)",
    )
    p.add_argument(
        "--report-html",
        type=Path,
        default=None,
        metavar="FILE.html",
        help="write the interactive HTML mission report (needs the 'report' extra)",
    )
    p.add_argument(
        "--energy-model",
        choices=("safe", "domain"),
        default="safe",
        help="safe (default): no vehicle below the navigation reserve in still water (a "
        "refuel from p needs d(p, dock) * rate + reserve); domain: the published "
        "conditions only",
    )
    p.add_argument(
        "--energy-margin",
        type=float,
        default=0.0,
        metavar="F",
        help="fraction of capacity held back beyond the reserve in every energy "
        "requirement (default 0)",
    )
    currents = p.add_mutually_exclusive_group()
    currents.add_argument(
        "--current",
        default=None,
        metavar="U,V",
        help="plan for a uniform sea current in m/s (e.g. --current -0.05,0.1)",
    )
    currents.add_argument(
        "--current-field",
        type=Path,
        default=None,
        metavar="FILE",
        help="plan for a current field: a CSV or JSON grid of x,y,u,v (see cpfleet.currents)",
    )
    allow_negative_pairs(p)
    p.add_argument("--quiet", action="store_true", help="no summary or progress output")
    p.set_defaults(func=run)


#: Least solve time (s) between two progress lines written to a file or pipe.
PIPED_PROGRESS_INTERVAL = 2.0


class _ProgressLine:
    """A progress line on standard error, rewritten in place.

    On a terminal the line is rewritten in place (``\\r``).  Elsewhere (a log
    file, a pipe) each update shown is a whole line of its own, and fewer are
    shown: the first of each phase, then at most one per
    :data:`PIPED_PROGRESS_INTERVAL` seconds of solve time; the last update, if
    held back, is written when the solve ends.
    """

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr is not None
        self.in_place = self.enabled and sys.stderr.isatty()
        self.width = 0
        self.last_phase: str | None = None
        self.last_elapsed = -float("inf")
        self.held: str | None = None

    def __call__(self, event: ProgressEvent) -> None:
        if not self.enabled:
            return
        objective = f"{event.objective:.3f} s" if event.objective != float("inf") else "-"
        gap = f"{event.gap:.1%}" if event.gap != float("inf") else "-"
        text = (
            f"[{event.elapsed:7.2f} s] {event.phase:9s} makespan {objective}  "
            f"bound {event.bound:.3f} s  gap {gap}"
        )
        if not self.in_place:
            due = event.elapsed - self.last_elapsed >= PIPED_PROGRESS_INTERVAL
            if event.phase != self.last_phase or due:
                sys.stderr.write(text + "\n")
                sys.stderr.flush()
                self.last_phase = event.phase
                self.last_elapsed = event.elapsed
                self.held = None
            else:
                self.held = text
            return
        pad = max(0, self.width - len(text))
        sys.stderr.write("\r" + text + " " * pad)
        sys.stderr.flush()
        self.width = len(text)

    def close(self) -> None:
        if self.in_place and self.width:
            sys.stderr.write("\n")
            sys.stderr.flush()
        elif self.held is not None:
            sys.stderr.write(self.held + "\n")
            sys.stderr.flush()
            self.held = None


def _outputs(args: argparse.Namespace) -> dict[str, str | Path | None]:
    plan_out = None if args.plan_out == "-" else args.plan_out
    return {
        "--plan-out": plan_out,
        "--exact-plan": args.exact_plan,
        "--report-out": args.report_out,
        "--problem-out": args.problem_out,
        "--report-html": args.report_html,
    }


def _check_files(args: argparse.Namespace) -> None:
    """Check every input and output location before solving (see the module docstring)."""
    from cpfleet.files import check_distinct_paths, check_output_folder, check_output_path

    outputs = _outputs(args)
    for option, path in outputs.items():
        if path is not None:
            check_output_path(path, option)
    if args.plot_out is not None:
        check_output_folder(args.plot_out, "--plot-out")
    inputs: dict[str, str | Path | None] = {"--domain": args.domain}
    if args.mission is not None and Path(args.mission).exists():
        inputs["MISSION"] = args.mission
    check_distinct_paths(inputs, outputs)
    if args.domain is not None:
        check_domain_file(args.domain)
    if args.report_html is not None:
        from cpfleet.report import require_plotly

        require_plotly()


def run(args: argparse.Namespace) -> int:
    """Run ``cpfleet solve`` with parsed ``args``; returns the exit status."""
    from cpfleet.files import write_text_atomic
    from cpfleet.loading import load_mission, problem_file
    from cpfleet.pddl.problem_writer import write_problem
    from cpfleet.pipeline import domain_flavour, solve

    if args.time_limit <= 0:
        raise CpfleetInputError(f"--time-limit must be > 0, got {args.time_limit}")
    if args.workers is not None and args.workers < 1:
        raise CpfleetInputError(f"--workers must be >= 1, got {args.workers}")
    if not args.ceiling and not args.deterministic:
        raise CpfleetInputError("--no-ceiling needs --deterministic: the budgets must be work")
    # the time limit counts from here: reading the inputs (a PDDL problem
    # can take seconds to parse) is part of the solve the user waits for
    started = time.perf_counter()
    _check_files(args)
    mission = load_mission(args.mission, robots=args.robots)
    current = _current(args)
    if current is not None:
        # plan (and check, and write with --problem-out) the current-aware mission
        from cpfleet.currents import current_aware_mission

        mission = current_aware_mission(mission, current)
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
            problem=problem_file(args.mission) if current is None else None,
            started=started,
            energy_model=args.energy_model,
            energy_margin=args.energy_margin,
            ceiling=args.ceiling,
        )
    finally:
        line.close()

    plan_written = False
    if result.plan is not None:
        if args.plan_out == "-":
            sys.stdout.write(result.plan_text())
        else:
            result.write_plan(args.plan_out)
            plan_written = True
    elif args.plan_out != "-":
        state = "left unchanged" if Path(args.plan_out).exists() else "not written"
        print(f"cpfleet: no plan: {args.plan_out} {state}", file=sys.stderr)
    exact_written = False
    if args.exact_plan is not None and result.exact_plan is not None:
        result.write_plan(args.exact_plan, exact=True)
        exact_written = True
    if args.problem_out is not None:
        user_problem = problem_file(args.mission) if current is None else None
        if user_problem is not None:
            # the problem the plan was checked against: the user's file as given,
            # less only the objects cpfleet ignored and the facts about them
            from cpfleet.files import write_text_atomic as write_problem_text
            from cpfleet.pddl.problem_reader import read_clean_problem

            write_problem_text(args.problem_out, read_clean_problem(user_problem).text)
        else:
            write_problem(mission, args.problem_out, flavour=flavour)
    if args.report_out is not None:
        report = result.to_dict()
        report["plan_written"] = plan_written
        report["energy_model"] = args.energy_model
        report["energy_margin"] = args.energy_margin
        report["current"] = args.current
        report["current_field"] = None if args.current_field is None else str(args.current_field)
        report["plan_file"] = str(args.plan_out) if plan_written else None
        report["exact_plan_file"] = str(args.exact_plan) if exact_written else None
        write_text_atomic(args.report_out, json.dumps(report, indent=2) + "\n")
    plots: list[Path] = []
    if args.plot_out is not None and result.plan is not None:
        from cpfleet.plotting import save_solution_plots

        plots = save_solution_plots(result, mission, args.plot_out, fmt=args.plot_format)
    html_written = False
    if args.report_html is not None:
        from cpfleet.cli.report_cmd import write_result_report

        html_written = write_result_report(args.report_html, mission, result)
    if not args.quiet:
        _print_summary(result, args)
        for path in plots:
            print(f"plot      written to {path}")
        if html_written:
            print(f"report    written to {args.report_html}")
    if result.status is Status.INTERRUPTED:
        return 130
    if result.plan is None or result.plan_valid is False:
        return 1
    return 0


def _current(args: argparse.Namespace) -> Any:
    """The current ``--current`` or ``--current-field`` gives (``None``: still water)."""
    if args.current_field is not None:
        from cpfleet.currents import CurrentField

        return CurrentField.from_file(args.current_field)
    if args.current is None:
        return None
    from cpfleet.simulator import parse_current

    return parse_current(args.current)


def _print_summary(result: Result, args: argparse.Namespace) -> None:
    out = sys.stderr if args.plan_out == "-" else sys.stdout
    print(result.summary(), file=out)
    if result.plan is not None and args.plan_out != "-":
        print(f"plan      written to {args.plan_out}", file=out)
    if result.plan_valid is False and result.check_report:
        print(result.check_report, file=out)
