"""The Fig. 4 sweep on Dask: streaming into the CSV, skipping on rerun, the summary."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from cpfleet.bench.sweep import (
    KEY_COLUMNS,
    SWEEP_COLUMNS,
    ProgressLine,
    SweepPoint,
    SweepProgress,
    fig4_table,
    grid,
    run_point,
    run_sweep,
)
from cpfleet.bench.tables import Row, as_bool, as_float, read_csv

pytest.importorskip("distributed")

BUDGET = 0.5


def test_grid_orders_small_missions_first() -> None:
    points = grid((1, 2), (2, 1), time_limit=1.0)
    assert len(points) == 8
    sizes = [p.regions * p.robots for p in points]
    assert sizes == sorted(sizes)
    assert len({p.key() for p in points}) == 8
    assert points[0].key() == ("1", "1", "dynamic", "ga", "1.0", "0")


def test_a_failing_point_is_a_row_not_an_exception() -> None:
    row = run_point(SweepPoint(0, 1, "dynamic", BUDGET))
    assert row["status"] == "error"
    assert row["solved"] is False
    assert "regions" in str(row["reason"])


def test_sweep_streams_rows_and_skips_them_on_rerun(tmp_path: Path) -> None:
    csv_path = tmp_path / "fig4_sweep.csv"
    points = grid((1, 2), (1, 2), refuelling=("dynamic",), time_limit=BUDGET)
    seen: list[SweepProgress] = []
    summary = run_sweep(points, csv_path, n_workers=2, processes=True, progress=seen.append)
    errors = [p.row["reason"] for p in seen if p.row["status"] == "error"]
    assert (summary.ran, summary.skipped, summary.failed) == (4, 0, 0), errors
    assert [p.done for p in seen] == [1, 2, 3, 4]
    assert all(p.total == 4 for p in seen)
    rows = read_csv(csv_path)
    assert len(rows) == 4
    assert set(rows[0]) == set(SWEEP_COLUMNS)
    assert {(r["regions"], r["robots"]) for r in rows} == {
        ("1", "1"),
        ("1", "2"),
        ("2", "1"),
        ("2", "2"),
    }
    for r in rows:
        solved = as_bool(r["solved"])
        assert solved == (as_bool(r["checker_valid"]) is True and as_bool(r["val_valid"]) is True)
        if solved:
            makespan, bound = as_float(r["makespan_s"]), as_float(r["lower_bound_s"])
            assert makespan is not None and bound is not None and makespan >= bound

    # a rerun of the same grid runs nothing (no cluster is even started) ...
    again = run_sweep(points, csv_path, n_workers=2)
    assert (again.ran, again.skipped) == (0, 4)
    # ... and a grown grid runs only the new points, here in-process threads
    more = points + grid((1,), (1,), refuelling=("static",), time_limit=BUDGET)
    grown = run_sweep(more, csv_path, n_workers=1, processes=False)
    assert (grown.ran, grown.skipped) == (1, 4)
    rows = read_csv(csv_path)
    assert len(rows) == 5
    assert len({tuple(r[c] for c in KEY_COLUMNS) for r in rows}) == 5

    table = fig4_table(rows, time_limit=BUDGET)
    by_robots = {r["robots"]: r for r in table.rows}
    assert set(by_robots) == {1, 2}
    assert by_robots[1]["regions_tried"] == 2
    solved_dynamic = sum(
        1
        for r in rows
        if r["robots"] == "1" and r["refuelling"] == "dynamic" and as_bool(r["solved"])
    )
    assert by_robots[1]["dynamic_solved"] == solved_dynamic
    assert by_robots[1]["static_solved"] == sum(
        1
        for r in rows
        if r["robots"] == "1" and r["refuelling"] == "static" and as_bool(r["solved"])
    )
    assert fig4_table(rows, time_limit=99.0).rows == []


def test_fig4_table_counts_from_rows() -> None:
    def row(
        regions: int, robots: int, ref: str, solved: bool, span: float | None
    ) -> dict[str, str]:
        return {
            "regions": str(regions),
            "robots": str(robots),
            "refuelling": ref,
            "mode": "ga",
            "time_limit": "1.0",
            "seed": "0",
            "solved": "true" if solved else "false",
            "makespan_s": "" if span is None else str(span),
        }

    rows = [
        row(1, 1, "dynamic", True, 100.0),
        row(1, 1, "static", True, 150.0),
        row(3, 1, "dynamic", True, 300.0),
        row(3, 1, "static", False, None),
        row(5, 1, "dynamic", False, None),
        row(5, 1, "static", False, None),
    ]
    (only,) = fig4_table(rows).rows
    assert only["dynamic_solved"] == 2 and only["static_solved"] == 1
    assert only["dynamic_max_regions"] == 3 and only["static_max_regions"] == 1
    assert only["makespan_ratio_static_dynamic"] == pytest.approx(1.5)


def test_progress_line_without_terminal_prints_one_line_per_task() -> None:
    stream = io.StringIO()
    line = ProgressLine(stream)
    row: Row = {"regions": 2, "robots": 1, "refuelling": "static", "solved": True}
    line(SweepProgress(1, 2, 3, 1, 4.0, row))
    line(SweepProgress(2, 2, 3, 1, 8.0, {**row, "solved": False, "status": "unknown"}))
    lines = stream.getvalue().splitlines()
    assert len(lines) == 2
    assert "1/2 (3 skipped) 1 solved" in lines[0] and "~00:04 left" in lines[0]
    assert lines[1].startswith("[" + "#" * 24 + "]") and lines[1].endswith("static unknown")
