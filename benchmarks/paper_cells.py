"""The paper's 36 cells (problems 1-6 x 1-3 AUVs x ga/joint): one code base against another.

Each cell is solved by both code bases in turn, in fresh processes on this
machine (``PYTHONPATH`` points at each ``src`` folder; pass the other one as a
checkout of an older commit, e.g. ``git worktree add /tmp/old <commit>``),
with the same time limit, workers and seed.  Every plan is checked by
cpfleet's checker (inside the solve) and by VAL (``Validate -t 0.001``, here),
against the problem written from the mission for cpfleet's domain.

    python benchmarks/paper_cells.py --other /tmp/old/src --other-name main@a252613 \\
        [--time-limit 30] [--workers 2] [--seed 0] [--problems 1 2 3 4 5 6] [--robots 1 2 3]
        [--energy-model safe|domain]

or, with the other code base's figures from a table this script printed
before (its first columns), ``--other-table benchmarks/results/optimiser/paper_cells_30s.md``.
``--other-only`` solves with the other code base alone and prints such a
table (the 300 s reference of an older main, say).

``--no-ceiling`` makes the figures independent of this machine's speed and
load: each solve runs with ``ceiling=False`` (the time limit sizes the stages'
work and no stage is cut by the clock), or, for a code base older than that
option, with its budget's clock frozen (``cpfleet.budget``), which has the
same effect on its stages.  Solves then take longer than the limit on a
machine slower than the one the work rates were measured on (the
``--other-only`` table's seconds column says how long).

``--hog N`` starts N busy processes for the whole run (killed at the end),
the load of a shared machine, and the summary then gives each code base's
longest solve against the limit's contract (``T + max(0.1 T, 1 s)``).

It prints a markdown table (makespan, bound and gap of each code base, VAL's
verdicts) and a summary: the new code's median and worst gap per mode, how
many cells it is at least as short as the other in, and whether joint mode is
ever worse than ga mode on the same mission.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import busy_processes, describe

from cpfleet.val import run_val

ROOT = Path(__file__).resolve().parents[1]

_CHILD = """
import inspect, json, sys
from cpfleet import solve
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.scenarios import load_preset
name, robots, limit, mode, workers, folder, energy, ceiling, seed = sys.argv[1:10]
mission = load_preset(name, int(robots))
extra = {}
if energy != "default" and "energy_model" in inspect.signature(solve).parameters:
    extra["energy_model"] = energy
if ceiling == "off":
    if "ceiling" in inspect.signature(solve).parameters:
        extra["ceiling"] = False
    else:  # an older code base: its budget's clock stands still
        import importlib, types
        frozen = types.SimpleNamespace(perf_counter=lambda: 0.0)
        importlib.import_module("cpfleet.budget").time = frozen
r = solve(mission, mode=mode, time_limit=float(limit), seed=int(seed), workers=int(workers),
          **extra)
if r.plan is not None:
    r.write_plan(folder + "/plan.txt")
with open(folder + "/problem.pddl", "w") as f:
    f.write(problem_to_pddl(mission))
print(json.dumps({"makespan": r.makespan, "bound": float(r.lower_bound),
                  "seconds": r.solve_seconds, "valid": r.plan_valid}))
"""


def _solve(src: Path, cell: tuple[str, int, str], args: argparse.Namespace) -> dict[str, object]:
    """One cell solved by the code base in ``src`` with the run's settings (``args``)."""
    name, robots, mode = cell
    limit, workers, energy = args.time_limit, args.workers, args.energy_model
    ceiling, seed = args.ceiling, args.seed
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(
            [
                sys.executable,
                "-c",
                _CHILD,
                *(name, str(robots), str(limit), mode, str(workers), tmp, energy),
                "on" if ceiling else "off",
                str(seed),
            ],
            env=dict(os.environ, PYTHONPATH=str(src)),
            capture_output=True,
            text=True,
            check=True,
        )
        out: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
        plan = Path(tmp, "plan.txt")
        domain = src.parent / "pddl" / "cpfleet_domain.pddl"
        out["val"] = (
            run_val(domain, Path(tmp, "problem.pddl"), plan).valid if plan.exists() else None
        )
    return out


def _read_table(path: Path, side: str = "first") -> dict[tuple[str, int, str], dict[str, object]]:
    """One code base's figures of each cell of a table printed by this script (``side``:
    the first code base's columns, or the second's, "this tree" when it was printed)."""
    out: dict[tuple[str, int, str], dict[str, object]] = {}
    at = 1 if side == "first" else 5
    for line in path.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < at + 4 or not cells[0].startswith("problem_"):
            continue
        name, robots, _auv, mode = cells[0].split()
        out[(name, int(robots), mode)] = {
            "makespan": float(cells[at]),
            "bound": float(cells[at + 1]),
            "val": cells[at + 3] == "True",
            "valid": True,
        }
    return out


def _gap(res: dict[str, object]) -> float:
    makespan, bound = float(str(res["makespan"])), float(str(res["bound"]))
    return (makespan - bound) / makespan if makespan > 0 else 0.0


def _reference(args: argparse.Namespace) -> None:
    """Print the other code base's figures only, in the columns ``--other-table`` reads."""
    print(f"| cell | {args.other_name} makespan | bound | gap | VAL | solve seconds |")
    print("|---|---|---|---|---|---|")
    for mode in args.modes:
        for r in args.robots:
            for p in args.problems:
                cell = (f"problem_{p}", r, mode)
                res = _solve(args.other, cell, args)
                print(
                    f"| {cell[0]} {r} AUV {mode} | {float(str(res['makespan'])):.0f} | "
                    f"{float(str(res['bound'])):.0f} | {_gap(res):.1%} | {res['val']} | "
                    f"{float(str(res['seconds'])):.1f} |",
                    flush=True,
                )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--other", type=Path, help="src folder of the other code base")
    parser.add_argument(
        "--other-table",
        type=Path,
        help="instead of --other: a table this script printed before, whose first code "
        "base's columns (see --other-side) are read as the other's figures",
    )
    parser.add_argument(
        "--other-side",
        choices=["first", "second"],
        default="first",
        help="with --other-table: read its first code base's columns, or its second's",
    )
    parser.add_argument(
        "--energy-model",
        default="default",
        help="energy model of both code bases' solves (safe, domain; default: solve's "
        "default; a code base without energy models plans under the domain's)",
    )
    parser.add_argument("--other-name", default="other")
    parser.add_argument(
        "--src", type=Path, default=ROOT / "src", help="src folder of this code (default: here)"
    )
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0, help="the seed of every solve")
    parser.add_argument("--problems", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--modes", nargs="+", default=["ga", "joint"])
    parser.add_argument(
        "--no-ceiling",
        dest="ceiling",
        action="store_false",
        help="solve without the time limit's ceiling (figures independent of the "
        "machine's speed; see above)",
    )
    parser.add_argument(
        "--hog", type=int, default=0, metavar="N", help="busy processes beside the whole run"
    )
    parser.add_argument(
        "--other-only",
        action="store_true",
        help="solve with --other only (a reference table for --other-table later), "
        "cells in the order of --modes, then --robots, then --problems",
    )
    args = parser.parse_args()
    if (args.other is None) == (args.other_table is None):
        parser.error("give one of --other and --other-table")
    with busy_processes(args.hog):
        _run(args, parser)


def _run(args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
    table = _read_table(args.other_table, args.other_side) if args.other_table is not None else {}
    print(describe())
    print(
        f"time limit {args.time_limit} s{'' if args.ceiling else ' (no ceiling)'}, "
        f"workers {args.workers}, seed {args.seed}, energy model: {args.energy_model}"
        + (f"; {args.other_name} from {args.other_table}" if args.other_table else "")
        + (f"; {args.hog} busy processes beside the run" if args.hog else "")
    )
    if args.other_only:
        if args.other is None:
            parser.error("--other-only needs --other")
        _reference(args)
        return
    new_src = args.src
    print(
        f"| cell | {args.other_name} makespan | bound | gap | VAL | "
        "this tree makespan | bound | gap | VAL | shorter |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    rows: dict[tuple[str, int, str], tuple[dict[str, object], dict[str, object]]] = {}
    for p in args.problems:
        for r in args.robots:
            for mode in args.modes:
                cell = (f"problem_{p}", r, mode)
                if args.other_table is not None:
                    if cell not in table:
                        continue
                    old = table[cell]
                else:
                    old = _solve(args.other, cell, args)
                new = _solve(new_src, cell, args)
                rows[cell] = (old, new)
                o, n = float(str(old["makespan"])), float(str(new["makespan"]))
                print(
                    f"| {cell[0]} {r} AUV {mode} | {o:.0f} | {float(str(old['bound'])):.0f} | "
                    f"{_gap(old):.1%} | {old['val']} | {n:.0f} | "
                    f"{float(str(new['bound'])):.0f} | {_gap(new):.1%} | {new['val']} | "
                    f"{(o - n) / o:+.1%} |",
                    flush=True,
                )
    for mode in args.modes:
        gaps = [_gap(new) for (c, (_o, new)) in rows.items() if c[2] == mode]
        if gaps:
            print(
                f"{mode}: median gap {statistics.median(gaps):.1%}, worst {max(gaps):.1%} "
                f"(this tree, {len(gaps)} cells)"
            )
    # a table's makespans are rounded to the second: compare as rounded then
    as_read = round if args.other_table is not None else float
    better = sum(
        as_read(float(str(n["makespan"]))) <= float(str(o["makespan"])) + 1e-6
        for o, n in rows.values()
    )
    print(f"this tree at least as short as {args.other_name} in {better} of {len(rows)} cells")
    worse = [
        c
        for c in rows
        if c[2] == "joint"
        and (c[0], c[1], "ga") in rows
        and float(str(rows[c][1]["makespan"])) > float(str(rows[(c[0], c[1], "ga")][1]["makespan"]))
    ]
    pairs = sum(1 for c in rows if c[2] == "joint" and (c[0], c[1], "ga") in rows)
    if pairs:
        print(
            f"joint worse than ga (this tree, missions in both modes: {pairs}): "
            f"{[f'{c[0]} {c[1]} AUV' for c in worse] or 'never'}"
        )
    else:
        print("joint against ga (this tree): not compared, the run has no mission in both modes")
    valid = all(n["val"] is True and n["valid"] is True for _o, n in rows.values())
    print(f"every plan of this tree checked and VAL-valid: {valid}")
    if args.hog and rows:
        allowed = args.time_limit + max(0.1 * args.time_limit, 1.0)
        for name, at in ((args.other_name, 0), ("this tree", 1)):
            seconds = [float(str(pair[at]["seconds"])) for pair in rows.values()
                       if "seconds" in pair[at]]  # fmt: skip
            if seconds:
                print(
                    f"{name}: longest solve {max(seconds):.1f} s "
                    f"(the limit's contract: {allowed:.1f} s)"
                )


if __name__ == "__main__":
    main()
