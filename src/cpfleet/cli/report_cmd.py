"""``cpfleet report``: write the interactive HTML mission report of a plan.

::

    cpfleet report MISSION PLAN [--robots R] [--domain D] [--simulation SIM.json]
                   [--out report.html] [--plotly-js FILE.js] [--quiet]

MISSION is resolved as for ``cpfleet solve``; PLAN is a timed-plan file
(``-``: standard input).  The plan is checked against ``--domain`` (cpfleet's
bundled domain by default) and the mission's problem (for a ``.pddl`` MISSION
that file as given), and the header says the verdict and the domain.  The
status, mode and bound come from the plan file's header, as ``cpfleet solve``
writes it; a plan from elsewhere has none, and the report says they are
unknown.  ``--simulation`` adds an execution: the JSON report of
``cpfleet simulate --report-out`` (planned and executed makespans, replans,
lost goals, events; the executed actions when the file has them).  That file
holds no trajectories, so the time slider then follows the plan; ``cpfleet
simulate --report-html`` writes a report with the recorded trajectories.

The page (default ``report.html``) is one self-contained HTML file: plotly.js
is inlined, so it opens from disk in a browser without network access.  It
needs the ``report`` extra (``pip install 'cpfleet[report]'``).  ``--plotly-js``
inlines another plotly.js bundle of the same version instead of plotly's full
one, such as npm's ``plotly.js-basic-dist-min`` (every trace type the report
uses, a quarter of the size; it opens faster).

Every input is read and the output location checked before the report is
built (exit 2 when one cannot be used); the page is written atomically.

Exit status: 0 when the report was written for a valid plan, 1 when it was
written for a plan that fails its check, 2 on bad input, 130 when interrupted.

:func:`write_result_report` and :func:`write_execution_report` are what
``cpfleet solve --report-html`` and ``cpfleet simulate --report-html`` call.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cpfleet.cli.arguments import check_domain_file
from cpfleet.exceptions import CpfleetInputError

if TYPE_CHECKING:
    from cpfleet.mission import Mission
    from cpfleet.plan.timed_plan import TimedPlan
    from cpfleet.report import Headline
    from cpfleet.result import Result
    from cpfleet.simulator.report import ExecutionReport

__all__ = [
    "DEFAULT_REPORT_FILE",
    "read_simulation",
    "register",
    "run",
    "write_execution_report",
    "write_result_report",
]

#: Where the report goes without ``--out``.
DEFAULT_REPORT_FILE = "report.html"


def register(subparsers: Any) -> None:
    """Add the ``report`` sub-command to ``subparsers``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "report",
        help="write an interactive HTML mission report of a plan",
        description="Write one self-contained HTML page with the mission map, the plan's "
        "Gantt chart, the energy and storage profiles and, with --simulation, the "
        "execution; it opens from disk in a browser.",
    )
    p.add_argument("mission", metavar="MISSION", help="preset name, .json or .pddl mission file")
    p.add_argument("plan", metavar="PLAN", help="timed-plan file ('-' for standard input)")
    p.add_argument(
        "--robots",
        type=int,
        default=None,
        help="number of AUVs (default: the mission's own fleet), as given to cpfleet solve",
    )
    p.add_argument(
        "--domain",
        type=Path,
        default=None,
        help="PDDL domain to check the plan against (default: cpfleet's domain)",
    )
    p.add_argument(
        "--simulation",
        type=Path,
        default=None,
        metavar="SIM.json",
        help="the JSON report of 'cpfleet simulate --report-out' for this plan",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path(DEFAULT_REPORT_FILE),
        metavar="FILE.html",
        help=f"the HTML file to write (default {DEFAULT_REPORT_FILE})",
    )
    p.add_argument(
        "--plotly-js",
        type=Path,
        default=None,
        metavar="FILE.js",
        help="inline this plotly.js bundle instead of plotly's full one (same version; "
        "e.g. the basic bundle, a quarter of the size)",
    )
    p.add_argument("--quiet", action="store_true", help="no output")
    p.set_defaults(func=run)


def _check_files(args: argparse.Namespace) -> None:
    """Check the output location, the inputs and the report extra before any work."""
    from cpfleet.files import check_distinct_paths, check_output_path
    from cpfleet.report import require_plotly

    check_output_path(args.out, "--out")
    inputs: dict[str, str | Path | None] = {
        "--domain": args.domain,
        "--simulation": args.simulation,
        "--plotly-js": args.plotly_js,
    }
    if args.plan != "-":
        inputs["PLAN"] = args.plan
    if Path(args.mission).exists():
        inputs["MISSION"] = args.mission
    check_distinct_paths(inputs, {"--out": args.out})
    if args.domain is not None:
        check_domain_file(args.domain)
    require_plotly()


def _read_plan_text(spec: str) -> tuple[str, str]:
    """``(text, source)`` of the PLAN argument."""
    if spec == "-":
        return sys.stdin.read(), "<stdin>"
    path = Path(spec)
    if path.is_dir():
        raise CpfleetInputError(f"PLAN {spec}: is a directory, not a timed-plan file")
    return path.read_text(encoding="utf-8"), spec


def _header_lines(text: str) -> list[str]:
    """The plan file's leading ``;`` comment lines, without the ``;``."""
    lines = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line:
            continue
        if not line.startswith(";"):
            break
        lines.append(line.lstrip(";").strip())
    return lines


def read_simulation(path: Path) -> Any:
    """The execution recorded in ``path`` (the JSON of ``cpfleet simulate --report-out``).

    Raises
    ------
    CpfleetInputError
        When the file is not JSON or not such a report, naming the line or field.
    """
    from cpfleet.report import Execution

    if path.is_dir():
        raise CpfleetInputError(f"--simulation {path}: is a directory, not a JSON file")
    text = path.read_text(encoding="utf-8")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CpfleetInputError(
            f"not JSON: {exc.msg}", source=path, line=exc.lineno, column=exc.colno
        ) from None
    return Execution.from_dict(data, str(path))


def _domain_name(domain: Path) -> str:
    from cpfleet.pddl.domain import read_domain

    return read_domain(domain).name


def _checked_headline(
    mission: Mission,
    plan: TimedPlan,
    header: list[str],
    mission_spec: str,
    domain: Path | None,
) -> Headline:
    """The headline of ``plan`` with the checker's verdict under ``domain`` (default cpfleet's)."""
    from cpfleet.cli.verdict import plan_verdict
    from cpfleet.loading import problem_file
    from cpfleet.report import Headline
    from cpfleet.resources import domain_path

    checked_domain = domain if domain is not None else domain_path()
    valid, check_report = plan_verdict(checked_domain, mission, plan, mission_spec)
    user_problem = problem_file(mission_spec)
    checked = (
        f"problem file {user_problem}"
        if user_problem is not None
        else f"the problem written from mission {mission.name}"
    )
    return Headline.from_plan(
        mission,
        plan,
        header=header,
        plan_valid=valid,
        domain=_domain_name(checked_domain),
        checked_problem=checked,
        check_report=check_report,
    )


def run(args: argparse.Namespace) -> int:
    """Run ``cpfleet report`` with parsed ``args``; returns the exit status."""
    from cpfleet.loading import load_mission
    from cpfleet.plan.timed_plan import parse_plan
    from cpfleet.report import write_report

    _check_files(args)
    mission = load_mission(args.mission, robots=args.robots)
    text, source = _read_plan_text(args.plan)
    plan = parse_plan(text, source)
    if len(plan) == 0:
        raise CpfleetInputError(f"{source}: the plan has no actions")
    execution = read_simulation(args.simulation) if args.simulation is not None else None
    if execution is not None:
        execution.check_mission(mission)
    headline = _checked_headline(mission, plan, _header_lines(text), args.mission, args.domain)
    valid = headline.plan_valid
    try:
        write_report(
            args.out,
            mission,
            plan,
            simulation=execution,
            headline=headline,
            plotly_js=args.plotly_js,
        )
    except CpfleetInputError as exc:
        raise exc.with_source(source) if exc.source is None else exc from None
    if not args.quiet:
        print(
            f"plan      {headline.verdict} ({len(plan)} actions, "
            f"makespan {headline.makespan:.3f} s)"
        )
        print(f"report    written to {args.out}")
    return 1 if valid is False else 0


def write_result_report(path: Path, mission: Mission, result: Result) -> bool:
    """Write the report of a solve's result (``cpfleet solve --report-html``).

    Returns ``False`` (and writes nothing) when the result has no plan.
    """
    from cpfleet.report import write_report

    if result.plan is None or len(result.plan) == 0:
        return False
    write_report(path, mission, result)
    return True


def write_execution_report(
    path: Path,
    mission: Mission,
    plan: TimedPlan,
    report: ExecutionReport,
    *,
    mission_spec: str,
    plan_spec: str,
    domain: Path | None = None,
) -> None:
    """Write the report of an execution (``cpfleet simulate --report-html``).

    The plan is checked as by ``cpfleet report`` (against ``domain``, by
    default cpfleet's), the plan file's header gives the status and bound,
    and the map's markers follow the recorded trajectories.
    """
    from cpfleet.report import write_report

    header: list[str] = []
    if plan_spec != "-":
        header = _header_lines(Path(plan_spec).read_text(encoding="utf-8"))
    headline = _checked_headline(mission, plan, header, mission_spec, domain)
    write_report(path, mission, plan, simulation=report, headline=headline)
