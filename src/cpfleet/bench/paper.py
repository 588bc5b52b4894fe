"""The paper's evaluation, measured on cpfleet: Tables 2 and 3, Figs. 4, 5, 6 and 8.

Each experiment is a function returning :class:`~cpfleet.bench.tables.Table`
objects built from measured :class:`~cpfleet.bench.runs.RunRecord` runs:

* :func:`table2`: dynamic vs static refuelling point (static: one docking
  point at the TC), problems x 1-3 AUVs: solved or not, time to the first plan
  and makespan.
* :func:`table3`: the numeric variants (consumption rate 0.1 and 0.5, data
  capacity 3, average forward speed 0.2) with 2 AUVs: time and makespan.
* :func:`fig5_6`: makespan (Fig. 5) and planning time (Fig. 6) for 1, 2 and 3
  AUVs in cpfleet's ``ga`` and ``joint`` modes, with cpfleet's lower bounds.
* :func:`fig8`: planned vs executed mission time in cpfleet's simulator, with
  and without a sea current.
* Fig. 4 is the Dask sweep of :mod:`cpfleet.bench.sweep`.

Runs with the same settings are shared between experiments through a
:class:`RunCache` (the 2-AUV dynamic ``ga`` run is a cell of Table 2, the
baseline of Table 3 and a bar of Figs. 5 and 6).  Every plan counted as solved
was accepted by cpfleet's checker and by VAL.

:func:`run_paper` runs the selected experiments and writes CSV, markdown and
PNG files into one folder.
"""

from __future__ import annotations

import importlib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from cpfleet.bench.runs import RUN_COLUMNS, RunRecord, error_record, record_of, run_cpfleet
from cpfleet.bench.sweep import (
    FULL_AXIS,
    QUICK_REGIONS,
    QUICK_ROBOTS,
    ProgressLine,
    SweepSummary,
    fig4_table,
    grid,
    run_sweep,
)
from cpfleet.bench.tables import Row, Table, read_csv, write_csv
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan

__all__ = [
    "EXPERIMENTS",
    "FIG8_CURRENTS",
    "PaperConfig",
    "PaperReport",
    "RunCache",
    "fig5_6",
    "fig8",
    "run_paper",
    "table2",
    "table3",
]

#: The experiments :func:`run_paper` knows, in the order it runs them.
EXPERIMENTS: tuple[str, ...] = ("table2", "table3", "fig5_6", "fig8", "fig4")

#: Sea currents (u, v) in m/s of Fig. 8: still water, a mild and a strong current
#: (the AUVs cruise at 0.33 m/s through the water).
FIG8_CURRENTS: tuple[tuple[float, float], ...] = ((0.0, 0.0), (0.05, 0.03), (0.15, 0.1))

#: Table 3's columns: ``(label, variant)``; ``None`` is the baseline mission.
TABLE3_VARIANTS: tuple[tuple[str, str | None], ...] = (
    ("consumption_rate = 0.1", None),
    ("consumption_rate = 0.5", "consumption-0.5"),
    ("data_capacity = 3", "capacity-3"),
    ("avg_forward_speed = 0.2", "speed-0.2"),
)

ALL_PROBLEMS: tuple[str, ...] = tuple(f"problem_{i}" for i in range(1, 7))

Mode = Literal["ga", "joint"]


@dataclass(frozen=True)
class PaperConfig:
    """Settings of a paper run.

    Attributes
    ----------
    problems
        Presets of Tables 2, 3 and Figs. 5, 6, 8.
    robots
        Fleet sizes of Table 2 and Figs. 5 and 6.
    time_limit
        cpfleet's budget per run (s).
    workers
        CP-SAT workers per run, and Dask workers of the sweep.
    seed
        Seed of every solve.
    table3_robots
        Fleet size of Table 3 (the paper's: 2).
    fig8_robots
        Fleet size of Fig. 8's plans.
    fig8_problems
        Presets of Fig. 8 (default: ``problems``).
    fig8_currents
        Sea currents ``(u, v)`` (m/s) Fig. 8's plans are executed in.
    sweep_regions, sweep_robots
        The Fig. 4 grid.
    sweep_time_limit
        cpfleet's budget per grid point (``None``: ``time_limit``).
    use_val
        Check every plan with VAL too.
    deterministic
        Budgets counted in deterministic work, as :func:`cpfleet.solve` does by
        default: two runs on an idle machine give the same plans (``False``:
        wall-clock budgets, which may give shorter plans on a fast machine
        and do not reproduce).
    ceiling
        Whether ``time_limit`` is each run's wall-clock ceiling (the default).
        ``False`` (needs ``deterministic``): it only sizes the stages' work,
        so that every run's plan is the same on any machine, however fast or
        loaded, and a run may take longer than ``time_limit``.  The Fig. 4
        sweep keeps its ceiling: it counts the missions solved within the time.
    """

    problems: tuple[str, ...] = ALL_PROBLEMS
    robots: tuple[int, ...] = (1, 2, 3)
    time_limit: float = 60.0
    workers: int = 2
    seed: int = 0
    table3_robots: int = 2
    fig8_robots: int = 3
    fig8_problems: tuple[str, ...] | None = None
    fig8_currents: tuple[tuple[float, float], ...] = FIG8_CURRENTS
    sweep_regions: tuple[int, ...] = FULL_AXIS
    sweep_robots: tuple[int, ...] = FULL_AXIS
    sweep_time_limit: float | None = 10.0
    use_val: bool = True
    deterministic: bool = True
    ceiling: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_limit) and self.time_limit > 0):
            raise ValueError(f"time_limit must be > 0, got {self.time_limit}")
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {self.workers}")
        if not self.problems:
            raise ValueError("problems must name at least one preset")
        if not self.ceiling and not self.deterministic:
            raise ValueError("ceiling=False needs deterministic=True: the budgets must be work")

    @classmethod
    def quick(cls, **changes: Any) -> PaperConfig:
        """A small configuration that runs in a few minutes on two cores."""
        values: dict[str, Any] = {
            "problems": ("problem_1", "problem_2"),
            "time_limit": 3.0,
            "fig8_problems": ("problem_1",),
            "sweep_regions": QUICK_REGIONS,
            "sweep_robots": QUICK_ROBOTS,
            "sweep_time_limit": 2.0,
        }
        values.update(changes)
        return cls(**values)

    @property
    def sweep_budget(self) -> float:
        return self.sweep_time_limit if self.sweep_time_limit is not None else self.time_limit


@dataclass(frozen=True)
class _CachedRun:
    record: RunRecord
    mission: Mission
    plan: TimedPlan | None


RunProgress = Callable[[RunRecord], None]


class RunCache:
    """Runs keyed by their settings, so experiments share identical runs.

    A solve that raises is recorded as a run of status ``error`` (unsolved,
    with the exception as reason), and the experiments go on.

    Parameters
    ----------
    config
        Budget, seed, workers and checks of every run.
    progress
        Called with each new record.
    """

    def __init__(self, config: PaperConfig, progress: RunProgress | None = None) -> None:
        self.config = config
        self.progress = progress
        self._runs: dict[tuple[str, int, str, str, str], _CachedRun] = {}

    def __len__(self) -> int:
        return len(self._runs)

    def get(
        self,
        problem: str,
        robots: int,
        *,
        variant: str | None = None,
        refuelling: str = "dynamic",
        mode: Mode = "ga",
        experiment: str,
    ) -> RunRecord:
        """The record of a run with these settings, solving it the first time it is asked for."""
        return self._get(problem, robots, variant, refuelling, mode, experiment).record

    def plan(
        self, problem: str, robots: int, *, mode: Mode = "ga", experiment: str
    ) -> tuple[Mission, TimedPlan | None, RunRecord]:
        """Mission, plan and record of the baseline dynamic run of ``problem``."""
        run = self._get(problem, robots, None, "dynamic", mode, experiment)
        return run.mission, run.plan, run.record

    def _get(
        self,
        problem: str,
        robots: int,
        variant: str | None,
        refuelling: str,
        mode: Mode,
        experiment: str,
    ) -> _CachedRun:
        from cpfleet.scenarios import load_preset, with_static_refuelling

        key = (problem, robots, variant or "baseline", refuelling, mode)
        cached = self._runs.get(key)
        if cached is not None:
            return _CachedRun(cached.record.relabel(experiment), cached.mission, cached.plan)
        mission = load_preset(problem, robots, variant=variant)
        if refuelling == "static":
            mission = with_static_refuelling(mission)
        c = self.config
        labels: dict[str, Any] = {
            "experiment": experiment,
            "problem": problem,
            "robots": robots,
            "variant": variant or "baseline",
            "refuelling": refuelling,
            "time_limit": c.time_limit,
            "seed": c.seed,
        }
        t0 = time.perf_counter()
        try:
            run = run_cpfleet(
                mission,
                mode=mode,
                time_limit=c.time_limit,
                seed=c.seed,
                workers=c.workers,
                deterministic=c.deterministic,
                ceiling=c.ceiling,
                use_val=c.use_val,
            )
        except Exception as exc:  # a crashing solve is a measured failure, not the end
            record = error_record(
                exc, mode=mode, seconds=time.perf_counter() - t0, ceiling=c.ceiling, **labels
            )
            cached = _CachedRun(record, mission, None)
        else:
            record = record_of(run, **labels)
            cached = _CachedRun(record, mission, run.result.plan if run.solved else None)
        self._runs[key] = cached
        if self.progress is not None:
            self.progress(record)
        return cached


def _budget(config: PaperConfig) -> str:
    """The per-run budget in words: seconds, and whether they are a ceiling."""
    if config.ceiling:
        return f"{config.time_limit:g} s"
    return f"{config.time_limit:g} s of work (no ceiling)"


def _time_cell(record: RunRecord) -> str:
    if record.solved and record.first_plan_s is not None:
        return f"{record.first_plan_s:.2f}"
    if record.status == "infeasible":
        return "infeasible"
    if record.status == "error":
        return "error"
    if record.reach_violations and record.first_plan_s is None:
        return "out of reach"
    if record.first_plan_s is not None and not record.solved:
        return "invalid"
    return "-"


def _minutes(seconds: float | None) -> float | None:
    return seconds / 60.0 if seconds is not None else None


def _records_table(name: str, title: str, records: Sequence[RunRecord]) -> Table:
    return Table(
        name=f"{name}_runs", title=title, columns=RUN_COLUMNS, rows=[r.to_row() for r in records]
    )


@dataclass
class ExperimentResult:
    """Tables of one experiment: the pivoted view(s) and the raw runs."""

    name: str
    tables: list[Table]
    records: list[RunRecord] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)


def table2(cache: RunCache) -> ExperimentResult:
    """Table 2: dynamic vs static refuelling point, every problem and fleet size.

    A cell gives the seconds to the first plan when the plan is accepted,
    ``infeasible`` when cpfleet proved the mission infeasible, ``out of
    reach`` when no plan was found and the layout has energy-reach problems
    (:func:`cpfleet.scenarios.reach_violations`: no plan can exist),
    ``invalid`` when its plan was rejected and ``-`` when no plan was found in
    the budget.
    """
    c = cache.config
    records: list[RunRecord] = []
    rows: list[Row] = []
    columns: list[str] = ["problem"]
    shown: list[str] = ["problem"]
    headers: dict[str, str] = {}
    for robots in c.robots:
        for short in ("d", "non-d"):
            base = f"a{robots}_{short}"
            columns += [f"{base}_solved", f"{base}_first_plan_s", f"{base}_makespan_s"]
            shown += [f"{base}_cell", f"{base}_makespan_min"]
            headers[f"{base}_cell"] = f"{robots} AUV {short}: time (s)"
            headers[f"{base}_makespan_min"] = f"{robots} AUV {short}: makespan (min)"
    for problem in c.problems:
        row: Row = {"problem": problem}
        for robots in c.robots:
            for ref, short in (("dynamic", "d"), ("static", "non-d")):
                rec = cache.get(problem, robots, refuelling=ref, mode="ga", experiment="table2")
                records.append(rec)
                base = f"a{robots}_{short}"
                row[f"{base}_solved"] = rec.solved
                row[f"{base}_first_plan_s"] = rec.first_plan_s if rec.solved else None
                row[f"{base}_makespan_s"] = rec.makespan_s if rec.solved else None
                row[f"{base}_cell"] = _time_cell(rec)
                row[f"{base}_makespan_min"] = _minutes(rec.makespan_s) if rec.solved else None
        rows.append(row)
    solved_d = sum(1 for r in records if r.solved and r.refuelling == "dynamic")
    solved_s = sum(1 for r in records if r.solved and r.refuelling == "static")
    per = len(records) // 2
    pivot = Table(
        name="table2",
        title="Table 2: dynamic (d) vs static (non-d) refuelling point, cpfleet ga mode",
        columns=(*columns, *[s for s in shown if s != "problem"]),
        rows=rows,
        shown=tuple(shown),
        headers=headers,
        notes=[
            f"Solved: dynamic {solved_d}/{per}, static {solved_s}/{per}. "
            f"Budget {_budget(c)} per run, {c.workers} CP-SAT worker(s), seed {c.seed}.",
            "Time: seconds to cpfleet's first plan (the paper's planning time); makespan: "
            "the best plan within the budget. A plan counts only when cpfleet's checker "
            "and VAL both accept it. `-`: no plan within the budget; `out of reach`: no plan "
            "and the layout is beyond the AUVs' energy reach (no plan exists); `invalid`: "
            "the plan was rejected.",
        ],
    )
    return ExperimentResult(
        "table2", [pivot, _records_table("table2", "Table 2 runs", records)], records
    )


def table3(cache: RunCache) -> ExperimentResult:
    """Table 3: the numeric variants with ``table3_robots`` AUVs, time and makespan."""
    c = cache.config
    robots = c.table3_robots
    records: list[RunRecord] = []
    rows: list[Row] = []
    columns = ["problem"]
    shown = ["problem"]
    headers: dict[str, str] = {}
    for i, (label, _variant) in enumerate(TABLE3_VARIANTS):
        base = f"v{i}"
        columns += [
            f"{base}_solved",
            f"{base}_first_plan_s",
            f"{base}_makespan_s",
            f"{base}_lower_bound_s",
        ]
        shown += [f"{base}_cell", f"{base}_makespan_min"]
        headers[f"{base}_cell"] = f"{label}: time (s)"
        headers[f"{base}_makespan_min"] = f"{label}: makespan (min)"
    for problem in c.problems:
        row: Row = {"problem": problem}
        for i, (_label, variant) in enumerate(TABLE3_VARIANTS):
            rec = cache.get(problem, robots, variant=variant, mode="ga", experiment="table3")
            records.append(rec)
            base = f"v{i}"
            row[f"{base}_solved"] = rec.solved
            row[f"{base}_first_plan_s"] = rec.first_plan_s if rec.solved else None
            row[f"{base}_makespan_s"] = rec.makespan_s if rec.solved else None
            row[f"{base}_lower_bound_s"] = rec.lower_bound_s
            row[f"{base}_cell"] = _time_cell(rec)
            row[f"{base}_makespan_min"] = _minutes(rec.makespan_s) if rec.solved else None
        rows.append(row)
    solved = sum(1 for r in records if r.solved)
    pivot = Table(
        name="table3",
        title=f"Table 3: numeric variants, {robots} AUVs, cpfleet ga mode",
        columns=(*columns, *[s for s in shown if s != "problem"]),
        rows=rows,
        shown=tuple(shown),
        headers=headers,
        notes=[
            f"Solved {solved}/{len(records)}. Budget {_budget(c)} per run. Each variant "
            "changes one AUV setting of the baseline (consumption_rate 0.1, "
            "avg_forward_speed 0.33, data capacity 5).",
            "Time: seconds to the first plan; makespan: the best plan within the budget. "
            "`out of reach`: no plan, and some point or dock is beyond the AUVs' energy reach "
            "with this setting (no plan exists); `-`: no plan within the budget.",
        ],
    )
    return ExperimentResult(
        "table3", [pivot, _records_table("table3", "Table 3 runs", records)], records
    )


def fig5_6(cache: RunCache, modes: Sequence[Mode] = ("ga", "joint")) -> ExperimentResult:
    """Figs. 5 and 6: makespan and planning time per fleet size and mode, with bounds."""
    c = cache.config
    records: list[RunRecord] = []
    rows: list[Row] = []
    for robots in c.robots:
        for problem in c.problems:
            row: Row = {"problem": problem, "robots": robots}
            for mode in modes:
                rec = cache.get(problem, robots, mode=mode, experiment="fig5_6")
                records.append(rec)
                row[f"{mode}_solved"] = rec.solved
                row[f"{mode}_makespan_s"] = rec.makespan_s if rec.solved else None
                row[f"{mode}_first_makespan_s"] = rec.first_makespan_s if rec.solved else None
                row[f"{mode}_lower_bound_s"] = rec.lower_bound_s
                row[f"{mode}_gap"] = rec.gap if rec.solved else None
                row[f"{mode}_first_plan_s"] = rec.first_plan_s if rec.solved else None
                row[f"{mode}_solve_s"] = rec.solve_s
            rows.append(row)
    columns = ["problem", "robots"]
    headers = {"problem": "problem", "robots": "AUVs"}
    digits: dict[str, int] = {}
    for mode in modes:
        for col, head in (
            ("solved", "solved"),
            ("makespan_s", "makespan (s)"),
            ("first_makespan_s", "first makespan (s)"),
            ("lower_bound_s", "lower bound (s)"),
            ("gap", "gap"),
            ("first_plan_s", "first plan (s)"),
            ("solve_s", "solve (s)"),
        ):
            columns.append(f"{mode}_{col}")
            headers[f"{mode}_{col}"] = f"{mode}: {head}"
        digits[f"{mode}_gap"] = 3
        digits[f"{mode}_first_plan_s"] = 2
    table = Table(
        name="fig5_6",
        title="Figs. 5 and 6: makespan, lower bound and planning time per fleet size",
        columns=tuple(columns),
        rows=rows,
        headers=headers,
        digits=digits,
        notes=[
            f"Budget {_budget(c)} per run, {c.workers} CP-SAT worker(s). "
            "ga: goal allocation first, then CP-SAT over each AUV's share (the paper's GA+TP); "
            "joint: CP-SAT also chooses the allocation. Gap = (makespan - bound) / makespan; "
            "the joint bound holds for every plan of cpfleet's route model, the ga bound "
            "within the allocation.",
        ],
    )
    return ExperimentResult(
        "fig5_6", [table, _records_table("fig5_6", "Figs. 5-6 runs", records)], records
    )


def _simulate(mission: Mission, plan: TimedPlan, current: tuple[float, float]) -> Any:
    module = importlib.import_module("cpfleet.simulator")
    simulate = getattr(module, "simulate", None)
    if not callable(simulate):
        raise ImportError("cpfleet.simulator has no simulate()")
    return simulate(mission, plan, current=current)


def current_label(current: tuple[float, float]) -> str:
    """``none`` for still water, else ``(u, v) m/s``."""
    if current == (0.0, 0.0):
        return "none"
    return f"({current[0]:g}, {current[1]:g}) m/s"


#: Columns of the Fig. 8 table.
FIG8_COLUMNS: tuple[str, ...] = (
    "problem",
    "robots",
    "current",
    "current_u",
    "current_v",
    "planned_makespan_s",
    "executed_makespan_s",
    "ratio",
    "success",
    "goals_lost",
    "errors",
    "min_energy_margin",
    "sim_s",
    "note",
)


def fig8(
    cache: RunCache, currents: Sequence[tuple[float, float]] = FIG8_CURRENTS
) -> ExperimentResult:
    """Fig. 8: planned vs executed mission time in the simulator, per sea current.

    Each problem's ``ga`` plan (``fig8_robots`` AUVs) is executed as it is, with
    no replanning, in still water and in each current of ``currents``.

    Raises
    ------
    ImportError
        When cpfleet's simulator is not available.
    """
    c = cache.config
    problems = c.fig8_problems if c.fig8_problems is not None else c.problems
    rows: list[Row] = []
    records: list[RunRecord] = []
    for problem in problems:
        mission, plan, rec = cache.plan(problem, c.fig8_robots, experiment="fig8")
        records.append(rec)
        for flow in currents:
            row: Row = {
                "problem": problem,
                "robots": c.fig8_robots,
                "current": current_label(flow),
                "current_u": flow[0],
                "current_v": flow[1],
                "planned_makespan_s": rec.makespan_s if plan is not None else None,
            }
            if plan is None:
                row["note"] = "no accepted plan"
                rows.append(row)
                continue
            t0 = time.perf_counter()
            sim = _simulate(mission, plan, flow)
            executed = float(sim.executed_makespan)
            planned = float(sim.planned_makespan)
            margins = dict(getattr(sim, "min_energy_margin", {}))
            row.update(
                planned_makespan_s=planned,
                executed_makespan_s=executed,
                ratio=executed / planned if planned > 0 else None,
                success=bool(sim.success),
                goals_lost=len(sim.goals_lost),
                errors=len(sim.errors),
                min_energy_margin=min(margins.values()) if margins else None,
                sim_s=time.perf_counter() - t0,
                note="" if sim.success else _first_error(sim),
            )
            rows.append(row)
    table = Table(
        name="fig8",
        title="Fig. 8: planned vs executed mission time (cpfleet simulator, ga plans)",
        columns=FIG8_COLUMNS,
        rows=rows,
        shown=(
            "problem",
            "robots",
            "current",
            "planned_makespan_s",
            "executed_makespan_s",
            "ratio",
            "success",
            "goals_lost",
            "errors",
            "min_energy_margin",
            "note",
        ),
        headers={
            "planned_makespan_s": "planned (s)",
            "executed_makespan_s": "executed (s)",
            "ratio": "executed/planned",
            "goals_lost": "goals lost",
            "min_energy_margin": "least energy margin",
            "robots": "AUVs",
        },
        digits={"ratio": 3},
        notes=[
            "The plan is executed as it is (no replanning) in cpfleet's kinematic simulator; "
            "a constant, uniform current (u, v) in m/s. Executed: when the last action that "
            "ran ended; success: every goal achieved without an error event; energy margin: "
            "least battery level above the navigation reserve over the AUVs.",
        ],
    )
    return ExperimentResult("fig8", [table], records)


def _first_error(sim: Any) -> str:
    errors = list(getattr(sim, "errors", ()))
    if not errors:
        lost = len(getattr(sim, "goals_lost", ()))
        return f"{lost} goal(s) lost" if lost else ""
    text = " ".join(str(errors[0]).split())
    return text if len(text) <= 120 else text[:117] + "..."


def fig4(
    config: PaperConfig,
    out: Path,
    *,
    scheduler: str | None = None,
    processes: bool = True,
    progress: Callable[..., None] | None = None,
) -> tuple[ExperimentResult, SweepSummary]:
    """Fig. 4: the regions x robots sweep on Dask, streamed into ``out/fig4_sweep.csv``."""
    points = grid(
        config.sweep_regions,
        config.sweep_robots,
        time_limit=config.sweep_budget,
        seed=config.seed,
        workers=1,
        use_val=config.use_val,
    )
    csv_path = out / "fig4_sweep.csv"
    summary = run_sweep(
        points,
        csv_path,
        n_workers=config.workers,
        scheduler=scheduler,
        processes=processes,
        progress=progress,
    )
    table = fig4_table(read_csv(csv_path), time_limit=config.sweep_budget)
    table.notes.append(
        f"Grid: regions {_axis(config.sweep_regions)} x robots {_axis(config.sweep_robots)}, "
        f"{len(points)} points; this run ran {summary.ran}, skipped {summary.skipped} "
        f"already in {csv_path.name}, {summary.failed} errored; {summary.seconds:.1f} s."
    )
    return ExperimentResult("fig4", [table]), summary


def _axis(values: Sequence[int]) -> str:
    vals = list(values)
    if len(vals) > 2 and vals == list(range(vals[0], vals[-1] + 1)):
        return f"{vals[0]}..{vals[-1]}"
    return ",".join(str(v) for v in vals)


@dataclass
class PaperReport:
    """What :func:`run_paper` wrote."""

    out: Path
    results: list[ExperimentResult]
    markdown: Path
    skipped: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0

    def table(self, name: str) -> Table:
        """The table called ``name``.

        Raises
        ------
        KeyError
            When no experiment produced it.
        """
        for res in self.results:
            for t in res.tables:
                if t.name == name:
                    return t
        raise KeyError(name)


def _plot(name: str, out: Path, result: ExperimentResult, config: PaperConfig) -> list[Path]:
    from cpfleet.bench import plots

    return plots.save_experiment_figures(name, result.tables[0], out, robots=config.robots)


def run_paper(
    out: str | Path,
    config: PaperConfig,
    *,
    experiments: Sequence[str] = EXPERIMENTS,
    scheduler: str | None = None,
    processes: bool = True,
    progress: Callable[[str], None] | None = None,
    plots: bool = True,
) -> PaperReport:
    """Run the selected experiments and write their tables and figures into ``out``.

    Parameters
    ----------
    out
        Output folder (created).
    config
        The settings.
    experiments
        A subset of :data:`EXPERIMENTS`.
    scheduler
        Dask scheduler address for the Fig. 4 sweep (``None``: a local cluster).
    processes
        Local sweep workers are processes (``False``: threads).
    progress
        Called with a line of text per finished run.
    plots
        Also write PNG figures.

    Returns
    -------
    PaperReport
        The results and the path of ``paper.md``, which holds every table.

    Raises
    ------
    ValueError
        On an unknown experiment name.
    """
    unknown = [e for e in experiments if e not in EXPERIMENTS]
    if unknown:
        raise ValueError(
            f"unknown experiment(s) {', '.join(unknown)}; expected some of {', '.join(EXPERIMENTS)}"
        )
    t0 = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)

    def say(text: str) -> None:
        if progress is not None:
            progress(text)

    def on_record(rec: RunRecord) -> None:
        verdict = "solved" if rec.solved else f"UNSOLVED ({rec.status})"
        first = f"{rec.first_plan_s:.2f} s" if rec.first_plan_s is not None else "-"
        span = f"{rec.makespan_s:.1f} s" if rec.makespan_s is not None else "-"
        say(
            f"[{rec.experiment}] {rec.problem} {rec.robots} AUV {rec.variant} {rec.refuelling} "
            f"{rec.mode}: {verdict}, first plan {first}, makespan {span}, "
            f"bound {rec.lower_bound_s:.1f} s"
        )

    cache = RunCache(config, on_record)
    results: list[ExperimentResult] = []
    skipped: dict[str, str] = {}
    for name in EXPERIMENTS:
        if name not in experiments:
            continue
        say(f"== {name}")
        result: ExperimentResult
        if name == "table2":
            result = table2(cache)
        elif name == "table3":
            result = table3(cache)
        elif name == "fig5_6":
            result = fig5_6(cache)
        elif name == "fig8":
            try:
                result = fig8(cache, config.fig8_currents)
            except ImportError as exc:
                skipped[name] = f"the simulator is not available ({exc})"
                say(f"fig8 skipped: {skipped[name]}")
                continue
        else:
            line = ProgressLine()
            result, _summary = fig4(
                config,
                folder,
                scheduler=scheduler,
                processes=processes,
                progress=line if progress is not None else None,
            )
        for t in result.tables:
            t.write(folder)
        if plots:
            result.figures = _plot(name, folder, result, config)
        results.append(result)
    all_records = [r for res in results for r in res.records]
    if all_records:
        write_csv(folder / "runs.csv", RUN_COLUMNS, [r.to_row() for r in all_records])
    md = _paper_markdown(config, results, skipped, time.perf_counter() - t0)
    md_path = folder / "paper.md"
    md_path.write_text(md, encoding="utf-8")
    return PaperReport(folder, results, md_path, skipped, time.perf_counter() - t0)


def _paper_markdown(
    config: PaperConfig,
    results: Sequence[ExperimentResult],
    skipped: dict[str, str],
    seconds: float,
) -> str:
    ran = {res.name for res in results}
    scope: list[str] = []
    if ran - {"fig4"}:
        scope.append(
            f"Problems {', '.join(config.problems)}; fleets {_axis(config.robots)} AUVs; "
            f"budget {_budget(config)} per run"
        )
    if "fig4" in ran:
        scope.append(
            f"Fig. 4 grid regions {_axis(config.sweep_regions)} x robots "
            f"{_axis(config.sweep_robots)}, {config.sweep_budget:g} s per point"
        )
    lines = [
        "# cpfleet on the evaluation of Carreno et al. (ICAPS 2019)",
        "",
        "; ".join(scope or ["No experiment ran"])
        + f"; {config.workers} worker(s); seed {config.seed}; "
        f"VAL {'on' if config.use_val else 'off'}. Total {seconds:.1f} s.",
        "",
    ]
    for res in results:
        for t in res.tables:
            if t.name.endswith("_runs"):
                continue
            lines.append(t.to_markdown())
        for fig in res.figures:
            lines.append(f"![{fig.stem}]({fig.name})\n")
    for name, why in skipped.items():
        lines.append(f"## {name}\n\nNot run: {why}.\n")
    return "\n".join(lines)
