"""``cpfleet generate``: write a generated oil-platform mission as JSON or a PDDL problem."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from cpfleet.exceptions import CpfleetInputError
from cpfleet.files import check_output_path, write_text_atomic
from cpfleet.jsonio import mission_to_json
from cpfleet.mission import Mission
from cpfleet.pddl.problem_writer import DOMAIN_NAMES, problem_to_pddl
from cpfleet.scenarios import (
    MAX_REGIONS,
    MAX_ROBOTS,
    PROBLEM_SPECS,
    apply_variant,
    generate,
    region_count,
    variant_names,
    with_static_refuelling,
)

__all__ = ["FORMATS", "build_mission", "register", "render"]

#: Output formats and the file suffix each implies.
FORMATS = {"json": ".json", "pddl": ".pddl"}


def _check_range(option: str, value: int, low: int, high: int | None) -> None:
    if value < low or (high is not None and value > high):
        bound = f"between {low} and {high}" if high is not None else f">= {low}"
        raise CpfleetInputError(f"{option} must be {bound}, got {value}")


def _output_format(fmt: str | None, out: str | None) -> str:
    suffix = Path(out).suffix.lower() if out not in (None, "-") else ""
    implied = next((name for name, sfx in FORMATS.items() if sfx == suffix), None)
    if fmt is None:
        if implied is None:
            raise CpfleetInputError(
                "give --format json or --format pddl (or an --out file ending in .json or .pddl)"
            )
        return implied
    if implied is not None and implied != fmt:
        raise CpfleetInputError(f"--format {fmt} does not match the --out file {out!r}")
    return fmt


def build_mission(args: argparse.Namespace) -> Mission:
    """The mission the ``generate`` arguments describe, validated option by option."""
    if args.problem is not None:
        _check_range("--problem", args.problem, min(PROBLEM_SPECS), max(PROBLEM_SPECS))
    _check_range("--robots", args.robots, 1, MAX_ROBOTS)
    _check_range("--regions", args.regions, 1, MAX_REGIONS)
    _check_range("--seed", args.seed, 0, None)
    if args.problem is not None:
        points = PROBLEM_SPECS[args.problem].observation_points
        if args.regions > points // 2:
            raise CpfleetInputError(
                f"--regions must be at most {points // 2} for --problem {args.problem} "
                f"({points} observation points, two rigs per region), got {args.regions}"
            )
    mission = generate(args.problem, regions=args.regions, robots=args.robots, seed=args.seed)
    mission = apply_variant(mission, args.variant)
    if args.static:
        mission = with_static_refuelling(mission)
    return mission


def render(mission: Mission, fmt: str, flavour: str | None) -> str:
    """``mission`` as the text of format ``fmt`` (``json`` or ``pddl`` of ``flavour``)."""
    if fmt == "json":
        if flavour is not None:
            raise CpfleetInputError("--flavour applies to --format pddl only")
        return mission_to_json(mission)
    return problem_to_pddl(mission, flavour="icaps2019" if flavour == "icaps2019" else "cpfleet")


def _run(args: argparse.Namespace) -> int:
    mission = build_mission(args)
    fmt = _output_format(args.format, args.out)
    text = render(mission, fmt, args.flavour)
    if args.out in (None, "-"):
        sys.stdout.write(text)
        return 0
    path = Path(args.out)
    check_output_path(path, "--out")
    try:
        write_text_atomic(path, text)
    except OSError as exc:
        raise CpfleetInputError(f"--out: cannot write {str(path)!r}: {exc.strerror}") from None
    print(
        f"wrote {mission.name} ({region_count(mission)} regions, {len(mission.auvs)} AUVs, "
        f"{mission.platform_object_count} objects, {len(mission.goals)} goals) to {path}"
    )
    return 0


def register(subparsers: Any) -> None:
    """Add the ``generate`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        "generate",
        help="generate an oil-platform mission as JSON or PDDL",
        description="Generate an oil-platform mission: preset problem N's task size with "
        "--problem N (3 regions and seed 0 give exactly preset problem_N), or the same tasks "
        "in every region without it.",
    )
    parser.add_argument(
        "--problem",
        type=int,
        metavar="N",
        help=f"task size and goal mix of preset problem_N ({min(PROBLEM_SPECS)}.."
        f"{max(PROBLEM_SPECS)}); omitted: uniform tasks per region",
    )
    parser.add_argument(
        "--robots", type=int, default=3, metavar="R", help=f"AUVs, 1..{MAX_ROBOTS} (default 3)"
    )
    parser.add_argument(
        "--regions",
        type=int,
        default=3,
        metavar="K",
        help=f"operation regions, 1..{MAX_REGIONS} (default 3)",
    )
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="layout seed (default 0)")
    parser.add_argument(
        "--variant", choices=variant_names(), help="a Table 3 variant (default: the baseline)"
    )
    parser.add_argument(
        "--static",
        action="store_true",
        help="static refuelling: one docking point at the transmission centre",
    )
    parser.add_argument(
        "--format", choices=list(FORMATS), help="output format (default: from the --out suffix)"
    )
    parser.add_argument(
        "--flavour",
        choices=sorted(DOMAIN_NAMES),
        help="PDDL flavour: cpfleet's domain (default) or the published icaps2019 domain",
    )
    parser.add_argument(
        "--out", metavar="PATH", help="output file (default or '-': standard output)"
    )
    parser.set_defaults(func=_run)
