"""Makespan and lower bound over time: one code base against another, as a plot.

Each (mission, fleet) cell is solved once per code base with the given time
limit, in a fresh process, and the solve's anytime trace (best makespan and
best bound whenever either improves) is recorded.  Pass the other code base
as a source folder (a checkout of an older commit, e.g. made with
``git worktree add /tmp/old <commit>``); both run in this Python environment
(``PYTHONPATH`` points at each ``src`` folder), on this machine, one after the
other.

    python benchmarks/convergence.py --other /tmp/old/src --other-name "main@a252613" \\
        [--time-limit 30] [--cells problem_3:1 problem_6:3] [--energy-model domain] \\
        [--out benchmarks/results/convergence]

It prints, per cell and code base, the makespan and bound at 5, 10, 30, ...
seconds, and writes ``convergence.png`` (one panel per cell, makespan solid,
bound dashed) and ``convergence.json`` (the traces) into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe

ROOT = Path(__file__).resolve().parents[1]

#: Run in a child process: solve one cell and print its trace as JSON.
_CHILD = """
import inspect, json, sys
from cpfleet import solve
from cpfleet.scenarios import load_preset
name, robots, limit, mode, workers, energy = sys.argv[1:7]
extra = {}
if energy != "default" and "energy_model" in inspect.signature(solve).parameters:
    extra["energy_model"] = energy
r = solve(load_preset(name, int(robots)), mode=mode, time_limit=float(limit), seed=0,
          workers=int(workers), **extra)
print(json.dumps({
    "makespan": r.makespan, "bound": float(r.lower_bound), "seconds": r.solve_seconds,
    "valid": r.plan_valid,
    "trace": [[p.seconds, p.objective, p.bound] for p in r.trace],
}))
"""


def _run(
    src: Path, cell: str, limit: float, mode: str, workers: int, energy: str
) -> dict[str, object]:
    name, robots = cell.split(":")
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD, name, robots, str(limit), mode, str(workers), energy],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    out: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
    return out


def _at(trace: list[list[float]], t: float) -> tuple[float, float]:
    best, bound = float("inf"), 0.0
    for seconds, objective, b in trace:
        if seconds <= t:
            best = objective if objective is not None else best
            bound = b
    return best, bound


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--other", type=Path, required=True, help="src folder of the other code")
    parser.add_argument("--other-name", default="other")
    parser.add_argument(
        "--src", type=Path, default=ROOT / "src", help="src folder of this code (default: here)"
    )
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--cells", nargs="+", default=["problem_3:1", "problem_6:3"])
    parser.add_argument("--mode", default="ga")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--energy-model",
        default="default",
        help="energy model of both code bases' solves (safe, domain; default: solve's "
        "default; a code base without energy models plans under the domain's)",
    )
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/convergence")
    args = parser.parse_args()
    print(describe())
    print(
        f"time limit {args.time_limit} s, mode {args.mode}, workers {args.workers}, seed 0, "
        f"energy model: {args.energy_model}"
    )
    codes = {args.other_name: args.other, "this tree": args.src}
    results: dict[str, dict[str, dict[str, object]]] = {}
    marks = [t for t in (1, 5, 10, 30, 60, 120, 300) if t <= args.time_limit]
    print("| cell | code | " + " | ".join(f"{t} s" for t in marks) + " | final bound | valid |")
    print("|---|---|" + "---|" * len(marks) + "---|---|")
    for cell in args.cells:
        results[cell] = {}
        for label, src in codes.items():
            res = _run(src, cell, args.time_limit, args.mode, args.workers, args.energy_model)
            results[cell][label] = res
            trace = res["trace"]
            assert isinstance(trace, list)
            cells = []
            for t in marks:
                best, _bound = _at(trace, t)
                cells.append("-" if best == float("inf") else f"{best:.0f}")
            print(
                f"| {cell} | {label} | " + " | ".join(cells) + f" | {res['bound']:.0f} | "
                f"{res['valid']} |"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "convergence.json").write_text(json.dumps(results, indent=1), encoding="utf-8")
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0 * len(args.cells), 4.5))
    for i, cell in enumerate(args.cells):
        ax = fig.add_subplot(1, len(args.cells), i + 1)
        for (label, res), colour in zip(
            results[cell].items(), ("tab:grey", "tab:blue"), strict=False
        ):
            trace = res["trace"]
            assert isinstance(trace, list)
            xs = [p[0] for p in trace] + [float(str(res["seconds"]))]
            ys = [p[1] for p in trace] + [trace[-1][1] if trace else None]
            bs = [p[2] for p in trace] + [trace[-1][2] if trace else None]
            ax.step(xs, ys, where="post", color=colour, label=f"{label}: makespan")
            ax.step(xs, bs, where="post", color=colour, linestyle="--", label=f"{label}: bound")
        ax.set_title(f"{cell.replace(':', ', ')} AUV(s), {args.mode}, {args.workers} workers")
        ax.set_xlabel("seconds")
        ax.set_ylabel("makespan / bound (s)")
        ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(args.out / "convergence.png", dpi=100)
    print(f"wrote {args.out / 'convergence.png'}")


if __name__ == "__main__":
    main()
