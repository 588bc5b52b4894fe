"""The time budget: one clock, a ceiling that counts from ``started``, searches
capped at the search deadline.  A fake clock keeps every test independent of
the machine's speed."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from ortools.sat.python import cp_model

from cpfleet.budget import Budget
from cpfleet.solvers.ortools.cpsat import BACKSTOP_FACTOR, new_solver, run_solver
from cpfleet.stopping import StopRequest, stop_on_signals, stop_requested


class _Clock:
    def __init__(self, now: float = 100.0) -> None:
        self.now = now

    def __call__(self) -> float:
        return self.now


def test_the_ceiling_counts_from_started_and_the_reserve_sets_the_search_deadline() -> None:
    clock = _Clock()
    budget = Budget(10.0, started=97.0, clock=clock)  # 3 s already spent reading input
    assert budget.elapsed() == 3.0 and budget.left() == 7.0
    budget.keep(2.0)
    assert budget.search_left() == 5.0
    assert budget.share(0.5) == 4.0  # half of 10 - 2, within the 5 s left
    clock.now = 103.0
    assert budget.share(0.5) == 2.0  # capped at the search deadline
    clock.now = 105.0
    assert budget.search_left() == 0.0 and budget.request.due()
    assert budget.left() == 2.0


def test_without_a_ceiling_the_limit_only_sizes_the_shares() -> None:
    clock = _Clock()
    budget = Budget(10.0, started=97.0, clock=clock, ceiling=False)
    budget.keep(2.0)
    assert budget.search_left() == float("inf") and budget.left() == float("inf")
    clock.now = 1000.0  # far past where the ceiling would be
    assert budget.share(0.5) == 4.0  # half of 10 - 2, whatever the clock says
    assert not budget.request.due()
    budget.request.set()  # a stop request still stops it
    assert budget.search_left() == 0.0 and budget.share(0.5) == 0.0


def test_a_stage_clock_and_a_nested_limit_follow_the_ceiling() -> None:
    clock = _Clock()
    budget = Budget(10.0, clock=clock)
    stage = budget.until(4.0)
    clock.now += 1.5
    assert stage() == 2.5 and budget.limit_left() == 8.5
    free = Budget(10.0, clock=clock, ceiling=False)
    stage = free.until(4.0)
    clock.now += 100.0
    assert stage() == float("inf") and free.limit_left() == 10.0


def test_a_stop_request_ends_the_search_budget_at_once() -> None:
    budget = Budget(10.0, clock=_Clock())
    budget.keep(1.0)
    assert budget.search_left() == 9.0
    budget.request.set()
    assert budget.search_left() == 0.0 and budget.share(1.0) == 0.0


def test_heuristic_loops_see_the_deadline_through_stop_requested() -> None:
    clock = _Clock()
    request = StopRequest()
    with stop_on_signals(request):
        budget = Budget(5.0, request=request, clock=clock)
        budget.keep(1.0)
        assert not stop_requested()
        clock.now += 4.0
        assert stop_requested()
    assert not stop_requested()  # outside the solve nothing is stopped


def _busy_model() -> cp_model.CpModel:
    model = cp_model.CpModel()
    xs = [model.new_int_var(0, 1000, f"x{i}") for i in range(60)]
    model.add_all_different(xs)
    model.maximize(sum((i % 7) * x for i, x in enumerate(xs)))
    return model


def test_every_search_is_capped_at_the_seconds_left() -> None:
    request = StopRequest()
    request.set_deadline(time.perf_counter() + 0.3, time.perf_counter)
    solver = new_solver(100.0, seed=0, workers=1)
    with stop_on_signals(request):
        run_solver(solver, _busy_model())
    assert solver.parameters.max_time_in_seconds <= 0.3


def test_without_a_ceiling_a_deterministic_search_has_no_wall_clock_backstop() -> None:
    budget = Budget(30.0, ceiling=False)
    deterministic = new_solver(0.05, seed=0, deterministic=True)
    assert deterministic.parameters.max_time_in_seconds == BACKSTOP_FACTOR * 0.05 + 1
    timed = new_solver(0.05, seed=0, workers=1)
    with stop_on_signals(budget.request):
        run_solver(deterministic, _busy_model())
        run_solver(timed, _busy_model())
    assert math.isinf(deterministic.parameters.max_time_in_seconds)
    assert timed.parameters.max_time_in_seconds == 0.05  # a wall-clock budget stays one
    # with a ceiling the backstop stays, capped at the deadline
    capped = Budget(30.0)
    capped.keep(0.0)
    again = new_solver(0.05, seed=0, deterministic=True)
    with stop_on_signals(capped.request):
        run_solver(again, _busy_model())
    assert again.parameters.max_time_in_seconds == BACKSTOP_FACTOR * 0.05 + 1


def test_a_search_started_after_a_stop_returns_at_once() -> None:
    request = StopRequest()
    request.set()
    solver = new_solver(100.0, seed=0, workers=1)
    with stop_on_signals(request):
        status = run_solver(solver, _busy_model())
    assert status in (cp_model.UNKNOWN, cp_model.FEASIBLE)
    assert solver.parameters.max_time_in_seconds == 0.0


def test_solve_counts_its_limit_from_started(monkeypatch: pytest.MonkeyPatch) -> None:
    import cpfleet.pipeline as pipeline
    from cpfleet import solve
    from cpfleet.scenarios import load_preset

    budgets: list[float] = []
    real = pipeline.solve_cp

    def spy(*args: object, time_limit: float, **kw: object) -> object:
        budgets.append(time_limit)
        return real(*args, time_limit=time_limit, **kw)

    monkeypatch.setattr(pipeline, "solve_cp", spy)
    # 9.5 of the 10 s were spent before the call (e.g. parsing a large problem):
    # what is left does not even cover the finishing reserve, so CP-SAT gets nothing
    result = solve(
        load_preset("demo"), time_limit=10, seed=0, workers=1, started=time.perf_counter() - 9.5
    )
    assert budgets == []
    assert result.plan is not None and result.plan_valid is True
    assert result.solver == "heuristic"


def test_budget_rejects_a_bad_limit() -> None:
    with pytest.raises(ValueError, match="time_limit"):
        Budget(0.0)


def test_a_deterministic_search_ends_by_its_work_before_its_backstop() -> None:
    # the backstop is wide, so that on a slow moment the deterministic budget
    # still ends the search (and the bound or plan stays the same)
    solver = new_solver(1.5, seed=0, workers=2, deterministic=True)
    assert solver.parameters.num_workers == 1
    assert solver.parameters.max_deterministic_time == 1.5
    assert solver.parameters.max_time_in_seconds == BACKSTOP_FACTOR * 1.5 + 1


def _cuts(deadline: float, solver: cp_model.CpSolver, *, signal: bool = False) -> int:
    """The cuts a search of ``solver`` counts under a deadline ``deadline`` s away."""
    request = StopRequest()
    request.set_deadline(time.perf_counter() + deadline, time.perf_counter)
    if signal:
        request.set()
    with stop_on_signals(request):
        run_solver(solver, _busy_model())
    return request.cuts


def test_a_search_its_deadline_ends_is_counted_as_cut() -> None:
    # the deadline (0.3 s away) ends a search whose own budget is 100 s: a cut
    for deterministic in (False, True):
        assert _cuts(0.3, new_solver(100.0, seed=0, workers=1, deterministic=deterministic)) == 1
    # a search whose own (deterministic) budget ends first is not one
    assert _cuts(60.0, new_solver(0.05, seed=0, workers=1, deterministic=True)) == 0
    # nor is a search a signal stopped (the solve is then interrupted)
    assert _cuts(0.3, new_solver(100.0, seed=0, workers=1), signal=True) == 0


def test_a_solve_reports_the_stages_its_ceiling_cut(validate_binary: Path) -> None:
    from cpfleet import Result, solve
    from cpfleet.pddl.problem_writer import problem_to_pddl
    from cpfleet.resources import domain_path
    from cpfleet.scenarios import load_preset
    from cpfleet.val import val_check_plan

    # 9.5 of the 10 s went before the call: the search deadline has passed, so
    # the construction runs out at once and no later stage runs
    result = solve(
        load_preset("demo"), time_limit=10, seed=0, workers=1, started=time.perf_counter() - 9.5
    )
    assert result.plan is not None and result.plan_valid is True
    assert result.clock_cuts == ("heuristic", "bound", "improve", "cp-sat")
    assert "cut       the time limit cut heuristic, bound, improve, cp-sat short" in (
        result.summary()
    )
    again = Result.from_dict(result.to_dict())
    assert again.clock_cuts == result.clock_cuts
    # the plan file says so in its header, and VAL reads past it
    assert result.header()[-1].startswith("the time limit cut heuristic, bound, improve")
    assert f"; {result.header()[-1]}" in result.plan_text()
    verdict = val_check_plan(
        domain_path().read_text(encoding="utf-8"),
        problem_to_pddl(load_preset("demo")),
        result.plan_text(),
    )
    assert verdict.valid, verdict.reason
    # without a ceiling the clock cuts nothing
    free = solve(load_preset("demo"), time_limit=2, seed=0, workers=1, ceiling=False)
    assert free.clock_cuts == ()
    assert "cut " not in free.summary()
    assert Result.from_dict({**free.to_dict(), "clock_cuts": None}).clock_cuts == ()


def test_an_interrupted_solve_reports_no_clock_cut() -> None:
    from cpfleet import Status, solve
    from cpfleet.scenarios import load_preset
    from cpfleet.stopping import active_request

    def stop_at_first_plan(event: object) -> None:
        request = active_request()
        assert request is not None
        request.set()  # what Ctrl-C does: the later stages do not run

    result = solve(
        load_preset("demo"), time_limit=30, seed=0, workers=1, progress=stop_at_first_plan
    )
    assert result.status is Status.INTERRUPTED and result.plan is not None
    assert result.clock_cuts == ()
