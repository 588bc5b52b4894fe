"""``cpfleet simulate``: execute a timed plan in the kinematic simulator.

::

    cpfleet simulate MISSION PLAN [--robots R] [--domain D]
                     [--current U,V | --current-field FILE]
                     [--seed S] [--fault SPEC ...] [--replan [--replan-forecast]]
                     [--replanner solve|heuristic] [--time-limit S]
                     [--step H] [--report-out FILE.json] [--plot-out DIR]
                     [--plot-format png|svg|pdf] [--report-html FILE.html] [--quiet]

MISSION is resolved as for ``cpfleet solve`` (a preset name, a ``.json`` or
``.pddl`` mission file); PLAN is a timed-plan file (``-``: standard input).
``--current`` is the sea current in m/s (``--current -0.05,0`` works without
``=``), ``--current-field`` a current field file (a CSV or JSON grid of
``x,y,u,v``, :mod:`cpfleet.currents`), ``--seed`` turns on the seeded random
perturbation, ``--fault`` injects a fault (repeatable)::

    battery:VEHICLE:FACTOR[@TIME]    the battery drains FACTOR times faster from TIME s
    delay:PATTERN:FACTOR[:COUNT]     matching actions take FACTOR times longer

With ``--replan`` the dispatcher replans the remaining goals when the
execution deviates from the plan (``--time-limit`` seconds per replan);
``--replan-forecast`` makes the replans plan for ``--current`` (a
current-aware plan's current) and the dispatcher expect what each move drains
in it, so that only departures from it trigger replans.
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

Monte Carlo execution (:mod:`cpfleet.simulator.montecarlo`, the ``sim`` extra)::

    cpfleet simulate MISSION PLAN --runs N [--current U,V | --current-field FILE]
                     [--current-sigma S] [--current-spatial-sigma S]
                     [--current-spatial-scale M] [--current-move-sigma S]
                     [--fault SPEC ...] [--replan] [--replanner solve|heuristic]
                     [--replan-forecast] [--seed K] [--scheduler ADDRESS]
                     [--workers W] [--threads]
                     [--report-out FILE.json] [--plot-out FILE.png]

executes the plan ``N`` times on Dask (a local cluster of ``--workers``
processes, or the cluster at ``--scheduler``), run ``i`` in the forecast
current (``--current`` or ``--current-field``) plus an offset ``N(0, S^2)``
per component, optionally plus noise at the nodes of a grid of spacing ``M``
m (varying in space) and per move (varying in time), and with the faults
drawn as specified; a fault may be random, ``p=PROB:SPEC``, and a battery
fault may name the vehicle ``*`` (any AUV) and an onset window ``@T0..T1``.
``--seed`` is then the Monte Carlo seed (default 0); ``--replan-forecast``
makes the replans plan for the forecast current, as a current-aware plan is
made, and the dispatcher expects each move to drain what it drains in the
forecast.  A progress bar goes to standard error; the summary (success rate,
goals lost per run, executed makespan mean, 95th percentile and worst,
replans per run) to standard output; the JSON report holds it with every
run; ``--plot-out`` is then a ``.png``, ``.pdf`` or ``.svg`` file with the
makespan distribution and the success rate.  Exit status 0 when every run
succeeded (every goal achieved, no AUV below its reserve), 1 otherwise.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path
from typing import Any

from cpfleet.cli.arguments import allow_negative_pairs, check_domain_file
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
    p.add_argument(
        "--robots",
        type=int,
        default=None,
        help="number of AUVs (default: the mission's own fleet: a preset's AUVs, as "
        "'cpfleet list' shows, or the AUVs of the mission file)",
    )
    p.add_argument(
        "--domain", type=Path, default=None, help="PDDL domain to check the plan against first"
    )
    p.add_argument(
        "--current",
        default="0,0",
        metavar="U,V",
        help="sea current in m/s (default 0,0; e.g. --current -0.05,0)",
    )
    p.add_argument(
        "--current-field",
        type=Path,
        default=None,
        metavar="FILE",
        help="a current field instead (CSV or JSON grid of x,y,u,v; see cpfleet.currents)",
    )
    allow_negative_pairs(p)
    p.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the random perturbation; with --runs, the Monte Carlo seed (default 0)",
    )
    p.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="SPEC",
        help="inject a fault: battery:VEHICLE:FACTOR[@TIME] or delay:PATTERN:FACTOR[:COUNT]; "
        "with --runs also p=PROB:SPEC, vehicle '*' (any AUV) and @T0..T1 (onset drawn in it)",
    )
    p.add_argument("--replan", action="store_true", help="replan when the execution deviates")
    p.add_argument(
        "--time-limit", type=float, default=2.0, metavar="S", help="seconds per replan (default 2)"
    )
    p.add_argument("--step", type=float, default=None, metavar="H", help="time step in seconds")
    p.add_argument(
        "--report-out",
        type=Path,
        default=None,
        metavar="FILE.json",
        help="write a JSON report of the execution: makespans, goals achieved and lost, "
        "energy margins, events, replans",
    )
    p.add_argument(
        "--plot-out",
        type=Path,
        default=None,
        metavar="DIR",
        help="write the map with the trajectories, the Gantt chart as executed, energy "
        "and storage profiles and planned vs executed time to DIR; with --runs, a .png, "
        ".pdf or .svg file",
    )
    p.add_argument(
        "--plot-format",
        choices=("png", "svg", "pdf"),
        default="png",
        help="file format of the plots in --plot-out DIR (default png; svg keeps text as text)",
    )
    p.add_argument(
        "--report-html",
        type=Path,
        default=None,
        metavar="FILE.html",
        help="write the interactive HTML mission report with the recorded trajectories "
        "(needs the 'report' extra; not with --runs)",
    )
    p.add_argument("--quiet", action="store_true", help="no summary output")
    mc = p.add_argument_group("Monte Carlo execution (the sim extra)")
    mc.add_argument("--runs", type=int, default=None, metavar="N", help="execute N seeded runs")
    mc.add_argument(
        "--current-sigma",
        type=float,
        default=None,
        metavar="S",
        help="std. deviation (m/s) of each component of a run's current offset from the "
        "forecast --current or --current-field (default 0)",
    )
    mc.add_argument(
        "--current-spatial-sigma",
        type=float,
        default=None,
        metavar="S",
        help="std. deviation (m/s) of the current's independent noise at the nodes of a grid "
        "of spacing --current-spatial-scale (a current varying in space; default 0)",
    )
    mc.add_argument(
        "--current-spatial-scale",
        type=float,
        default=None,
        metavar="M",
        help="grid spacing in metres of --current-spatial-sigma (default 1000)",
    )
    mc.add_argument(
        "--current-move-sigma",
        type=float,
        default=None,
        metavar="S",
        help="std. deviation (m/s) of each move's own current variation (in time; default 0)",
    )
    mc.add_argument(
        "--replanner",
        choices=("solve", "heuristic"),
        default="solve",
        help="planner of the replans: cpfleet's solve (default) or its greedy heuristic",
    )
    mc.add_argument(
        "--replan-forecast",
        action="store_true",
        help="replans plan for the forecast --current (as a current-aware plan is made), "
        "and only departures from the forecast trigger them",
    )
    mc.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a running Dask scheduler")
    mc.add_argument("--workers", type=int, default=None, metavar="W", help="local Dask workers")
    mc.add_argument("--threads", action="store_true", help="local Dask workers as threads")
    p.set_defaults(func=run)


def _read_plan(spec: str) -> Any:
    from cpfleet.plan.timed_plan import parse_plan, read_plan

    if spec == "-":
        return parse_plan(sys.stdin.read(), "<stdin>")
    return read_plan(spec)


def _check_files(args: argparse.Namespace) -> None:
    """Check the domain and every output location before simulating."""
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
    outputs = {"--report-out": args.report_out, "--report-html": args.report_html}
    check_distinct_paths(inputs, outputs)
    if args.domain is not None:
        check_domain_file(args.domain)
    if args.report_html is not None:
        from cpfleet.report import require_plotly

        check_output_path(args.report_html, "--report-html")
        require_plotly()


def run(args: argparse.Namespace) -> int:
    """Run ``cpfleet simulate`` with parsed ``args``; returns the exit status."""
    from cpfleet.simulator import (
        EventKind,
        execute,
        heuristic_planner,
        parse_fault,
    )

    if args.time_limit <= 0:
        raise CpfleetInputError(f"--time-limit must be > 0, got {args.time_limit}")
    if args.step is not None and not args.step > 0:
        raise CpfleetInputError(f"--step must be > 0, got {args.step}")
    if args.runs is not None:
        if args.report_html is not None:
            raise CpfleetInputError("--report-html: not with --runs (it reports one execution)")
        return _run_monte_carlo(args)
    _monte_carlo_only(args)
    if args.replan_forecast and not args.replan:
        raise CpfleetInputError("--replan-forecast needs --replan", field="--replan-forecast")
    _check_files(args)
    mission, plan, current, field, valid, check_report = _inputs(args)
    faults = [parse_fault(spec) for spec in args.fault]
    planner: Any = heuristic_planner if args.replanner == "heuristic" else None
    forecast: tuple[float, float] | None = None
    if args.replan_forecast:
        if field is not None:
            raise CpfleetInputError(
                "--replan-forecast takes a uniform --current, not --current-field",
                field="--replan-forecast",
            )
        from cpfleet.simulator.montecarlo import ForecastPlanner

        forecast = (current.u, current.v)
        planner = ForecastPlanner(args.replanner, forecast)
    report = execute(
        mission,
        plan,
        replan=args.replan,
        current=field if field is not None else current,
        faults=faults,
        seed=args.seed,
        time_limit=args.time_limit,
        step=args.step,
        planner=planner,
        forecast=forecast,
    )
    data = report.to_dict(events=True, actions=False)
    data["plan_file"] = args.plan
    data["current"] = [current.u, current.v] if field is None else None
    data["current_field"] = None if field is None else str(args.current_field)
    data["faults"] = [str(f) for f in faults]
    data["seed"] = args.seed
    _write_report(args, data, valid, check_report)
    written: list[Path] = []
    if args.plot_out is not None:
        import matplotlib

        matplotlib.use("Agg")
        from cpfleet.plotting import save_solution_plots

        written = save_solution_plots(
            report, mission, args.plot_out, fmt=args.plot_format, faults=faults
        )
    if args.report_html is not None:
        from cpfleet.cli.report_cmd import write_execution_report

        write_execution_report(
            args.report_html,
            mission,
            plan,
            report,
            mission_spec=args.mission,
            plan_spec=args.plan,
            domain=args.domain,
        )
        written.append(args.report_html)
    depleted = report.simulation.events_of(EventKind.ENERGY_DEPLETED)
    if not args.quiet:
        _print_summary(data, report, written)
    return 0 if not report.goals_lost and not depleted else 1


def _print_summary(data: dict[str, Any], report: Any, written: list[Path]) -> None:
    from cpfleet.result import cut_text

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
        cut = f"; {cut_text(r.clock_cuts)}" if r.clock_cuts else ""
        lines.append(f"  replan at {r.time:.1f} s ({r.cause}, {r.status}): {r.detail}{cut}")
    for e in report.simulation.errors[:10]:
        lines.append(f"  {e}")
    if len(report.simulation.errors) > 10:
        lines.append(f"  ... {len(report.simulation.errors) - 10} more errors")
    for path in written:
        lines.append(f"wrote {path}")
    print("\n".join(lines))


def _write_report(
    args: argparse.Namespace, data: dict[str, Any], valid: bool | None, check_report: str | None
) -> None:
    """Add the ``--domain`` verdict to ``data`` and write it to ``--report-out``, if given."""
    from cpfleet.files import write_text_atomic

    if args.domain is not None:
        data["domain"] = str(args.domain)
        data["plan_valid"] = valid
        if check_report:
            data["check_report"] = check_report
    if args.report_out is not None:
        write_text_atomic(args.report_out, json.dumps(data, indent=2) + "\n")


def _monte_carlo_only(args: argparse.Namespace) -> None:
    """Refuse the Monte Carlo options without ``--runs``."""
    given = [
        option
        for option, value in (
            ("--current-sigma", args.current_sigma),
            ("--current-spatial-sigma", args.current_spatial_sigma),
            ("--current-spatial-scale", args.current_spatial_scale),
            ("--current-move-sigma", args.current_move_sigma),
            ("--scheduler", args.scheduler),
            ("--workers", args.workers),
            ("--threads", args.threads or None),
        )
        if value is not None
    ]
    if given:
        raise CpfleetInputError(
            f"{given[0]} needs --runs N (Monte Carlo execution)", field=given[0]
        )


def _run_monte_carlo(args: argparse.Namespace) -> int:
    """``cpfleet simulate --runs N``: Monte Carlo execution; returns the exit status."""
    from cpfleet.files import check_distinct_paths, check_output_path
    from cpfleet.simulator.montecarlo import (
        MonteCarloProgressLine,
        monte_carlo,
        parse_random_fault,
    )

    if args.runs < 1:
        raise CpfleetInputError(f"--runs must be >= 1, got {args.runs}", field="--runs")
    sigmas: dict[str, float] = {}
    for option, value in (
        ("--current-sigma", args.current_sigma),
        ("--current-spatial-sigma", args.current_spatial_sigma),
        ("--current-move-sigma", args.current_move_sigma),
    ):
        sigmas[option] = 0.0 if value is None else value
        if not sigmas[option] >= 0 or sigmas[option] == float("inf"):
            raise CpfleetInputError(
                f"{option} must be a finite number >= 0, got {value}", field=option
            )
    scale = 1000.0 if args.current_spatial_scale is None else args.current_spatial_scale
    if not 0 < scale < float("inf"):
        raise CpfleetInputError(
            f"--current-spatial-scale must be a finite number > 0 (metres), got {scale}",
            field="--current-spatial-scale",
        )
    if args.workers is not None and args.workers < 1:
        raise CpfleetInputError(f"--workers must be >= 1, got {args.workers}", field="--workers")
    if args.scheduler is not None and (args.workers is not None or args.threads):
        raise CpfleetInputError(
            "--workers and --threads set up a local cluster; not with --scheduler",
            field="--scheduler",
        )
    try:
        importlib.import_module("distributed")
    except ModuleNotFoundError:
        from cpfleet.simulator.montecarlo import MISSING_DASK

        print(f"cpfleet: error: {MISSING_DASK}", file=sys.stderr)
        return 2
    if args.report_out is not None:
        check_output_path(args.report_out, "--report-out")
    if args.plot_out is not None:
        check_output_path(args.plot_out, "--plot-out")
        if args.plot_out.suffix.lower() not in (".png", ".pdf", ".svg"):
            raise CpfleetInputError(
                f"--plot-out {args.plot_out}: with --runs, a .png, .pdf or .svg file",
                field="--plot-out",
            )
    inputs: dict[str, str | Path | None] = {"--domain": args.domain}
    if args.plan != "-":
        inputs["PLAN"] = args.plan
    if Path(args.mission).exists():
        inputs["MISSION"] = args.mission
    if getattr(args, "current_field", None) is not None:
        inputs["--current-field"] = args.current_field
    check_distinct_paths(inputs, {"--report-out": args.report_out, "--plot-out": args.plot_out})
    if args.domain is not None:
        check_domain_file(args.domain)
    mission, plan, current, field, valid, check_report = _inputs(args)
    faults = [parse_random_fault(spec) for spec in args.fault]
    result = monte_carlo(
        mission,
        plan,
        runs=args.runs,
        current=current if field is None else field,
        current_sigma=sigmas["--current-sigma"],
        spatial_sigma=sigmas["--current-spatial-sigma"],
        spatial_scale=scale,
        move_sigma=sigmas["--current-move-sigma"],
        faults=faults,
        replan=args.replan,
        seed=0 if args.seed is None else args.seed,
        planner=args.replanner,
        replan_forecast=args.replan_forecast,
        time_limit=args.time_limit,
        step=args.step,
        scheduler=args.scheduler,
        workers=args.workers,
        processes=not args.threads,
        progress=None if args.quiet else MonteCarloProgressLine(),
    )
    data = result.to_dict()
    data["plan_file"] = args.plan
    _write_report(args, data, valid, check_report)
    if args.plot_out is not None:
        import matplotlib

        matplotlib.use("Agg")
        from cpfleet.plotting.plot_montecarlo import save_monte_carlo_plot

        save_monte_carlo_plot(result, args.plot_out)
    if not args.quiet:
        lines = [result.report()]
        if valid is not None:
            lines.append(f"plan under {args.domain}: {'valid' if valid else 'INVALID'}")
        lines.extend(f"wrote {p}" for p in (args.report_out, args.plot_out) if p is not None)
        print("\n".join(lines))
    return 0 if result.successes == len(result.runs) else 1


# ---------------------------------------------------------------------------
# the current arguments
# ---------------------------------------------------------------------------


def read_current_field(args: argparse.Namespace) -> Any:
    """The :class:`~cpfleet.currents.CurrentField` of ``--current-field``, or ``None``.

    Raises
    ------
    CpfleetInputError
        When both ``--current`` (other than still water) and
        ``--current-field`` are given, or the file is malformed.
    """
    path = getattr(args, "current_field", None)
    if path is None:
        return None
    from cpfleet.simulator import parse_current

    if parse_current(args.current).speed > 0:
        raise CpfleetInputError(
            "--current-field: give either --current or --current-field", field="--current-field"
        )
    from cpfleet.currents import CurrentField

    return CurrentField.from_file(path)


def _inputs(
    args: argparse.Namespace,
) -> tuple[Any, Any, Any, Any, bool | None, str | None]:
    """The mission, the plan (not empty), the current and current field, and the
    check against ``--domain`` (``(None, None)`` without one)."""
    from cpfleet.cli.verdict import plan_verdict
    from cpfleet.loading import load_mission
    from cpfleet.simulator import parse_current

    mission = load_mission(args.mission, robots=args.robots)
    plan = _read_plan(args.plan)
    if len(plan) == 0:
        raise CpfleetInputError(f"{args.plan}: the plan has no actions")
    current = parse_current(args.current)
    field = read_current_field(args)
    valid: bool | None = None
    check_report: str | None = None
    if args.domain is not None:
        valid, check_report = plan_verdict(args.domain, mission, plan, args.mission)
    return mission, plan, current, field, valid, check_report
