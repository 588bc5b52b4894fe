"""``cpfleet list``: the bundled mission presets and the paper's Table 1 figures."""

from __future__ import annotations

import argparse
from typing import Any

from cpfleet.mission import GoalKind
from cpfleet.scenarios import TABLE1, load_preset, preset_names, region_count

__all__ = ["preset_table", "register"]

_KINDS = (GoalKind.EXPLORE, GoalKind.IMAGE, GoalKind.SAMPLE, GoalKind.TARGET, GoalKind.DATA)


def preset_table() -> str:
    """The table ``cpfleet list`` prints: one row per preset, with Table 1's figures."""
    header = ["preset", "regions", "AUVs", "objects", "goals", *(k.value for k in _KINDS)]
    header += ["Table 1 objects", "Table 1 goals"]
    rows: list[list[str]] = []
    for name in preset_names():
        mission = load_preset(name)
        by_kind = {kind: 0 for kind in _KINDS}
        for goal in mission.goals:
            by_kind[goal.kind] += 1
        paper: tuple[Any, ...] = TABLE1.get(name, ("-", "-"))
        rows.append(
            [
                name,
                str(region_count(mission)),
                str(len(mission.auvs)),
                str(mission.platform_object_count),
                str(len(mission.goals)),
                *(str(by_kind[k]) for k in _KINDS),
                *(str(v) for v in paper),
            ]
        )
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(len(header))]
    lines = [
        "  ".join(
            cell.ljust(widths[i]) if i == 0 else cell.rjust(widths[i]) for i, cell in enumerate(row)
        )
        for row in [header, *rows]
    ]
    lines.append("")
    lines.append(
        "objects: waypoints + observation points + the ASV (Table 1's object instances, the "
        "same for 1, 2 or 3 AUVs);"
    )
    lines.append(
        "each AUV adds 3 more (the rexrov and its camera and perception sensors). "
        "goals: PDDL goal literals."
    )
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    print(preset_table())
    return 0


def register(subparsers: Any) -> None:
    """Add the ``list`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        "list",
        help="list the bundled mission presets",
        description="List the bundled mission presets with their size and goal mix, "
        "beside the figures of the paper's Table 1.",
    )
    parser.set_defaults(func=_run)
