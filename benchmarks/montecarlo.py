"""Monte Carlo execution: its speed, and the success rate a planning margin buys.

(a) ``speed``: a ``--runs``-run Monte Carlo (default 100) of ``problem_3`` with 3 AUVs,
without replanning, at the forecast current with ``--sigma``, on a local Dask cluster of
``--workers`` processes (target: under 5 minutes on 2 cores).  Prints the time with and
without the cluster's start.

(b) ``margin``: for ``--problems`` (default problem_1..3) with 3 AUVs, each planned with
``solve(..., energy_margin=F, current=FORECAST)`` for every ``F`` of ``--margins``
(default 0, 5, 10, 20 %), ``--runs`` runs at the forecast ``(0.15, 0.1)`` m/s with
``sigma = 0.05`` m/s per component, without and with replanning (``--replanner``, default
cpfleet's solve with ``--replan-time-limit`` s per replan; with ``--replan-forecast`` the
replans plan for the forecast current, with the plan's margin, and the dispatcher expects
what each move drains in the forecast).  Every plan is checked by
cpfleet's checker and VAL against the problem it was planned for (the current-aware one).
Prints the table and writes ``margin.md``, ``margin.csv``, ``margin.json`` and
``margin.png`` into ``--out`` (default ``benchmarks/results/montecarlo``).  Needs
``energy_margin`` and ``current`` in :func:`cpfleet.solve` (checked first; skipped with a
message otherwise).

Usage::

    python benchmarks/montecarlo.py speed [--runs 100] [--workers 2]
    python benchmarks/montecarlo.py margin [--runs 100] [--problems 1 2 3]
        [--margins 0 0.05 0.1 0.2] [--no-replan] [--replanner solve|heuristic] [--replan-forecast]
        [--replan-time-limit 2] [--solve-time-limit 10] [--workers 2] [--out DIR]
    python benchmarks/montecarlo.py replot [--out DIR]   # margin.png from margin.csv
"""

from __future__ import annotations

import argparse
import csv
import inspect
import json
import logging
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _machine import describe

import cpfleet
from cpfleet.bench.runs import problem_text, verify_plan
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset
from cpfleet.simulator.montecarlo import MonteCarloProgressLine, MonteCarloResult, monte_carlo

FORECAST = (0.15, 0.1)
SIGMA = 0.05
RESULTS = Path(__file__).resolve().parent / "results" / "montecarlo"


def _planning_api() -> tuple[bool, bool]:
    """Whether :func:`cpfleet.solve` takes ``energy_margin`` and ``current``."""
    params = inspect.signature(cpfleet.solve).parameters
    return "energy_margin" in params, "current" in params


def _plan(
    problem: str, margin: float, time_limit: float, current: bool
) -> tuple[TimedPlan | None, str]:
    """Plan ``problem`` with 3 AUVs; the plan (checked by the checker and VAL) or ``None``."""
    mission = load_preset(problem, robots=3)
    kwargs: dict[str, Any] = {"energy_margin": margin} if margin else {}
    checked = mission
    if current:
        kwargs["current"] = FORECAST
        from cpfleet.currents import current_aware_mission

        checked = current_aware_mission(mission, FORECAST)
    result = cpfleet.solve(mission, mode="ga", time_limit=time_limit, seed=0, workers=1, **kwargs)
    if result.plan is None:
        reason = " ".join((result.reason or "").split())[:200]
        return None, f"no plan in {time_limit:g} s (status {result.status.value}) {reason}".strip()
    with tempfile.TemporaryDirectory(prefix="cpfleet-mc-") as tmp:
        path = Path(tmp, "problem.pddl")
        path.write_text(problem_text(checked), encoding="utf-8")
        verdict = verify_plan(domain_path(), path, result.plan)
    if not verdict.checker_valid or verdict.val_valid is False:
        raise SystemExit(f"{problem} margin {margin:g}: plan rejected: {verdict}")
    val = {True: "VAL valid", None: "VAL not run"}.get(verdict.val_valid, "VAL invalid")
    return result.plan, f"makespan {result.makespan:.1f} s, checker valid, {val}"


def _client(workers: int, scheduler: str | None) -> tuple[Any, Any]:
    import distributed

    if scheduler is not None:
        return distributed.Client(scheduler), None  # type: ignore[no-untyped-call]
    cluster = distributed.LocalCluster(  # type: ignore[no-untyped-call]
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    return distributed.Client(cluster), cluster  # type: ignore[no-untyped-call]


def speed(args: argparse.Namespace) -> None:
    """(a): time a Monte Carlo of problem_3 with 3 AUVs, without replanning."""
    has_current = _planning_api()[1]
    t0 = time.perf_counter()
    plan, verdict = _plan("problem_3", 0.0, args.solve_time_limit, has_current)
    if plan is None:
        raise SystemExit(f"problem_3: {verdict}")
    print(
        f"problem_3, 3 AUVs ({'current-aware' if has_current else 'still-water'} plan): "
        f"{verdict}, planned in {time.perf_counter() - t0:.1f} s"
    )
    mission = load_preset("problem_3", robots=3)
    t0 = time.perf_counter()
    client, cluster = _client(args.workers, args.scheduler)
    started = time.perf_counter() - t0
    try:
        t1 = time.perf_counter()
        result = monte_carlo(
            mission,
            plan,
            runs=args.runs,
            current=FORECAST,
            current_sigma=SIGMA,
            seed=0,
            scheduler=client,
            progress=MonteCarloProgressLine(),
        )
        ran = time.perf_counter() - t1
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    per_run = sorted(r.wall_time for r in result.runs)
    print(result.report())
    print(
        f"speed: {args.runs} runs in {ran:.1f} s on {args.workers} workers "
        f"({started:.1f} s more to start the cluster; {started + ran:.1f} s in all); "
        f"per run median {per_run[len(per_run) // 2]:.3f} s, worst {per_run[-1]:.3f} s"
    )


COLUMNS = (
    "problem",
    "margin",
    "planned_makespan",
    "replan",
    "runs",
    "success_rate",
    "success_low",
    "success_high",
    "goals_lost_per_run",
    "makespan_mean",
    "makespan_p95",
    "makespan_worst",
    "replans_per_run",
    "min_energy_margin",
    "seconds",
)


def _no_plan_row(problem: str, margin: float, replan: bool, runs: int) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(problem=problem, margin=margin, replan=replan, runs=runs)
    return row


def _row(problem: str, margin: float, replan: bool, r: MonteCarloResult) -> dict[str, Any]:
    low, high = r.success_interval
    return {
        "problem": problem,
        "margin": margin,
        "planned_makespan": round(r.planned_makespan, 1),
        "replan": replan,
        "runs": len(r.runs),
        "success_rate": round(r.success_rate, 3),
        "success_low": round(low, 3),
        "success_high": round(high, 3),
        "goals_lost_per_run": round(r.goals_lost_mean, 2),
        "makespan_mean": round(r.makespan_mean, 1),
        "makespan_p95": round(r.makespan_p95, 1),
        "makespan_worst": round(r.makespan_worst, 1),
        "replans_per_run": round(r.replans_mean, 2),
        "min_energy_margin": round(r.min_energy_margin, 2),
        "seconds": round(r.wall_time, 1),
    }


def _markdown(rows: list[dict[str, Any]], header: str) -> str:
    lines = [
        header,
        "",
        "| problem | margin | planned (s) | replanning | success (95 % CI) | goals lost / run "
        "| executed mean (s) | p95 (s) | worst (s) | replans / run | least margin | time (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["success_rate"] is None:
            lines.append(
                f"| {r['problem']} | {100 * r['margin']:.0f} % | no plan "
                f"| {'yes' if r['replan'] else 'no'} | - | - | - | - | - | - | - | - |"
            )
            continue
        lines.append(
            f"| {r['problem']} | {100 * r['margin']:.0f} % | {r['planned_makespan']:.0f} "
            f"| {'yes' if r['replan'] else 'no'} "
            f"| {100 * r['success_rate']:.0f} % ({100 * r['success_low']:.0f}-"
            f"{100 * r['success_high']:.0f}) | {r['goals_lost_per_run']:.2f} "
            f"| {r['makespan_mean']:.0f} | {r['makespan_p95']:.0f} | {r['makespan_worst']:.0f} "
            f"| {r['replans_per_run']:.2f} | {r['min_energy_margin']:.2f} | {r['seconds']:.0f} |"
        )
    return "\n".join(lines) + "\n"


def _plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.5))
    ax = fig.add_subplot()
    colours = {"problem_1": "#4c72b0", "problem_2": "#dd8452", "problem_3": "#55a868"}
    for problem in dict.fromkeys(r["problem"] for r in rows):
        for replan, style in ((False, "--"), (True, "-")):
            cells = [
                r
                for r in rows
                if r["problem"] == problem
                and r["replan"] == replan
                and r["success_rate"] is not None
            ]
            if not cells:
                continue
            x = [100 * r["margin"] for r in cells]
            y = [100 * r["success_rate"] for r in cells]
            err = [
                [100 * (r["success_rate"] - r["success_low"]) for r in cells],
                [100 * (r["success_high"] - r["success_rate"]) for r in cells],
            ]
            ax.errorbar(
                x,
                y,
                yerr=err,
                color=colours.get(problem, "#333333"),
                linestyle=style,
                marker="o",
                capsize=3,
                label=f"{problem}, {'replanning' if replan else 'no replanning'}",
            )
    missing = sorted({100 * r["margin"] for r in rows if r["success_rate"] is None})
    if missing:
        ax.text(
            0.99,
            0.02,
            "no plan at margin " + ", ".join(f"{m:g} %" for m in missing),
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize="small",
        )
    ax.set_xlabel("planning energy margin (% of capacity)")
    ax.set_ylabel("success rate (%), 95 % CI")
    ax.set_ylim(-3, 103)
    ax.set_title(
        f"Success vs margin: 3 AUVs, forecast {FORECAST} m/s, sigma {SIGMA} m/s, "
        f"{rows[0]['runs']} runs",
        fontsize="medium",
    )
    ax.legend(fontsize="small")
    fig.savefig(path, dpi=120, bbox_inches="tight")


def margin(args: argparse.Namespace) -> None:
    """(b): success rate against the planning margin, with and without replanning."""
    has_margin, has_current = _planning_api()
    if not has_margin:
        print("cpfleet.solve has no energy_margin: the margin measurement is skipped")
        return
    if not has_current:
        print("cpfleet.solve has no current: plans are made for still water")
    problems = [f"problem_{p}" for p in args.problems]
    replans = (False,) if args.no_replan else (False, True)
    rows: list[dict[str, Any]] = []
    results: list[dict[str, Any]] = []
    replanner = (
        f"replans by {args.replanner} ({args.replan_time_limit:g} s each"
        + (
            ", for the forecast, the dispatcher expecting what it drains)"
            if args.replan_forecast
            else ", for still water)"
        )
        if not args.no_replan
        else "no replanning column"
    )
    header = (
        f"Success rate against the planning margin: 3 AUVs, forecast current {FORECAST} m/s, "
        f"sigma {SIGMA} m/s per component (uniform per run), {args.runs} runs per cell, "
        f"seed 0; plans {'current-aware' if has_current else 'for still water'} "
        f"(solve, ga, {args.solve_time_limit:g} s, seed 0); {replanner}.\n\n{describe()}"
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    client, cluster = _client(args.workers, args.scheduler)
    try:
        for problem in problems:
            mission = load_preset(problem, robots=3)
            for f in args.margins:
                plan, verdict = _plan(problem, f, args.solve_time_limit, has_current)
                print(f"{problem} margin {100 * f:g} %: {verdict}", flush=True)
                if plan is None:
                    rows.extend(_no_plan_row(problem, f, rp, args.runs) for rp in replans)
                    _write(out, header, rows, results)
                    continue
                for replan in replans:
                    result = monte_carlo(
                        mission,
                        plan,
                        runs=args.runs,
                        current=FORECAST,
                        current_sigma=SIGMA,
                        replan=replan,
                        planner=args.replanner,
                        replan_forecast=args.replan_forecast,
                        replan_margin=f if args.replan_forecast else 0.0,
                        time_limit=args.replan_time_limit,
                        seed=0,
                        scheduler=client,
                        progress=MonteCarloProgressLine(),
                    )
                    row = _row(problem, f, replan, result)
                    rows.append(row)
                    results.append({**row, "result": result.to_dict()})
                    print(
                        f"  {'replanning' if replan else 'no replanning'}: "
                        f"success {100 * row['success_rate']:.0f} %, "
                        f"goals lost/run {row['goals_lost_per_run']}, "
                        f"makespan mean {row['makespan_mean']} s, p95 {row['makespan_p95']} s, "
                        f"replans/run {row['replans_per_run']} ({row['seconds']} s)",
                        flush=True,
                    )
                    _write(out, header, rows, results)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(_markdown(rows, header))
    print(f"wrote {out}/margin.md, margin.csv, margin.json, margin.png")


def _write(
    out: Path, header: str, rows: list[dict[str, Any]], results: list[dict[str, Any]]
) -> None:
    """Write the table, its CSV, every run (JSON) and the plot so far."""
    (out / "margin.md").write_text(_markdown(rows, header), encoding="utf-8")
    with (out / "margin.csv").open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    (out / "margin.json").write_text(json.dumps(results) + "\n", encoding="utf-8")
    if any(r["success_rate"] is not None for r in rows):
        _plot(rows, out / "margin.png")


def _read_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of a ``margin.csv``, typed as :func:`_row` makes them."""
    rows: list[dict[str, Any]] = []
    with path.open(encoding="utf-8", newline="") as fh:
        for raw in csv.DictReader(fh):
            row: dict[str, Any] = {}
            for key, value in raw.items():
                if key == "problem":
                    row[key] = value
                elif key == "replan":
                    row[key] = value == "True"
                elif key == "runs":
                    row[key] = int(value)
                else:
                    row[key] = float(value) if value else None
            rows.append(row)
    return rows


def replot(args: argparse.Namespace) -> None:
    """Draw ``margin.png`` again from ``margin.csv`` in ``--out``."""
    out = Path(args.out)
    _plot(_read_rows(out / "margin.csv"), out / "margin.png")
    print(f"wrote {out / 'margin.png'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("what", choices=("speed", "margin", "replot"))
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", default=None)
    parser.add_argument("--problems", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--margins", type=float, nargs="+", default=[0.0, 0.05, 0.1, 0.2])
    parser.add_argument("--no-replan", action="store_true")
    parser.add_argument("--replanner", choices=("solve", "heuristic"), default="solve")
    parser.add_argument(
        "--replan-forecast",
        action="store_true",
        help="replans plan for the forecast current (the margin with solve)",
    )
    parser.add_argument("--replan-time-limit", type=float, default=2.0)
    parser.add_argument("--solve-time-limit", type=float, default=10.0)
    parser.add_argument("--out", default=str(RESULTS))
    args = parser.parse_args()
    print(describe())
    print(f"solve signature has energy_margin/current: {_planning_api()}")
    sys.stdout.flush()
    if args.what == "speed":
        speed(args)
    elif args.what == "margin":
        margin(args)
    else:
        replot(args)


if __name__ == "__main__":
    main()
