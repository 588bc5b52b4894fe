"""``cpfleet simulate``: execute a timed plan in the kinematic simulator.

::

    cpfleet simulate MISSION PLAN [--robots R] [--domain D] [--current U,V]
                     [--seed S] [--fault SPEC ...] [--replan] [--time-limit S]
                     [--step H] [--report-out FILE.json] [--plot-out DIR] [--quiet]

MISSION is resolved as for ``cpfleet solve`` (a preset name, a ``.json`` or
``.pddl`` mission file); PLAN is a timed-plan file (``-``: standard input).
``--current`` is the sea current in m/s, ``--seed`` turns on the seeded random
perturbation, ``--fault`` injects a fault (repeatable)::

    battery:VEHICLE:FACTOR[@TIME]    the battery drains FACTOR times faster from TIME s
    delay:PATTERN:FACTOR[:COUNT]     matching actions take FACTOR times longer

With ``--replan`` the dispatcher replans the remaining goals when the
execution deviates from the plan (``--time-limit`` seconds per replan).
``--domain`` checks the plan against a PDDL domain first and records the
verdict.  The JSON report holds at least ``planned_makespan``,
``executed_makespan``, ``replans``, ``goals_achieved``, ``goals_lost`` and
``min_energy_margin``; ``--plot-out`` writes the map with the trajectories,
the Gantt chart of the executed actions and the energy and storage profiles.

The domain, the report file and the plot folder are checked before the
simulation starts (exit 2 when one cannot be used); the report is written
atomically.

Exit status: 0 when every goal was achieved and no battery ran dry, 1
otherwise, 2 on bad input, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from cpfleet.exceptions import CpfleetInputError

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``simulate`` sub-command to ``subparsers``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "simulate",
        help="execute a timed plan in the kinematic simulator",
        description="Execute a timed plan with sea current, perturbation and faults; "
        "optionally replan when the execution deviates from the plan.",
    )
    p.add_argument("mission", metavar="MISSION", help="preset name, .json or .pddl mission file")
    p.add_argument("plan", metavar="PLAN", help="timed-plan file ('-' for standard input)")
    p.add_argument("--robots", type=int, default=None, help="number of AUVs")
    p.add_argument(
        "--domain", type=Path, default=None, help="PDDL domain to check the plan against first"
    )
    p.add_argument(
        "--current",
        default="0,0",
        metavar="U,V",
        help="sea current in m/s (default 0,0; a negative U needs --current=-0.05,0)",
    )
    p.add_argument("--seed", type=int, default=None, help="seed of the random perturbation")
    p.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="SPEC",
        help="inject a fault: battery:VEHICLE:FACTOR[@TIME] or delay:PATTERN:FACTOR[:COUNT]",
    )
    p.add_argument("--replan", action="store_true", help="replan when the execution deviates")
    p.add_argument(
        "--time-limit", type=float, default=2.0, metavar="S", help="seconds per replan (default 2)"
    )
    p.add_argument("--step", type=float, default=None, metavar="H", help="time step in seconds")
    p.add_argument("--report-out", type=Path, default=None, metavar="FILE.json")
    p.add_argument("--plot-out", type=Path, default=None, metavar="DIR")
    p.add_argument("--quiet", action="store_true", help="no summary output")
    p.set_defaults(func=run)


def _read_plan(spec: str) -> Any:
    from cpfleet.plan.timed_plan import parse_plan, read_plan

    if spec == "-":
        return parse_plan(sys.stdin.read(), "<stdin>")
    return read_plan(spec)


def _check(
    domain: Path, mission: Any, plan: Any, spec: str | None
) -> tuple[bool | None, str | None]:
    """The checker's verdict on ``plan`` under ``domain`` (``None`` when unavailable).

    For a ``.pddl`` MISSION ``spec`` the plan is checked against that file as
    given, less only the objects cpfleet ignores and the facts about them
    (:func:`~cpfleet.pddl.problem_reader.read_clean_problem`); otherwise
    against the problem written from ``mission``.
    """
    try:
        from cpfleet.checker import check_plan
        from cpfleet.loading import problem_file
        from cpfleet.pddl.problem_reader import read_clean_problem
        from cpfleet.pddl.problem_writer import problem_to_pddl
        from cpfleet.pipeline import domain_flavour
    except ImportError:
        return None, "the plan checker is not available"
    user_problem = problem_file(spec)
    if user_problem is not None:
        problem = read_clean_problem(user_problem).text
    else:
        problem = problem_to_pddl(mission, flavour=domain_flavour(domain))
    result = check_plan(domain, problem, plan)
    return bool(result.valid), None if result.valid else result.report(5)


def _check_files(args: argparse.Namespace) -> None:
    """Check the domain and every output location before simulating."""
    from cpfleet.cli.solve_cmd import check_domain_file
    from cpfleet.files import check_distinct_paths, check_output_folder, check_output_path

    if args.report_out is not None:
        check_output_path(args.report_out, "--report-out")
    if args.plot_out is not None:
        check_output_folder(args.plot_out, "--plot-out")
    inputs: dict[str, str | Path | None] = {"--domain": args.domain}
    if args.plan != "-":
        inputs["PLAN"] = args.plan
    if Path(args.mission).exists():
        inputs["MISSION"] = args.mission
    check_distinct_paths(inputs, {"--report-out": args.report_out})
    if args.domain is not None:
        check_domain_file(args.domain)


def run(args: argparse.Namespace) -> int:
    """Run ``cpfleet simulate`` with parsed ``args``; returns the exit status."""
    from cpfleet.files import write_text_atomic
    from cpfleet.loading import load_mission
    from cpfleet.simulator import EventKind, execute, parse_current, parse_fault

    if args.time_limit <= 0:
        raise CpfleetInputError(f"--time-limit must be > 0, got {args.time_limit}")
    if args.step is not None and not args.step > 0:
        raise CpfleetInputError(f"--step must be > 0, got {args.step}")
    _check_files(args)
    mission = load_mission(args.mission, robots=args.robots)
    plan = _read_plan(args.plan)
    if len(plan) == 0:
        raise CpfleetInputError(f"{args.plan}: the plan has no actions")
    current = parse_current(args.current)
    faults = [parse_fault(spec) for spec in args.fault]
    valid: bool | None = None
    check_report: str | None = None
    if args.domain is not None:
        valid, check_report = _check(args.domain, mission, plan, args.mission)
    report = execute(
        mission,
        plan,
        replan=args.replan,
        current=current,
        faults=faults,
        seed=args.seed,
        time_limit=args.time_limit,
        step=args.step,
    )
    data = report.to_dict(events=True, actions=False)
    data["plan_file"] = args.plan
    data["current"] = [current.u, current.v]
    data["faults"] = [str(f) for f in faults]
    data["seed"] = args.seed
    if args.domain is not None:
        data["domain"] = str(args.domain)
        data["plan_valid"] = valid
        if check_report:
            data["check_report"] = check_report
    if args.report_out is not None:
        write_text_atomic(args.report_out, json.dumps(data, indent=2) + "\n")
    written: list[Path] = []
    if args.plot_out is not None:
        import matplotlib

        matplotlib.use("Agg")
        from cpfleet.plotting import save_solution_plots

        written = save_solution_plots(mission, report, args.plot_out)
    depleted = report.simulation.events_of(EventKind.ENERGY_DEPLETED)
    if not args.quiet:
        _print_summary(data, report, written)
    return 0 if not report.goals_lost and not depleted else 1


def _print_summary(data: dict[str, Any], report: Any, written: list[Path]) -> None:
    margin = data["min_energy_margin"]
    lines = [
        f"mission {data['mission']}: planned {data['planned_makespan']:.1f} s, "
        f"executed {data['executed_makespan']:.1f} s",
        f"goals: {data['goals_achieved']} achieved, {data['goals_lost']} lost "
        f"of {data['goals_total']}",
        f"replans: {data['replans']} ({data['replans_adopted']} adopted); "
        f"min energy margin {margin if margin is None else format(margin, '.2f')}",
        f"events: {data['errors']} errors, {data['warnings']} warnings",
    ]
    if "plan_valid" in data:
        verdict = {True: "valid", False: "INVALID", None: "not checked"}[data["plan_valid"]]
        lines.append(f"plan under {data['domain']}: {verdict}")
    for r in report.replans:
        lines.append(f"  replan at {r.time:.1f} s ({r.cause}, {r.status}): {r.detail}")
    for e in report.simulation.errors[:10]:
        lines.append(f"  {e}")
    if len(report.simulation.errors) > 10:
        lines.append(f"  ... {len(report.simulation.errors) - 10} more errors")
    for path in written:
        lines.append(f"wrote {path}")
    print("\n".join(lines))
