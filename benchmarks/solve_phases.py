"""Where the seconds of a ``cpfleet solve`` run go, phase by phase.

The script runs the ``cpfleet`` command line in this process (the arguments
after ``--``, e.g. ``solve problem_3 --robots 1 --time-limit 4``) with a timer
around each phase: the imports, loading the mission (preset, JSON or PDDL
parsing), compiling it, diagnosis, allocation, the constructive heuristic,
export, and inside CP-SAT's back end the routing relaxation, the relaxed
orders, the network and model builds, the per-AUV subproblems, every CP-SAT
search and the decoding; then the plan check (problem text, parsing, the
checker itself) and the files written.  Each phase is charged its own
seconds only (a nested phase's seconds go to it), so the rows add up to the
run; ``cpu`` is this process's CPU time in the phase (all its threads: CP-SAT
workers count several times), so ``wall`` much above ``cpu`` on a
single-threaded phase means the process waited for a core.  The budget
column shows the time limit each call was given.

``--hog N`` runs N busy processes beside the solve (stopped afterwards),
``--json FILE`` writes the figures, and ``--compare A.json B.json`` prints two
such runs side by side.

Usage::

    python benchmarks/solve_phases.py [--hog N] [--json FILE] -- solve MISSION [solve options]
    python benchmarks/solve_phases.py --compare IDLE.json LOADED.json
"""

from __future__ import annotations

import time

_T0 = time.perf_counter()
_C0 = time.process_time()

import argparse  # noqa: E402
import functools  # noqa: E402
import importlib  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from _machine import busy_processes, describe  # noqa: E402

#: Modules the ``solve`` command imports (most of them lazily, inside the command).
IMPORTS = (
    "cpfleet.cli",
    "cpfleet.cli.solve_cmd",
    "cpfleet.loading",
    "cpfleet.pddl.problem_reader",
    "cpfleet.pddl.problem_writer",
    "cpfleet.pipeline",
    "cpfleet.solvers.ortools.solve",
    "cpfleet.checker",
)

#: ``(module, attribute, phase)``: functions timed wherever a cpfleet module binds them.
PHASES = (
    ("cpfleet.loading", "load_mission", "load mission"),
    ("cpfleet.loading", "load_preset", "preset"),
    ("cpfleet.loading", "read_mission", "JSON read"),
    ("cpfleet.pddl.problem_reader", "read_problem", "PDDL parse"),
    ("cpfleet.pddl.problem_reader", "read_clean_problem", "problem file for the check"),
    ("cpfleet.pipeline", "solve", "solve"),
    ("cpfleet.pipeline", "compile_instance", "compile"),
    ("cpfleet.pipeline", "diagnose", "diagnose"),
    ("cpfleet.pipeline", "allocate", "allocate"),
    ("cpfleet.pipeline", "construct_schedule", "heuristic"),
    ("cpfleet.pipeline", "export_schedule", "export"),
    ("cpfleet.pipeline", "coverage_problems", "coverage"),
    ("cpfleet.pipeline", "simple_lower_bound", "simple bound"),
    ("cpfleet.pipeline", "evaluate_route", "evaluate routes"),
    ("cpfleet.pipeline", "solve_cp", "CP back end"),
    ("cpfleet.solvers.ortools.solve", "relaxation_bound", "relaxation bound"),
    ("cpfleet.solvers.ortools.solve", "_reorder_hint", "relaxed orders"),
    ("cpfleet.solvers.ortools.ordering", "_route_order", "order model"),
    ("cpfleet.solvers.ortools.solve", "copy_counts", "copy counts"),
    ("cpfleet.solvers.ortools.solve", "build_network", "network build"),
    ("cpfleet.solvers.ortools.solve", "solve_subproblems", "subproblems"),
    ("cpfleet.solvers.ortools.solve", "assign_schedule", "assign hint"),
    ("cpfleet.solvers.ortools.solve", "run", "search setup"),
    ("cpfleet.solvers.ortools.solve", "decode_solution", "decode"),
    ("cpfleet.solvers.ortools.solve", "minimise_distance", "distance objective"),
    ("cpfleet.solvers.ortools.cpsat", "run_solver", "CP-SAT search"),
    ("cpfleet.pddl.problem_writer", "problem_to_pddl", "problem text"),
    ("cpfleet.pddl.problem_writer", "write_problem", "write problem file"),
    ("cpfleet.pipeline", "_check", "check"),
    ("cpfleet.checker.checker", "load_domain", "parse domain"),
    ("cpfleet.checker.checker", "load_problem", "parse problem"),
    ("cpfleet.checker.checker", "load_plan", "parse plan"),
)

#: ``(module, class, method, phase)``: methods timed on their class.
METHODS = (
    ("cpfleet.solvers.ortools.model", "CpModelBuilder", "build", "model build"),
    ("cpfleet.result", "Result", "write_plan", "write plan"),
    ("cpfleet.result", "Result", "to_json", "report JSON"),
    ("cpfleet.cli.solve_cmd", None, "_print_summary", "summary"),
)

#: Where a phase finds its time limit when it is not a ``time_limit`` keyword.
BUDGET_ARGS = {"relaxed orders": 3, "subproblems": 4, "search setup": 2}


@dataclass
class Row:
    calls: int = 0
    wall: float = 0.0
    cpu: float = 0.0
    budgets: list[float] = field(default_factory=list)


class Phases:
    """Exclusive wall and CPU seconds per phase path (``solve/CP back end/...``)."""

    def __init__(self) -> None:
        self.rows: dict[str, Row] = {}
        self.stack: list[str] = ["other"]
        self.mark = (time.perf_counter(), time.process_time())

    def _charge(self) -> None:
        now = (time.perf_counter(), time.process_time())
        row = self.rows.setdefault("/".join(self.stack), Row())
        row.wall += now[0] - self.mark[0]
        row.cpu += now[1] - self.mark[1]
        self.mark = now

    def enter(self, label: str, budget: float | None) -> None:
        self._charge()
        self.stack.append(label)
        row = self.rows.setdefault("/".join(self.stack), Row())
        row.calls += 1
        if budget is not None:
            row.budgets.append(float(budget))

    def leave(self) -> None:
        self._charge()
        self.stack.pop()

    def wrap(self, label: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        at = BUDGET_ARGS.get(label)

        @functools.wraps(fn)
        def timed(*args: Any, **kwargs: Any) -> Any:
            budget = kwargs.get("time_limit")
            if budget is None and at is not None and len(args) > at:
                budget = args[at]
            self.enter(label, budget if isinstance(budget, int | float) else None)
            try:
                return fn(*args, **kwargs)
            finally:
                self.leave()

        return timed

    def install(self) -> list[str]:
        """Wrap every phase; the ones not found (renamed code) are returned."""
        missing: list[str] = []
        for module_name, attr, label in PHASES:
            original = getattr(importlib.import_module(module_name), attr, None)
            if original is None:
                missing.append(f"{module_name}.{attr}")
                continue
            timed = self.wrap(label, original)
            for name, module in list(sys.modules.items()):
                if name.startswith("cpfleet") and getattr(module, attr, None) is original:
                    setattr(module, attr, timed)
        for module_name, cls_name, method, label in METHODS:
            owner: Any = importlib.import_module(module_name)
            if cls_name is not None:
                owner = getattr(owner, cls_name, None)
            original = getattr(owner, method, None) if owner is not None else None
            if original is None:
                missing.append(f"{module_name}.{cls_name}.{method}")
                continue
            setattr(owner, method, self.wrap(label, original))
        return missing


def _measure(argv: list[str], hog: int) -> dict[str, Any]:
    import os

    load0 = os.getloadavg()
    with busy_processes(hog):  # beside the imports too
        return _measured(argv, hog, load0)


def _measured(argv: list[str], hog: int, load0: tuple[float, float, float]) -> dict[str, Any]:
    t_imp = (time.perf_counter(), time.process_time())
    for name in IMPORTS:
        importlib.import_module(name)
    imports = (time.perf_counter() - t_imp[0], time.process_time() - t_imp[1])
    phases = Phases()
    missing = phases.install()
    results: list[Any] = []
    solve_module: Any = importlib.import_module("cpfleet.pipeline")
    timed_solve = solve_module.solve

    def keep(*args: Any, **kwargs: Any) -> Any:
        result = timed_solve(*args, **kwargs)
        results.append(result)
        return result

    solve_module.solve = keep
    from cpfleet.cli import main

    t_run = time.perf_counter()
    c_run = time.process_time()
    phases.mark = (t_run, c_run)
    code = main(argv)
    phases.leave()  # the rest of the run goes to "other"
    run_wall = time.perf_counter() - t_run
    run_cpu = time.process_time() - c_run
    result = results[0] if results else None
    return {
        "argv": argv,
        "hog": hog,
        "machine": describe(),
        "load_before": load0,
        "exit": code,
        "startup_s": t_imp[0] - _T0,
        "import_s": imports[0],
        "import_cpu_s": imports[1],
        "run_s": run_wall,
        "run_cpu_s": run_cpu,
        "total_s": time.perf_counter() - _T0,
        "solve_seconds": None if result is None else result.solve_seconds,
        "status": None if result is None else str(result.status),
        "reason": None if result is None else result.reason,
        "missing": missing,
        "phases": {
            k: {"calls": r.calls, "wall": r.wall, "cpu": r.cpu, "budgets": r.budgets}
            for k, r in phases.rows.items()
            if r.calls or r.wall > 0.0005
        },
    }


def _budget(row: dict[str, Any]) -> str:
    budgets = row.get("budgets") or []
    return ", ".join(f"{b:.2f}" for b in budgets[:3]) + (" ..." if len(budgets) > 3 else "")


def _print(data: dict[str, Any]) -> None:
    print(data["machine"])
    print(f"command: cpfleet {' '.join(data['argv'])}   (busy processes beside it: {data['hog']})")
    seconds = data["solve_seconds"]
    print(
        f"exit {data['exit']}, status {data['status']}, solve_seconds "
        f"{'-' if seconds is None else f'{seconds:.3f}'}; reason: {data['reason']}"
    )
    if data["missing"]:
        print("not timed (not found): " + ", ".join(data["missing"]))
    print(f"{'phase':62s} {'calls':>5s} {'wall s':>8s} {'cpu s':>8s}  budget s")
    print(f"{'script start to imports (hogs started)':62s} {'':5s} {data['startup_s']:8.3f}")
    print(f"{'imports':62s} {'':5s} {data['import_s']:8.3f} {data['import_cpu_s']:8.3f}")
    for path, row in sorted(data["phases"].items()):
        print(
            f"{path.removeprefix('other/'):62s} {row['calls']:5d} {row['wall']:8.3f} "
            f"{row['cpu']:8.3f}  {_budget(row)}"
        )
    print(
        f"{'run (command line, after imports)':62s} {'':5s} {data['run_s']:8.3f} "
        f"{data['run_cpu_s']:8.3f}"
    )
    print(f"{'total (script start to end)':62s} {'':5s} {data['total_s']:8.3f}")


def _compare(a: dict[str, Any], b: dict[str, Any]) -> None:
    print(f"A: cpfleet {' '.join(a['argv'])}, {a['hog']} busy processes; {a['machine']}")
    print(f"B: cpfleet {' '.join(b['argv'])}, {b['hog']} busy processes; {b['machine']}")
    print(f"{'phase':62s} {'A wall':>8s} {'B wall':>8s} {'B-A':>8s} {'A cpu':>7s} {'B cpu':>7s}")

    def line(label: str, wa: float, wb: float, ca: float | None, cb: float | None) -> None:
        cpu = f"{ca:7.3f} {cb:7.3f}" if ca is not None and cb is not None else ""
        print(f"{label:62s} {wa:8.3f} {wb:8.3f} {wb - wa:+8.3f} {cpu}")

    line("imports", a["import_s"], b["import_s"], a["import_cpu_s"], b["import_cpu_s"])
    empty = {"wall": 0.0, "cpu": 0.0}
    for path in sorted(set(a["phases"]) | set(b["phases"])):
        ra, rb = a["phases"].get(path, empty), b["phases"].get(path, empty)
        line(path.removeprefix("other/"), ra["wall"], rb["wall"], ra["cpu"], rb["cpu"])
    line("run (after imports)", a["run_s"], b["run_s"], None, None)
    line("solve_seconds", a["solve_seconds"] or 0.0, b["solve_seconds"] or 0.0, None, None)
    line("total", a["total_s"], b["total_s"], None, None)


def main(argv: list[str] | None = None) -> int:
    args_in = list(sys.argv[1:] if argv is None else argv)
    cli: list[str] = []
    if "--" in args_in:
        cut = args_in.index("--")
        args_in, cli = args_in[:cut], args_in[cut + 1 :]
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hog", type=int, default=0, help="busy processes beside the solve")
    parser.add_argument("--json", type=Path, default=None, help="write the figures here")
    parser.add_argument("--compare", type=Path, nargs=2, default=None, metavar="JSON")
    args = parser.parse_args(args_in)
    if args.compare is not None:
        a, b = (json.loads(p.read_text(encoding="utf-8")) for p in args.compare)
        _compare(a, b)
        return 0
    if not cli:
        parser.error("give the cpfleet command after '--', e.g. -- solve problem_3")
    data = _measure(cli, args.hog)
    _print(data)
    if args.json is not None:
        args.json.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
