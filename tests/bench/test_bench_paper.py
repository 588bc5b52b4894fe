"""The paper's experiments on a tiny subset: demo, 1 AUV, 0.5 s budget.

CP-SAT runs with one worker and the default deterministic budgets; no
assertion depends on where within the budget the search stops.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from cpfleet.bench.paper import (
    EXPERIMENTS,
    PaperConfig,
    PaperReport,
    _time_cell,
    run_paper,
)
from cpfleet.bench.runs import RunRecord
from cpfleet.bench.tables import as_bool, read_csv

CONFIG = PaperConfig(
    problems=("demo",),
    robots=(1,),
    time_limit=0.5,
    workers=1,
    table3_robots=1,
    fig8_robots=1,
    fig8_currents=((0.0, 0.0), (0.05, 0.03)),
)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> PaperReport:
    out = tmp_path_factory.mktemp("paper")
    lines: list[str] = []
    rep = run_paper(
        out, CONFIG, experiments=("table2", "table3", "fig5_6", "fig8"), progress=lines.append
    )
    assert any(line.startswith("[table2] demo 1 AUV") for line in lines)
    return rep


def test_files_are_written(report: PaperReport) -> None:
    names = {p.name for p in report.out.iterdir()}
    for stem in ("table2", "table3", "fig5_6", "fig8"):
        assert {f"{stem}.csv", f"{stem}.md"} <= names
    assert {"table2_runs.csv", "runs.csv", "paper.md"} <= names
    assert {"table2.png", "table3.png", "fig5.png", "fig6.png", "fig8.png"} <= names
    md = report.markdown.read_text()
    assert "## Table 2" in md and "## Table 3" in md and "## Fig. 8" in md
    assert report.skipped == {}


def test_every_solved_run_passed_both_checks(report: PaperReport) -> None:
    rows = read_csv(report.out / "runs.csv")
    assert {r["experiment"] for r in rows} == {"table2", "table3", "fig5_6", "fig8"}
    for r in rows:
        rec = RunRecord.from_row(r)
        if rec.solved:
            assert rec.checker_valid is True and rec.val_valid is True
            assert rec.makespan_s is not None and rec.makespan_s >= rec.lower_bound_s
            assert rec.first_plan_s is not None and rec.first_plan_s <= rec.solve_s
        else:
            assert rec.reason


def test_table2_has_a_cell_per_fleet_and_refuelling(report: PaperReport) -> None:
    t = report.table("table2")
    (row,) = t.rows
    runs = {r.refuelling: r for r in next(x for x in report.results if x.name == "table2").records}
    assert set(runs) == {"dynamic", "static"}
    for short, ref in (("d", "dynamic"), ("non-d", "static")):
        rec = runs[ref]
        assert row[f"a1_{short}_solved"] == rec.solved
        assert row[f"a1_{short}_cell"] == _time_cell(rec)
        if rec.solved:
            assert row[f"a1_{short}_makespan_min"] == pytest.approx((rec.makespan_s or 0) / 60)


def test_runs_are_shared_between_experiments(report: PaperReport) -> None:
    by_name = {x.name: x.records for x in report.results}
    t2 = next(r for r in by_name["table2"] if r.refuelling == "dynamic")
    t3 = next(r for r in by_name["table3"] if r.variant == "baseline")
    f5 = next(r for r in by_name["fig5_6"] if r.mode == "ga")
    assert t3 == t2.relabel("table3")  # the same solve, not a second one
    assert f5 == t2.relabel("fig5_6")
    assert {r.variant for r in by_name["table3"]} == {
        "baseline",
        "consumption-0.5",
        "capacity-3",
        "speed-0.2",
    }
    assert {r.mode for r in by_name["fig5_6"]} == {"ga", "joint"}


def test_fig5_6_rows_match_the_runs(report: PaperReport) -> None:
    (row,) = report.table("fig5_6").rows
    recs = {r.mode: r for r in next(x for x in report.results if x.name == "fig5_6").records}
    for mode, rec in recs.items():
        assert row[f"{mode}_lower_bound_s"] == rec.lower_bound_s
        assert row[f"{mode}_makespan_s"] == (rec.makespan_s if rec.solved else None)


def test_fig8_executes_the_plan_per_current(report: PaperReport) -> None:
    rows = read_csv(report.out / "fig8.csv")
    assert [r["current"] for r in rows] == ["none", "(0.05, 0.03) m/s"]
    (rec,) = next(x for x in report.results if x.name == "fig8").records
    for r in rows:
        if not rec.solved:
            assert r["note"] == "no accepted plan"
            continue
        planned, executed = float(r["planned_makespan_s"]), float(r["executed_makespan_s"])
        assert planned == pytest.approx(rec.makespan_s)
        assert executed > 0
        assert float(r["ratio"]) == pytest.approx(executed / planned)
        assert as_bool(r["success"]) is not None


def test_time_cell_tells_unsolved_runs_apart() -> None:
    base = RunRecord(
        experiment="t",
        problem="p",
        robots=1,
        variant="baseline",
        refuelling="dynamic",
        mode="ga",
        time_limit=1.0,
        seed=0,
        ceiling=True,
        status="feasible",
        solved=True,
        first_plan_s=0.25,
        solve_s=1.0,
        makespan_s=100.0,
        first_makespan_s=120.0,
        lower_bound_s=50.0,
        gap=0.5,
        distance_m=10.0,
        actions=4,
        reach_violations=0,
        checker_valid=True,
        val_valid=True,
        reason="",
    )
    assert _time_cell(base) == "0.25"
    assert _time_cell(replace(base, solved=False, val_valid=False)) == "invalid"
    assert _time_cell(replace(base, solved=False, status="infeasible", first_plan_s=None)) == (
        "infeasible"
    )
    unknown = replace(base, solved=False, status="unknown", first_plan_s=None)
    assert _time_cell(unknown) == "-"
    assert _time_cell(replace(unknown, reach_violations=2)) == "out of reach"


def test_config_validates() -> None:
    with pytest.raises(ValueError, match="time_limit"):
        PaperConfig(time_limit=0)
    with pytest.raises(ValueError, match="workers"):
        PaperConfig(workers=0)
    with pytest.raises(ValueError, match="ceiling=False needs deterministic"):
        PaperConfig(ceiling=False, deterministic=False)
    quick = PaperConfig.quick(workers=1)
    assert quick.workers == 1 and quick.sweep_budget == 2.0
    assert set(EXPERIMENTS) == {"table2", "table3", "fig5_6", "fig8", "fig4"}
    with pytest.raises(ValueError, match="unknown experiment"):
        run_paper(Path("unused"), CONFIG, experiments=("table9",))


def test_a_crashing_solve_is_recorded_and_the_table_goes_on(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from cpfleet.bench import paper

    def crash(*_args: object, **_kwargs: object) -> None:
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(paper, "run_cpfleet", crash)
    cache = paper.RunCache(CONFIG)
    result = paper.table2(cache)
    assert len(result.records) == 2
    for rec in result.records:
        assert rec.status == "error" and not rec.solved
        assert rec.reason == "RuntimeError: solver exploded"
    (row,) = result.tables[0].rows
    assert row["a1_d_cell"] == "error" and row["a1_non-d_cell"] == "error"
