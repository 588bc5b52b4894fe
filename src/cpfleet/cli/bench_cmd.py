"""``cpfleet bench``: the paper's evaluation on cpfleet, and a race against other planners.

::

    cpfleet bench paper [--quick] [--out DIR] [--time-limit S] [--workers W]
                        [--only table2,table3,fig5_6,fig8,fig4] [--problems P ...]
                        [--robots N ...] [--regions A..B] [--sweep-robots A..B]
                        [--sweep-time-limit S] [--scheduler ADDRESS] [--threads]
                        [--current U,V ...] [--seed N] [--no-val] [--no-plots]
                        [--[no-]deterministic] [--no-ceiling]
    cpfleet bench peers [--quick] [--out DIR] [--time-limit S] [--workers W]
                        [--missions PRESET:AUVS ...] [--peers kairos,lpg]
                        [--published-domain PATH] [--first-plan] [--kairos-epsilon E]
                        [--current U,V | --current-field FILE]
                        [--seed N] [--no-val]

``paper`` writes, into ``DIR`` (default ``bench-results/paper``), a CSV and a
markdown file per table (``table2``, ``table3``, ``fig5_6``, ``fig8``,
``fig4``), the raw runs (``*_runs.csv``, ``runs.csv``), the Fig. 4 sweep rows
(``fig4_sweep.csv``, streamed as tasks finish, reused by a rerun), PNG figures
and ``paper.md`` with every table.  The Fig. 4 sweep runs on Dask: a local
cluster of ``--workers`` processes, or the cluster at ``--scheduler``.

``peers`` writes ``peers.csv``, ``peers.md`` (with the failure modes seen),
``peers.png``, and every problem and plan file into ``DIR`` (default
``bench-results/peers``).

Exit status: 0 when everything ran, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from cpfleet.cli.arguments import allow_negative_pairs
from cpfleet.exceptions import CpfleetInputError

__all__ = [
    "parse_axis",
    "parse_current",
    "parse_mission_spec",
    "register",
    "run_paper_cmd",
    "run_peers_cmd",
]


def parse_axis(text: str) -> tuple[int, ...]:
    """``"1..30"``, ``"1-5"`` or ``"1,2,8"`` as a tuple of integers.

    Raises
    ------
    CpfleetInputError
        On malformed text or a value below 1.
    """
    values: list[int] = []
    try:
        for part in text.split(","):
            part = part.strip()
            if ".." in part or (part.count("-") == 1 and not part.startswith("-")):
                sep = ".." if ".." in part else "-"
                low, high = (int(x) for x in part.split(sep))
                if high < low:
                    raise ValueError(part)
                values.extend(range(low, high + 1))
            else:
                values.append(int(part))
    except ValueError:
        raise CpfleetInputError(
            f"expected a list like 1..30 or 1,2,8, got {text!r}", field="axis"
        ) from None
    if not values or min(values) < 1:
        raise CpfleetInputError(f"values must be >= 1, got {text!r}", field="axis")
    return tuple(dict.fromkeys(values))


def parse_current(text: str) -> tuple[float, float]:
    """``"U,V"`` (m/s) as a sea current ``(u, v)``.

    Raises
    ------
    CpfleetInputError
        On anything but two finite numbers.
    """
    parts = text.split(",")
    try:
        u, v = (float(p) for p in parts)
    except ValueError:
        raise CpfleetInputError(f"expected a current U,V in m/s, got {text!r}") from None
    if not (math.isfinite(u) and math.isfinite(v)):
        raise CpfleetInputError(f"the current must be finite, got {text!r}")
    return (u, v)


def parse_mission_spec(text: str) -> tuple[str, int]:
    """``PRESET:AUVS`` (``problem_1:2``) as ``(preset, auvs)``.

    Raises
    ------
    CpfleetInputError
        On malformed text or an unknown preset.
    """
    from cpfleet.scenarios import preset_names

    name, sep, count = text.partition(":")
    if not sep:
        raise CpfleetInputError(f"expected PRESET:AUVS, got {text!r}", field="missions")
    if name not in preset_names():
        raise CpfleetInputError(
            f"unknown preset {name!r}; valid presets: {', '.join(preset_names())}",
            field="missions",
        )
    try:
        robots = int(count)
    except ValueError:
        raise CpfleetInputError(f"AUVS must be an integer in {text!r}", field="missions") from None
    if robots < 1:
        raise CpfleetInputError(f"AUVS must be >= 1 in {text!r}", field="missions")
    return name, robots


def register(subparsers: Any) -> None:
    """Add the ``bench`` sub-command (``paper``, ``peers``) to ``subparsers``."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "bench",
        help="run the benchmarks: the paper's evaluation, other planners",
        description="Benchmarks: the paper's Tables 2-3 and Figs. 4-8 measured on cpfleet, "
        "and a race of other temporal planners on the same PDDL.",
    )
    sub = p.add_subparsers(dest="bench_command", metavar="BENCHMARK", parser_class=type(p))
    p.set_defaults(func=lambda _args: _missing(p))

    paper = sub.add_parser("paper", help="Tables 2-3, Figs. 4-6 and 8 of the paper on cpfleet")
    paper.add_argument("--quick", action="store_true", help="a small subset (a few minutes)")
    paper.add_argument("--out", type=Path, default=Path("bench-results/paper"), metavar="DIR")
    paper.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="cpfleet's budget per run (default 60, quick 3)",
    )
    paper.add_argument(
        "--workers",
        type=int,
        default=2,
        metavar="W",
        help="CP-SAT workers per run and Dask workers of the sweep (default 2)",
    )
    paper.add_argument(
        "--only",
        default=None,
        metavar="LIST",
        help="experiments to run: table2,table3,fig5_6,fig8,fig4 (default all)",
    )
    paper.add_argument(
        "--deterministic",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="budgets in deterministic work, so that runs reproduce (default); "
        "--no-deterministic: in seconds, plans may differ between runs",
    )
    paper.add_argument(
        "--no-ceiling",
        dest="ceiling",
        action="store_false",
        help="the time limit only sizes each run's work and no run is cut by the clock, so "
        "the tables are the same on any machine; a run may take longer than --time-limit "
        "(needs --deterministic; the Fig. 4 sweep keeps its ceiling)",
    )
    paper.add_argument("--problems", nargs="+", default=None, metavar="PRESET")
    paper.add_argument(
        "--robots",
        nargs="+",
        type=int,
        default=None,
        metavar="N",
        help="fleet sizes of Table 2 and Figs. 5-6 (default 1 2 3)",
    )
    paper.add_argument(
        "--regions",
        default=None,
        metavar="AXIS",
        help="Fig. 4 regions, e.g. 1..30 (default 1..30, quick 1,3,6,10)",
    )
    paper.add_argument(
        "--sweep-robots",
        default=None,
        metavar="AXIS",
        help="Fig. 4 fleet sizes (default 1..30, quick 1,3)",
    )
    paper.add_argument(
        "--sweep-time-limit",
        type=float,
        default=None,
        metavar="S",
        help="cpfleet's budget per Fig. 4 point (default 10, quick 2)",
    )
    paper.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="address of a running Dask scheduler for the Fig. 4 sweep",
    )
    paper.add_argument(
        "--threads", action="store_true", help="local Dask workers as threads instead of processes"
    )
    paper.add_argument(
        "--current",
        action="append",
        default=None,
        metavar="U,V",
        help="sea current (m/s) of Fig. 8, repeatable (default: 0,0 0.05,0.03 0.15,0.1)",
    )
    paper.add_argument("--seed", type=int, default=0)
    paper.add_argument("--no-val", action="store_true", help="check plans with cpfleet only")
    paper.add_argument("--no-plots", action="store_true", help="write no PNG figures")
    paper.set_defaults(func=run_paper_cmd)

    peers = sub.add_parser("peers", help="race Kairos and LPG-td against cpfleet")
    peers.add_argument("--quick", action="store_true", help="two small missions, 10 s budget")
    peers.add_argument("--out", type=Path, default=Path("bench-results/peers"), metavar="DIR")
    peers.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="budget of every planner run (default 60, quick 10)",
    )
    peers.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="W",
        help="cpfleet's CP-SAT workers and Kairos's threads (default 1)",
    )
    peers.add_argument("--missions", nargs="+", default=None, metavar="PRESET:AUVS")
    peers.add_argument(
        "--peers", default=None, metavar="LIST", help="peers to run: kairos,lpg (default both)"
    )
    peers.add_argument(
        "--published-domain",
        type=Path,
        default=None,
        metavar="PATH",
        help="also race on the published ICAPS 2019 domain file",
    )
    peers.add_argument(
        "--first-plan",
        action="store_true",
        help="peers stop at their first plan (default: anytime)",
    )
    peers.add_argument(
        "--kairos-epsilon",
        type=float,
        default=None,
        metavar="E",
        help="Kairos's --epsilon (default: Kairos's own)",
    )
    peers.add_argument(
        "--current",
        default=None,
        metavar="U,V",
        help="a uniform sea current (m/s): every mission is made current-aware for it",
    )
    peers.add_argument(
        "--current-field",
        type=Path,
        default=None,
        metavar="FILE",
        help="a current field (CSV or JSON grid) instead of --current",
    )
    peers.add_argument("--seed", type=int, default=0)
    allow_negative_pairs(peers)
    peers.add_argument("--no-val", action="store_true", help="check plans with cpfleet only")
    peers.set_defaults(func=run_peers_cmd)


def _missing(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return 2


def _say(text: str) -> None:
    print(text, flush=True)


def _positive(name: str, value: float | None) -> None:
    if value is not None and not value > 0:
        raise CpfleetInputError(f"{name} must be > 0, got {value:g}")


def run_paper_cmd(args: argparse.Namespace) -> int:
    """Run ``cpfleet bench paper``; returns the exit status."""
    from cpfleet.bench.paper import EXPERIMENTS, PaperConfig, run_paper
    from cpfleet.scenarios import preset_names

    _positive("--time-limit", args.time_limit)
    _positive("--sweep-time-limit", args.sweep_time_limit)
    if args.workers < 1:
        raise CpfleetInputError(f"--workers must be >= 1, got {args.workers}")
    if not args.ceiling and not args.deterministic:
        raise CpfleetInputError("--no-ceiling needs --deterministic: the budgets must be work")
    changes: dict[str, Any] = {
        "workers": args.workers,
        "seed": args.seed,
        "use_val": not args.no_val,
        "deterministic": args.deterministic,
        "ceiling": args.ceiling,
    }
    if args.time_limit is not None:
        changes["time_limit"] = args.time_limit
    if args.problems is not None:
        bad = [p for p in args.problems if p not in preset_names()]
        if bad:
            raise CpfleetInputError(
                f"unknown preset(s) {', '.join(bad)}; valid: {', '.join(preset_names())}"
            )
        changes["problems"] = tuple(args.problems)
        changes["fig8_problems"] = tuple(args.problems)
    if args.robots is not None:
        if min(args.robots) < 1:
            raise CpfleetInputError("--robots values must be >= 1")
        changes["robots"] = tuple(args.robots)
    if args.regions is not None:
        changes["sweep_regions"] = parse_axis(args.regions)
    if args.sweep_robots is not None:
        changes["sweep_robots"] = parse_axis(args.sweep_robots)
    if args.sweep_time_limit is not None:
        changes["sweep_time_limit"] = args.sweep_time_limit
    if args.current is not None:
        changes["fig8_currents"] = tuple(parse_current(c) for c in args.current)
    config = PaperConfig.quick(**changes) if args.quick else PaperConfig(**changes)
    experiments = EXPERIMENTS
    if args.only is not None:
        experiments = tuple(e.strip() for e in args.only.split(",") if e.strip())
        bad = [e for e in experiments if e not in EXPERIMENTS]
        if bad:
            raise CpfleetInputError(
                f"unknown experiment(s) {', '.join(bad)}; valid: {', '.join(EXPERIMENTS)}"
            )
    report = run_paper(
        args.out,
        config,
        experiments=experiments,
        scheduler=args.scheduler,
        processes=not args.threads,
        progress=_say,
        plots=not args.no_plots,
    )
    print()
    print(report.markdown.read_text(encoding="utf-8"))
    print(f"written to {report.out} ({report.seconds:.1f} s)")
    return 0


def run_peers_cmd(args: argparse.Namespace) -> int:
    """Run ``cpfleet bench peers``; returns the exit status."""
    from cpfleet.bench.peers import PEER_NAMES, RaceConfig, race

    _positive("--time-limit", args.time_limit)
    _positive("--kairos-epsilon", args.kairos_epsilon)
    if args.workers < 1:
        raise CpfleetInputError(f"--workers must be >= 1, got {args.workers}")
    if args.published_domain is not None and not args.published_domain.is_file():
        raise FileNotFoundError(2, "no such file", str(args.published_domain))
    changes: dict[str, Any] = {
        "workers": args.workers,
        "seed": args.seed,
        "use_val": not args.no_val,
        "anytime": not args.first_plan,
        "published_domain": args.published_domain,
        "kairos_epsilon": args.kairos_epsilon,
    }
    if args.current is not None and args.current_field is not None:
        raise CpfleetInputError("give --current or --current-field, not both")
    if args.current is not None:
        changes["current"] = parse_current(args.current)
    if args.current_field is not None:
        from cpfleet.currents import CurrentField

        changes["current"] = CurrentField.from_file(args.current_field)
    if args.time_limit is not None:
        changes["time_limit"] = args.time_limit
    if args.missions is not None:
        changes["missions"] = tuple(parse_mission_spec(m) for m in args.missions)
    if args.peers is not None:
        names = tuple(n.strip() for n in args.peers.split(",") if n.strip())
        bad = [n for n in names if n not in PEER_NAMES]
        if bad:
            raise CpfleetInputError(
                f"unknown peer(s) {', '.join(bad)}; valid: {', '.join(PEER_NAMES)}"
            )
        changes["peers"] = names
    config = RaceConfig.quick(**changes) if args.quick else RaceConfig(**changes)
    report = race(config, args.out, progress=_say)
    print()
    print(report.markdown.read_text(encoding="utf-8"))
    print(f"written to {args.out} ({report.seconds:.1f} s)")
    return 0
