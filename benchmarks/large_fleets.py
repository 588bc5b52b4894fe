"""Default solves of large generated missions: within their work, or cut by the clock?

A default solve (30 s, ceiling on, 2 workers, seed 0) sizes every stage's
work from the time limit and keeps the wall clock as a ceiling; a mission
whose work outlasts its share is cut (``Result.clock_cuts``) and its plan then
depends on the machine's speed.  Large fleets are where that happened.  For
each generated mission and mode the script runs the solve in a fresh process
per code tree (``--src``, and ``--other`` for a second tree, alternating, so
both see the same machine) and prints the seconds the solve took, when the
improvement stage started (its first progress event), the plan, the bound
and the stages the ceiling cut.

    python benchmarks/large_fleets.py [--other OLD/src --other-name main@REV] [--repeat 1]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from _machine import describe

ROOT = Path(__file__).resolve().parent.parent

#: ``cpfleet generate`` arguments of the missions (181 and 271 goals, 8 and 4 AUVs).
MISSIONS = (
    ("20 regions, 8 AUVs", ["--regions", "20", "--robots", "8", "--seed", "5"]),
    ("30 regions, 4 AUVs", ["--regions", "30", "--robots", "4", "--seed", "3"]),
    ("10 regions, 8 AUVs", ["--regions", "10", "--robots", "8", "--seed", "8"]),
)

_RUN = """
import json, sys, time
import cpfleet
from cpfleet.loading import load_mission
path, mode, limit = sys.argv[1], sys.argv[2], float(sys.argv[3])
mission = load_mission(path)
first = {}
def progress(event):
    first.setdefault(event.phase, event.elapsed)
result = cpfleet.solve(mission, mode=mode, time_limit=limit, seed=0, workers=2, progress=progress)
print(json.dumps({
    "seconds": result.solve_seconds,
    "improve_from": first.get("improve"),
    "makespan": result.makespan,
    "bound": float(result.lower_bound),
    "cuts": list(result.clock_cuts),
    "valid": result.plan_valid,
}))
"""


def _run(src: Path, path: Path, mode: str, limit: float) -> dict[str, object]:
    out = subprocess.run(
        [sys.executable, "-c", _RUN, str(path), mode, str(limit)],
        env=dict(os.environ, PYTHONPATH=str(src)),
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", type=Path, default=ROOT / "src", help="src folder of this code")
    parser.add_argument("--name", default="this tree")
    parser.add_argument("--other", type=Path, help="src folder of another code base")
    parser.add_argument("--other-name", default="other")
    parser.add_argument("--modes", nargs="+", default=["ga", "joint"])
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    trees = [(args.name, args.src)]
    if args.other is not None:
        trees.insert(0, (args.other_name, args.other))
    print(describe())
    print(f"time limit {args.time_limit} s (ceiling on), 2 workers, seed 0")
    print("| mission | mode | code | solve (s) | improvement from (s) | makespan | bound | cut |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for label, generate in MISSIONS:
            path = Path(tmp) / (label.replace(" ", "_").replace(",", "") + ".json")
            subprocess.run(
                [sys.executable, "-m", "cpfleet", "generate", *generate, "--out", str(path)],
                env=dict(os.environ, PYTHONPATH=str(args.src)),
                check=True,
                capture_output=True,
            )
            for mode in args.modes:
                for _ in range(args.repeat):
                    for name, src in trees:
                        r = _run(src, path, mode, args.time_limit)
                        start = r["improve_from"]
                        print(
                            f"| {label} | {mode} | {name} | {r['seconds']:.2f} | "
                            + (f"{start:.2f}" if isinstance(start, float) else "-")
                            + f" | {r['makespan']:.3f} | {r['bound']:.3f} | "
                            + (", ".join(r["cuts"]) or "none")  # type: ignore[arg-type]
                            + (" |" if r["valid"] else " | INVALID |"),
                            flush=True,
                        )


if __name__ == "__main__":
    main()
