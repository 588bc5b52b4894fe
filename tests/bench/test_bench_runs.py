"""Measured runs: the two checks of a plan and the run records."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from cpfleet.bench.runs import (
    RUN_COLUMNS,
    CpfleetRun,
    RunRecord,
    Verdict,
    problem_text,
    record_of,
    verify_plan,
)
from cpfleet.bench.tables import read_csv, write_csv
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.resources import domain_path


def test_cpfleet_plan_is_accepted_by_both_checks(tiny_run: CpfleetRun) -> None:
    assert tiny_run.result.plan is not None
    assert tiny_run.verdict is not None
    assert tiny_run.verdict.checker_valid is True
    assert tiny_run.verdict.val_valid is True
    assert tiny_run.solved
    assert tiny_run.verdict.reason == ""


def _broken(plan: TimedPlan) -> TimedPlan:
    """The plan with its first action's duration halved (the duration constraint breaks)."""
    first, *rest = plan.actions
    short = TimedAction(first.start, first.name, first.args, first.duration / 2)
    return TimedPlan((short, *rest))


def test_a_broken_plan_is_rejected_by_both(
    tmp_path: Path, tiny_mission: Mission, tiny_run: CpfleetRun
) -> None:
    assert tiny_run.result.plan is not None
    problem = tmp_path / "tiny.pddl"
    problem.write_text(problem_text(tiny_mission), encoding="utf-8")
    verdict = verify_plan(domain_path(), problem, _broken(tiny_run.result.plan))
    assert verdict.checker_valid is False
    assert verdict.val_valid is False
    assert not verdict.accepted
    assert "checker: [duration]" in verdict.reason
    assert "VAL:" in verdict.reason


def test_an_unreadable_plan_is_rejected(tmp_path: Path, tiny_mission: Mission) -> None:
    problem = tmp_path / "tiny.pddl"
    problem.write_text(problem_text(tiny_mission), encoding="utf-8")
    verdict = verify_plan(domain_path(), problem, "0.0: (rexrov_navigate\n", use_val=False)
    assert verdict.checker_valid is False
    assert "cannot check" in verdict.checker_reason
    assert verdict.val_valid is None


def test_val_alone_rejecting_means_unsolved() -> None:
    verdict = Verdict(True, "", False, "Plan failed to execute")
    assert not verdict.accepted
    assert verdict.reason == "VAL: Plan failed to execute"
    assert Verdict(True, "", None, "VAL not installed").accepted


def test_record_round_trips_through_csv(tmp_path: Path, tiny_run: CpfleetRun) -> None:
    rec = record_of(tiny_run, experiment="t", problem="tiny", robots=1, time_limit=1.0, seed=0)
    assert rec.solved and rec.makespan_s is not None
    assert rec.makespan_s >= rec.lower_bound_s
    assert rec.first_makespan_s is not None and rec.first_makespan_s >= rec.makespan_s
    path = write_csv(tmp_path / "r.csv", RUN_COLUMNS, [rec.to_row()])
    (row,) = read_csv(path)
    assert RunRecord.from_row(row) == rec
    assert rec.relabel("other") == replace(rec, experiment="other")


def test_a_row_without_the_ceiling_column_had_the_ceiling(tiny_run: CpfleetRun) -> None:
    rec = record_of(tiny_run, experiment="t", problem="tiny", robots=1, time_limit=1.0, seed=0)
    assert rec.ceiling is True
    row = {k: "" if v is None else str(v).lower() for k, v in rec.to_row().items()}
    assert RunRecord.from_row({k: v for k, v in row.items() if k != "ceiling"}).ceiling is True
    assert RunRecord.from_row({**row, "ceiling": "false"}).ceiling is False
    with pytest.raises(ValueError, match="ceiling: expected true or false, got 'sometimes'"):
        RunRecord.from_row({**row, "ceiling": "sometimes"})


def test_record_of_a_rejected_plan_is_unsolved(tiny_run: CpfleetRun) -> None:
    verdict = Verdict(False, "[goal] t=1 goal: x", True, "")
    rejected = CpfleetRun(tiny_run.result, verdict, None, tiny_run.mission)
    rec = record_of(rejected, experiment="t", problem="tiny", robots=1, time_limit=1, seed=0)
    assert not rec.solved
    assert rec.checker_valid is False
    assert "checker: [goal]" in rec.reason
