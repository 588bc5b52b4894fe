"""Does ``cpfleet solve --time-limit T`` return within T, idle and under load?

For each case it runs the real command (a fresh process, as a user does) and
prints three wall times: the whole process (Python start-up and imports
included), the part the time limit covers (from reading the inputs to the
written plan: the report's ``solve_seconds``), and the overrun of that part
over the limit.  The contract is ``solve_seconds <= T + max(0.1 T, 1 s)``.
With ``--hog N`` it first starts N busy processes (killed at the end), the
load of a shared machine.  ``--paper-cells`` runs three of the paper's cells
at 30 s instead (problem_1 with 2 AUVs in ga mode, problem_3 with 3 in ga mode,
problem_6 with 3 in joint mode) and prints each plan's makespan too, so that a
run beside the hog can be compared with an idle one.  The last column names the
stages the ceiling cut short (the report's ``clock_cuts``): a run without any
did the work its limit sized, and gives the idle run's plan.

    python benchmarks/time_limit.py [--hog 2] [--repeat 2] [--paper-cells]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import busy_processes, describe


def _cases(folder: Path) -> list[tuple[str, list[str], float]]:
    big_json = folder / "r30.json"
    big_pddl = folder / "r30.pddl"
    for path, fmt in ((big_json, "json"), (big_pddl, "pddl")):
        subprocess.run(
            ["cpfleet", "generate", "--regions", "30", "--robots", "1",
             "--format", fmt, "--out", str(path)],
            check=True, capture_output=True,
        )  # fmt: skip
    return [
        ("problem_3, 1 AUV", ["problem_3", "--robots", "1"], 4.0),
        ("30 regions, 1 AUV, .json", [str(big_json)], 10.0),
        ("30 regions, 1 AUV, .pddl", [str(big_pddl)], 10.0),
    ]


def _paper_cells() -> list[tuple[str, list[str], float]]:
    return [
        ("problem_1, 2 AUVs, ga", ["problem_1", "--robots", "2", "--mode", "ga"], 30.0),
        ("problem_3, 3 AUVs, ga", ["problem_3", "--robots", "3", "--mode", "ga"], 30.0),
        ("problem_6, 3 AUVs, joint", ["problem_6", "--robots", "3", "--mode", "joint"], 30.0),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hog", type=int, default=0, help="busy processes beside the runs")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--paper-cells", action="store_true", help="three paper cells at 30 s")
    args = parser.parse_args()
    print(describe())
    with busy_processes(args.hog), tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print(f"busy processes beside the runs: {args.hog}")
        print(
            "| case | limit s | process s | solve_seconds | overrun s | allowed s | ok "
            "| makespan s | cut by the ceiling |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        cases = _paper_cells() if args.paper_cells else _cases(folder)
        for name, mission, limit in cases:
            for _ in range(args.repeat):
                report = folder / "r.json"
                t0 = time.perf_counter()
                subprocess.run(
                    ["cpfleet", "solve", *mission, "--time-limit", str(limit),
                     "--workers", "2", "--quiet", "--plan-out", str(folder / "p.txt"),
                     "--report-out", str(report)],
                    check=False, capture_output=True,
                )  # fmt: skip
                process = time.perf_counter() - t0
                data = json.loads(report.read_text(encoding="utf-8"))
                seconds = data["solve_seconds"]
                makespan = data.get("makespan")
                cut = ", ".join(data.get("clock_cuts") or ()) or "-"
                allowed = max(0.1 * limit, 1.0)
                over = seconds - limit
                print(
                    f"| {name} | {limit:.0f} | {process:.2f} | {seconds:.2f} | "
                    f"{over:+.2f} | {allowed:.1f} | {'yes' if over <= allowed else 'NO'} | "
                    f"{makespan if makespan is None else f'{makespan:.3f}'} | {cut} |"
                )


if __name__ == "__main__":
    main()
