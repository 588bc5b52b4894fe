"""``cpfleet check DOMAIN PROBLEM PLAN``: check a timed plan with cpfleet's own checker.

Prints the checker's report; the exit status is 0 for a valid plan, 1 for an
invalid one and 2 for input that cannot be read (the CLI frame reports a
:class:`~cpfleet.exceptions.CpfleetInputError` with its file and line).
"""

from __future__ import annotations

import argparse
from fractions import Fraction
from pathlib import Path
from typing import Any

from cpfleet.checker import check_plan, format_value

__all__ = ["register"]


def _tolerance(text: str) -> Fraction:
    try:
        value = Fraction(text.strip())
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def _run(args: argparse.Namespace) -> int:
    result = check_plan(
        args.domain,
        args.problem,
        args.plan,
        epsilon=args.epsilon,
        duration_tolerance=args.duration_tolerance,
        numeric_tolerance=args.numeric_tolerance,
        trace=args.trace,
    )
    print(result.report(max_failures=None if args.all else 50))
    if args.trace and result.trace is not None:
        print("Trace:")
        for step in result.trace:
            print(f"  t={format_value(step.time)}: {'; '.join(step.events)}")
            for fact in step.added:
                print(f"      + {fact}")
            for fact in step.deleted:
                print(f"      - {fact}")
            for fluent, old, new in step.changed:
                before = "undefined" if old is None else format_value(old)
                print(f"      {fluent}: {before} -> {format_value(new)}")
    return 0 if result.valid else 1


def register(subparsers: Any) -> None:
    """Add the ``check`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        "check",
        help="check a timed plan against a PDDL domain and problem",
        description=(
            "Check a PDDL2.1 timed plan against a domain and a problem by the semantics of "
            "durative actions, in exact arithmetic. Exit status: 0 valid, 1 invalid, 2 bad input."
        ),
    )
    parser.add_argument("domain", type=Path, help="PDDL domain file")
    parser.add_argument("problem", type=Path, help="PDDL problem file")
    parser.add_argument("plan", type=Path, help="timed plan file (TIME: (action args) [DURATION])")
    parser.add_argument(
        "--epsilon",
        type=_tolerance,
        default=Fraction(1, 1000),
        metavar="E",
        help="least separation of interfering happenings (default 0.001, like VAL -t 0.001)",
    )
    parser.add_argument(
        "--duration-tolerance",
        type=_tolerance,
        default=None,
        metavar="T",
        help="tolerance of duration constraints (default: the epsilon)",
    )
    parser.add_argument(
        "--numeric-tolerance",
        type=_tolerance,
        default=Fraction(0),
        metavar="T",
        help="slack of numeric comparisons (default 0: exact; VAL uses 0.0001)",
    )
    parser.add_argument(
        "--trace", action="store_true", help="print every happening and its effects"
    )
    parser.add_argument("--all", action="store_true", help="list every failure (default: first 50)")
    parser.set_defaults(func=_run)
