"""The solve pipeline's stages: the improvement stage shortens the heuristic's
plan, and the default solve is reproducible.

The budget's clock is frozen in the reproducibility test, so that only the
work counts (the improvement stage's iterations, CP-SAT's deterministic time)
bound the stages, as on an idle machine; no test asserts a wall-clock time.
"""

from __future__ import annotations

import importlib
from fractions import Fraction
from typing import Any

import pytest
from missions import line_mission

from cpfleet import solve
from cpfleet.planning.allocation import allocate
from cpfleet.planning.diagnosis import fill_gain, navigation_gain
from cpfleet.planning.export import export_schedule
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.instance import compile_instance
from cpfleet.result import Status
from cpfleet.scenarios import generate, load_preset


class _FrozenTime:
    """The ``time`` module as :mod:`cpfleet.budget` sees it, with a clock that stands still."""

    def perf_counter(self) -> float:
        return 0.0


def test_the_improvement_stage_shortens_the_heuristic_plan() -> None:
    mission = load_preset("problem_1", 1)
    instance = compile_instance(mission)
    start = construct_schedule(instance, allocate(instance, seed=0).groups).schedule
    heuristic = export_schedule(instance, start).makespan
    result = solve(mission, time_limit=4, seed=0, workers=1)
    assert result.plan_valid is True
    assert result.makespan_exact is not None and result.makespan_exact < heuristic * 0.95
    assert result.solver in ("alns", "cp-sat")
    assert result.lower_bound <= result.makespan_exact


def test_the_default_solve_is_reproducible(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", _FrozenTime())
    mission = load_preset("problem_3", 2)
    first = solve(mission, time_limit=10, seed=0)
    second = solve(mission, time_limit=10, seed=0)
    assert first.plan is not None and second.plan is not None
    assert first.plan.to_text(3) == second.plan.to_text(3)
    assert first.plan_valid is True


class _SlowTime:
    """The ``time`` module as :mod:`cpfleet.budget` sees it, on a machine where
    every reading of the clock takes ``step`` seconds."""

    def __init__(self, step: float) -> None:
        self.now = 0.0
        self.step = step

    def perf_counter(self) -> float:
        self.now += self.step
        return self.now


def test_without_a_ceiling_the_plan_does_not_depend_on_the_clock(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    budget = importlib.import_module("cpfleet.budget")
    mission = load_preset("problem_3", 2)
    options: dict[str, Any] = {"time_limit": 6, "seed": 0, "workers": 1, "energy_model": "domain"}
    monkeypatch.setattr(budget, "time", _FrozenTime())
    idle = solve(mission, **options)
    monkeypatch.setattr(budget, "time", _SlowTime(60.0))  # a minute per reading
    slow = solve(mission, ceiling=False, **options)
    assert idle.plan is not None and slow.plan is not None
    assert slow.plan.to_text(3) == idle.plan.to_text(3)
    assert slow.plan_valid is True and slow.parameters["ceiling"] is False
    assert slow.solver != "heuristic"  # the search ran, although the clock is long past
    # with the ceiling, the same clock stops every search at once
    cut = solve(mission, **options)
    assert cut.solver == "heuristic"
    assert idle.makespan_exact is not None and cut.makespan_exact is not None
    assert idle.makespan_exact < cut.makespan_exact


def test_no_ceiling_needs_deterministic_budgets() -> None:
    from cpfleet.exceptions import CpfleetInputError

    with pytest.raises(CpfleetInputError, match="ceiling=False needs deterministic=True"):
        solve(load_preset("problem_1", 1), time_limit=1, deterministic=False, ceiling=False)


def test_improvement_work_follows_the_limit_only() -> None:
    from cpfleet.pipeline import improve_work

    assert improve_work(10.0) == improve_work(10.0) > 0
    assert improve_work(20.0) >= 2 * improve_work(10.0) - 1
    assert improve_work(0.0) == 0


def test_the_relaxation_bound_is_known_before_the_improvement_stage() -> None:
    from cpfleet.result import ProgressEvent
    from cpfleet.solvers.ortools.relaxation import relaxation_bound

    mission = load_preset("problem_1", 1)
    instance = compile_instance(mission)
    events: list[ProgressEvent] = []
    result = solve(mission, time_limit=4, seed=0, workers=1, progress=events.append)
    phases = [e.phase for e in events]
    assert "bound" in phases
    first_bound = phases.index("bound")
    assert all(p in ("heuristic", "bound") for p in phases[:first_bound])
    relax = relaxation_bound(
        instance,
        {a.name: [g.index for g in instance.groups] for a in instance.auvs},
        time_limit=0.1,
    )
    # the stage's bound is the relaxation's (at least what a smaller budget proves)
    assert events[first_bound].bound >= float(relax.makespan) - 1e-6
    assert result.lower_bound >= events[first_bound].bound - 1e-6


def test_stages_choose_the_search_stages() -> None:
    from cpfleet.exceptions import CpfleetInputError
    from cpfleet.result import ProgressEvent

    mission = load_preset("problem_1", 1)
    events: list[ProgressEvent] = []
    alone = solve(mission, time_limit=4, seed=0, workers=1, stages=(), progress=events.append)
    assert alone.plan_valid is True and alone.solver == "heuristic"
    assert {e.phase for e in events} <= {"heuristic", "export"}
    events.clear()
    improved = solve(
        mission, time_limit=4, seed=0, workers=1, stages=("improve",), progress=events.append
    )
    assert improved.solver == "alns" and "cp-sat" not in {e.phase for e in events}
    assert improved.makespan_exact is not None and alone.makespan_exact is not None
    assert improved.makespan_exact < alone.makespan_exact
    with pytest.raises(CpfleetInputError, match="stages: unknown stage 'lns'"):
        solve(mission, time_limit=1, stages=("lns",))
    with pytest.raises(CpfleetInputError, match="stages: a collection"):
        solve(mission, time_limit=1, stages="bound")


_FURTHER = {
    "k-means": {},
    "runs": {"transmissions": True},
    "regions": {"by_regions": True},
    "regions and runs": {"by_regions": True, "transmissions": True},
}


def _constructed(
    mission: Any, energy_model: str
) -> dict[str, tuple[Fraction, dict[str, set[int]]]]:
    """The constructed plan's makespan and assignment from each allocation."""
    inst = compile_instance(mission, energy_model=energy_model)
    made = {}
    for name, options in _FURTHER.items():
        groups = allocate(inst, seed=0, **options).groups
        plan = construct_schedule(inst, groups, time_limit=5).schedule
        made[name] = (export_schedule(inst, plan).makespan, {a: set(g) for a, g in groups.items()})
    return made


@pytest.mark.parametrize(
    ("mission", "energy_model", "taken"),
    [
        (load_preset("problem_6", 2), "domain", "runs"),
        (load_preset("problem_2", 2), "domain", "k-means"),
        (generate(regions=6, robots=4, seed=4), "safe", "regions"),
        (generate(regions=6, robots=3, seed=6), "safe", "regions"),
    ],
    ids=["problem_6 2 AUVs", "problem_2 2 AUVs", "4 AUVs in 6 regions", "3 AUVs in 6 regions"],
)
def test_a_further_allocation_is_taken_when_better_at_both_ends(
    mission: Any, energy_model: str, taken: str
) -> None:
    # problem_6's allocation with the runs constructs a shorter plan and has
    # the lower bound within it: taken; problem_2's constructs a shorter plan
    # (with the runs) but has a higher bound (ga mode ended 1.6 % longer from
    # it): not taken; the generated missions' allocations by regions are
    # shorter at both ends
    made = _constructed(mission, energy_model)
    assert min(made[name][0] for name in made) < made["k-means"][0]  # the case it is about
    result = solve(
        mission, time_limit=10, seed=0, workers=1, stages=("bound",), energy_model=energy_model
    )
    assert result.solver == "heuristic" and result.plan_valid is True
    assert result.makespan_exact == made[taken][0]
    assert result.allocation is not None
    assert {a: set(g) for a, g in result.allocation.groups.items()} == made[taken][1]


def test_joint_mode_is_never_worse_than_ga_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    # joint mode's improvement stage first searches within the goal allocation
    # from ga mode's start (in a smaller share than ga mode's), then across the
    # AUVs, so this holds by measurement, not by construction; before joint
    # mode searched within the allocation, problem_6 with 3 AUVs at 8 s gave
    # 17 259 s in joint and 16 633 s in ga
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", _FrozenTime())
    mission = load_preset("problem_6", 3)
    ga = solve(mission, mode="ga", time_limit=8, seed=0, workers=1, energy_model="domain")
    joint = solve(mission, mode="joint", time_limit=8, seed=0, workers=1, energy_model="domain")
    assert ga.makespan_exact is not None and joint.makespan_exact is not None
    assert joint.makespan_exact <= ga.makespan_exact
    assert joint.plan_valid is True and joint.mode == "joint"
    assert joint.lower_bound <= joint.makespan_exact


def test_joint_mode_with_one_auv_is_ga_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    # no group can move: joint mode runs ga mode's search only, so CP-SAT keeps
    # ga mode's share and the plan is ga mode's (before, the repeated search
    # took CP-SAT's seconds: problem_2 with 1 AUV, 30 s, 30 513 s in ga and
    # 30 551 s in joint)
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", _FrozenTime())
    pipeline = importlib.import_module("cpfleet.pipeline")
    searches: list[str] = []
    real = pipeline.improve_schedule

    def counted(*args: Any, **kwargs: Any) -> Any:
        searches.append("polish" if kwargs["params"].descent_share == 1.0 else "search")
        return real(*args, **kwargs)

    monkeypatch.setattr(pipeline, "improve_schedule", counted)
    mission = load_preset("problem_1", 1)
    ga = solve(mission, mode="ga", time_limit=6, seed=0, workers=1, energy_model="domain")
    assert searches == ["search", "polish"]
    joint = solve(mission, mode="joint", time_limit=6, seed=0, workers=1, energy_model="domain")
    assert searches == ["search", "polish"] * 2  # one search and one polish each
    assert joint.makespan_exact == ga.makespan_exact
    assert joint.plan == ga.plan
    assert joint.plan_valid is True and joint.mode == "joint"


def test_under_the_ceiling_a_slow_search_leaves_the_later_one_its_share(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    pipeline = importlib.import_module("cpfleet.pipeline")
    real = pipeline.improve_schedule
    searches: list[Any] = []

    def spy(*args: Any, **kwargs: Any) -> Any:
        outcome = real(*args, **kwargs)
        searches.append(outcome)
        return outcome

    monkeypatch.setattr(pipeline, "improve_schedule", spy)
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", _SlowTime(0.002))
    mission = load_preset("problem_1", 3)
    result = solve(mission, "joint", time_limit=6, seed=0, workers=1, energy_model="domain")
    # the search within the allocation outlasts the clock and is stopped at
    # its share's end; the one across the AUVs then still runs, and the
    # polish (a descent: no destroy-repair iterations) after it
    assert len(searches) == 3
    within, across, polish = searches
    assert within.stopped and within.iterations > 0
    assert across.iterations > 0
    assert polish.iterations == 0
    assert result.plan_valid is True


class _ManualTime:
    """The ``time`` module as :mod:`cpfleet.budget` sees it, with a clock the test sets."""

    def __init__(self) -> None:
        self.now = 0.0

    def perf_counter(self) -> float:
        return self.now


def test_under_the_ceiling_a_search_leaves_the_later_ones_their_expected_seconds(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # ga mode with one dock and no data goal: the search (0.6 of the planned
    # seconds), then the polish (0.2); the search stops where the polish's work
    # is expected to need the rest, 2/3 of its nominal seconds, not all of them
    pipeline = importlib.import_module("cpfleet.pipeline")
    stopping = importlib.import_module("cpfleet.stopping")
    clock = _ManualTime()
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", clock)
    real = pipeline.improve_schedule
    points: list[tuple[bool, bool, bool]] = []

    def spy(*args: Any, **kwargs: Any) -> Any:
        if not points:
            stop = kwargs["should_stop"]
            planned = (
                kwargs["params"].max_work
                * pipeline._IMPROVE_SECONDS_PER_WORK
                / pipeline._IMPROVE_SHARE
            )
            request = stopping.active_request()
            assert request is not None
            left = request.seconds_left()
            nominal = left - 0.2 * planned
            expected = left - 0.2 * planned * pipeline._IMPROVE_EXPECTED_RATE
            assert expected - nominal > 0.1
            clock.now = nominal + 0.05
            at_nominal = stop()
            clock.now = expected - 0.05
            before = stop()
            clock.now = expected + 0.05
            after = stop()
            points.append((at_nominal, before, after))
            clock.now = 0.0
        return real(*args, **kwargs)

    monkeypatch.setattr(pipeline, "improve_schedule", spy)
    mission = line_mission(image_capacity=6, data_goal=False)
    result = solve(mission, mode="ga", time_limit=6, seed=0, workers=1, energy_model="domain")
    assert result.plan_valid is True
    assert points == [(False, False, True)]


@pytest.mark.parametrize(
    ("data_goal", "polish_share"),
    [(False, 0.20), (True, 0.35)],
    ids=["cp-sat-proves", "fills-may-help"],
)
def test_the_polish_has_cp_sat_share_where_cp_sat_cannot_prove(
    monkeypatch: pytest.MonkeyPatch, data_goal: bool, polish_share: float
) -> None:
    # one dock, distances their own closure: pure navigations cannot help; with
    # a data goal a take may top the store up before the send, which CP-SAT's
    # model has not, so CP-SAT can only add plans and keeps 0.05 of the seconds
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", _FrozenTime())
    pipeline = importlib.import_module("cpfleet.pipeline")
    works: list[int] = []
    real = pipeline.improve_schedule

    def spy(*args: Any, **kwargs: Any) -> Any:
        works.append(kwargs["params"].max_work)
        return real(*args, **kwargs)

    monkeypatch.setattr(pipeline, "improve_schedule", spy)
    mission = line_mission(image_capacity=6, data_goal=data_goal)
    instance = compile_instance(mission, "domain")
    assert navigation_gain(instance) is None
    assert (fill_gain(instance) is not None) is data_goal
    result = solve(mission, time_limit=6, seed=0, workers=1, energy_model="domain")
    assert result.plan_valid is True
    search, polish = works
    assert polish / search == pytest.approx(polish_share / pipeline._IMPROVE_SHARE, rel=1e-4)


def test_each_search_starts_where_it_should() -> None:
    import copy

    from cpfleet.pipeline import _search_start

    inst = compile_instance(line_mission(auvs=2))
    plan = construct_schedule(inst, allocate(inst).groups, time_limit=5).schedule
    best, start, first = plan, copy.copy(plan), copy.copy(plan)
    # the polish from the best plan so far, the search across the AUVs from
    # the first allocation's constructed plan, the search within from the start
    assert _search_start(True, 1, best, start, first) is best
    assert _search_start(False, 1, best, start, first) is first
    assert _search_start(False, 0, best, start, first) is start
    assert _search_start(False, 1, best, start, None) is start


def test_a_plan_shorter_than_cp_sats_optimum_is_not_called_its_optimum(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the demo in ga mode: CP-SAT's model (no fills) proves rexrov2's send
    # optimal, the search hands the send to rexrov1 after a fill, shorter
    monkeypatch.setattr(importlib.import_module("cpfleet.budget"), "time", _FrozenTime())
    result = solve(load_preset("demo"), mode="ga", time_limit=8, seed=0, workers=1)
    assert result.makespan_exact is not None and result.makespan_exact < Fraction("7111.4")
    assert result.status is Status.FEASIBLE and result.plan_valid is True
    assert result.reason is not None
    assert "CP-SAT proved 7111.400 s optimal among plans without" in result.reason
    assert "the plan is shorter" in result.reason
    assert result.lower_bound <= result.makespan_exact
