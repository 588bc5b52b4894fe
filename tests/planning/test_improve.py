"""The ALNS improvement stage: reproducible, never worse, always valid, within ``allowed``."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from missions import spy_chain_processes

from cpfleet.checker import check_plan
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.planning import improve as improve_module
from cpfleet.planning.allocation import Allocation, allocate
from cpfleet.planning.export import export_schedule
from cpfleet.planning.heuristic import RoutePlanner, construct_schedule
from cpfleet.planning.improve import (
    DESTROY_OPERATORS,
    REPAIR_OPERATORS,
    ImproveParameters,
    ImproveResult,
    improve_schedule,
    schedule_makespan_ms,
)
from cpfleet.planning.instance import PlanningInstance, StepKind, compile_instance
from cpfleet.planning.routes import coverage_problems
from cpfleet.planning.schedule import Schedule
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset
from cpfleet.val import val_check_plan


@dataclass(frozen=True)
class Case:
    instance: PlanningInstance
    allocation: Allocation
    start: Schedule

    @property
    def joint(self) -> dict[str, list[int]]:
        inst = self.instance
        return {
            a.name: [g.index for g in inst.groups if inst.option(a.name, g.index) is not None]
            for a in inst.auvs
        }


def _case(name: str, robots: int | None = None) -> Case:
    mission = load_preset(name) if robots is None else load_preset(name, robots=robots)
    instance = compile_instance(mission)
    allocation = allocate(instance, seed=0)
    start = construct_schedule(instance, allocation.groups).schedule
    return Case(instance, allocation, start)


@pytest.fixture(scope="module")
def demo() -> Case:
    return _case("demo")


@pytest.fixture(scope="module")
def single() -> Case:
    return _case("problem_1", robots=1)


def _routes(schedule: Schedule) -> dict[str, tuple[object, ...]]:
    return {a: tuple((s, s.start) for s in r) for a, r in schedule.routes.items()}


def _assert_valid(case: Case, result: ImproveResult) -> None:
    """The result exports, passes the checker, covers the goals and reports its makespan."""
    assert coverage_problems(case.instance, result.schedule) == []
    exported = export_schedule(case.instance, result.schedule)
    assert exported.makespan == result.makespan
    assert result.makespan <= result.start_makespan
    assert result.trace[0] == (0, result.start_makespan)
    assert result.trace[-1][1] == result.makespan
    made = [m for _, m in result.trace]
    assert made == sorted(made, reverse=True)
    report = check_plan(domain_path(), problem_to_pddl(case.instance.mission), exported.plan)
    assert report.valid, report.report(5)


def test_same_seed_and_budget_give_the_same_schedule(single: Case) -> None:
    runs = [
        improve_schedule(
            single.instance,
            single.start,
            allowed=single.allocation.allowed(),
            seed=7,
            iterations=150,
        )
        for _ in range(2)
    ]
    assert runs[0].makespan == runs[1].makespan
    assert _routes(runs[0].schedule) == _routes(runs[1].schedule)
    assert runs[0].trace == runs[1].trace
    assert runs[0].evaluations == runs[1].evaluations
    assert runs[0].operators == runs[1].operators


def _search(single: Case, seed: int, iterations: int, max_work: int | None = None) -> ImproveResult:
    """A search within the allocation with a few cooling cycles (``cycle=60``)."""
    return improve_schedule(
        single.instance,
        single.start,
        allowed=single.allocation.allowed(),
        seed=seed,
        iterations=iterations,
        params=ImproveParameters(cycle=60, max_work=max_work, descent_share=0.0),
    )


def test_a_larger_budget_continues_the_same_search(single: Case) -> None:
    """Nothing depends on the budget: a short run is the start of a longer one."""

    def run(iterations: int) -> ImproveResult:
        return _search(single, 11, iterations)

    short, long = run(100), run(250)
    assert long.makespan <= short.makespan
    assert short.trace == tuple(p for p in long.trace if p[0] <= 100)
    _assert_valid(single, long)


def test_a_work_budget_ends_the_search_where_it_is_spent(single: Case) -> None:
    """The work is machine-free: the same budget stops the same search at the same iteration."""

    def run(work: int | None, iterations: int = 10**6) -> ImproveResult:
        return _search(single, 3, iterations, work)

    free = run(None, iterations=120)
    assert free.work > 0
    budget = free.work // 2
    first, second = run(budget), run(budget)
    assert first.iterations == second.iterations < 120
    assert first.trace == second.trace and first.work == second.work
    assert first.work >= budget
    # a chain spends at least its per-iteration work every iteration
    assert first.work < run(None, iterations=first.iterations + 1).work
    # and the stop is where the longer run was at that work
    assert first.trace == tuple(p for p in free.trace if p[0] <= first.iterations)
    _assert_valid(single, first)


def test_improves_a_single_auv_route_and_stays_valid(single: Case) -> None:
    result = improve_schedule(
        single.instance,
        single.start,
        allowed=single.allocation.allowed(),
        seed=0,
        iterations=300,
    )
    assert result.iterations == 300
    assert result.evaluations > 0
    assert result.makespan < result.start_makespan  # the heuristic's route has slack
    assert result.improved
    _assert_valid(single, result)
    names = {f"destroy:{d}" for d in DESTROY_OPERATORS} | {f"repair:{r}" for r in REPAIR_OPERATORS}
    assert names <= set(result.operators)
    assert sum(result.operators[f"destroy:{d}"].used for d in DESTROY_OPERATORS) == 300
    assert sum(result.operators[f"repair:{r}"].used for r in REPAIR_OPERATORS) == 300


def _senders(schedule: Schedule) -> list[str]:
    return [a for a, r in schedule.routes.items() if any(s.kind is StepKind.TRANSMIT for s in r)]


def test_the_send_is_handed_to_the_auv_whose_route_it_lengthens_least(demo: Case) -> None:
    # in the demo no store forces a send; the constructive plan has rexrov2 make
    # the data goal's, rexrov1 can after a fill (extra takes) and ends sooner
    assert _senders(demo.start) == ["rexrov2"]
    allowed = demo.allocation.allowed()

    def search(**params: Any) -> ImproveResult:
        return improve_schedule(
            demo.instance, demo.start, allowed=allowed, seed=0, iterations=0,
            params=ImproveParameters(fills=True, **params),
        )  # fmt: skip

    handed = search()
    assert _senders(handed.schedule) == ["rexrov1"]
    assert any(s.kind is StepKind.FILL for s in handed.schedule.routes["rexrov1"])
    assert handed.makespan < handed.start_makespan * 0.9
    _assert_valid(demo, handed)
    assert _routes(search().schedule) == _routes(handed.schedule)  # reproducible
    kept = search(hand_send=False)
    assert _senders(kept.schedule) == ["rexrov2"] and kept.makespan == kept.start_makespan
    # a chain without fills plans rexrov1's route with them once the send needs one
    plain = improve_schedule(demo.instance, demo.start, allowed=allowed, seed=0, iterations=0)
    assert _senders(plain.schedule) == ["rexrov1"]
    assert plain.makespan < plain.start_makespan * 0.9
    _assert_valid(demo, plain)
    # and searches on with them
    searched = improve_schedule(demo.instance, demo.start, allowed=allowed, seed=0, iterations=200)
    assert searched.makespan <= plain.makespan
    assert _senders(searched.schedule) == ["rexrov1"]
    _assert_valid(demo, searched)


def test_local_search_option_keeps_the_result_valid(single: Case) -> None:
    result = improve_schedule(
        single.instance,
        single.start,
        allowed=single.allocation.allowed(),
        seed=2,
        iterations=150,
        params=ImproveParameters(local_search=True),
    )
    assert result.operators["local-search"].used > 0
    _assert_valid(single, result)


@pytest.mark.parametrize("mode", ["ga", "joint"])
def test_never_worse_and_valid_with_several_auvs(demo: Case, mode: str) -> None:
    allowed = demo.allocation.allowed() if mode == "ga" else demo.joint
    result = improve_schedule(demo.instance, demo.start, allowed=allowed, seed=1, iterations=200)
    _assert_valid(demo, result)


def test_the_makespan_is_the_exporters(demo: Case, single: Case) -> None:
    """The search's own timing is the exporter's dispatch, to the millisecond."""
    for case in (demo, single):
        dispatch = export_schedule(case.instance, case.start, order="dispatch")
        assert schedule_makespan_ms(case.instance, case.start) == dispatch.makespan * 1000
    three = _case("problem_3", robots=3)
    result = improve_schedule(
        three.instance, three.start, allowed=three.joint, seed=2, iterations=40
    )
    _assert_valid(three, result)
    for schedule in (three.start, result.schedule):
        dispatch = export_schedule(three.instance, schedule, order="dispatch")
        assert schedule_makespan_ms(three.instance, schedule) == dispatch.makespan * 1000


def test_moves_stay_within_allowed(demo: Case) -> None:
    inst = demo.instance
    a, b = (x.name for x in inst.auvs)
    # every visit on the first AUV: moving some to the idle second one pays
    skewed = construct_schedule(inst, {a: demo.joint[a], b: []}).schedule
    start = skewed.allocation()
    kept = improve_schedule(inst, skewed, allowed=None, seed=3, iterations=100)
    assert {x: set(g) for x, g in kept.schedule.allocation().items()} == {
        x: set(g) for x, g in start.items()
    }
    allowed = {a: demo.joint[a], b: demo.joint[b][::2]}
    moved = improve_schedule(inst, skewed, allowed=allowed, seed=3, iterations=200)
    _assert_valid(demo, moved)
    final = moved.schedule.allocation()
    assert final[b], "some visits should move to the idle AUV"
    assert moved.makespan < kept.makespan
    for auv, groups in final.items():
        for g in groups:
            assert g in start[auv] or g in allowed[auv], (auv, g)


def test_should_stop_at_once_returns_the_start(single: Case) -> None:
    result = improve_schedule(
        single.instance,
        single.start,
        allowed=single.allocation.allowed(),
        seed=0,
        iterations=1000,
        should_stop=lambda: True,
    )
    assert result.stopped
    assert result.iterations == 0
    assert result.schedule is single.start
    assert result.makespan == result.start_makespan
    assert result.makespan == export_schedule(single.instance, single.start).makespan


def test_should_stop_is_polled_every_iteration(single: Case) -> None:
    polls = 0

    def stop() -> bool:
        nonlocal polls
        polls += 1
        return polls > 25

    result = improve_schedule(
        single.instance,
        single.start,
        allowed=single.allocation.allowed(),
        seed=0,
        iterations=1000,
        should_stop=stop,
    )
    assert result.stopped
    assert result.iterations == 25
    _assert_valid(single, result)


def test_zero_budget_and_bad_arguments(single: Case) -> None:
    result = improve_schedule(single.instance, single.start, iterations=0)
    assert result.schedule is single.start and not result.stopped
    with pytest.raises(ValueError, match="iterations"):
        improve_schedule(single.instance, single.start, iterations=-1)
    with pytest.raises(ValueError, match="workers"):
        improve_schedule(single.instance, single.start, workers=0)


def test_two_workers_are_reproducible_and_no_worse_than_one(single: Case) -> None:
    def run(workers: int) -> ImproveResult:
        return improve_schedule(
            single.instance,
            single.start,
            allowed=single.allocation.allowed(),
            seed=4,
            iterations=120,
            workers=workers,
        )

    one = run(1)
    two = [run(2), run(2)]
    assert two[0].chains == 2
    assert two[0].makespan == two[1].makespan
    assert _routes(two[0].schedule) == _routes(two[1].schedule)
    assert two[0].makespan <= one.makespan  # chain 0 is the one-worker run
    if two[0].chain == 0:
        assert _routes(two[0].schedule) == _routes(one.schedule)
    _assert_valid(single, two[0])


def test_a_round_ended_by_patience_restarts_while_work_is_left(single: Case) -> None:
    def run(max_work: int | None) -> ImproveResult:
        return improve_schedule(
            single.instance, single.start, allowed=single.allocation.allowed(), seed=2,
            iterations=10**6,
            params=ImproveParameters(patience=40, max_work=max_work, descent_share=0.0),
        )  # fmt: skip

    alone = run(None)  # round 0 only: patience ends the search
    assert alone.rounds == 1
    budget = 20 * alone.work
    first, again = run(budget), run(budget)
    assert first.rounds > 1
    assert first.work >= 0.9 * budget  # restarts until a tenth is left
    assert (first.makespan, first.rounds, first.trace) == (
        again.makespan,
        again.rounds,
        again.trace,
    )
    assert _routes(first.schedule) == _routes(again.schedule)
    assert first.makespan <= alone.makespan  # round 0 is the run without restarts
    assert first.iterations > alone.iterations
    assert all(
        b[1] < a[1] and b[0] > a[0] for a, b in zip(first.trace, first.trace[1:], strict=False)
    )
    # the operators' counts are over every round: one destroy and one repair an iteration
    destroys = sum(v.used for k, v in first.operators.items() if k.startswith("destroy:"))
    repairs = sum(v.used for k, v in first.operators.items() if k.startswith("repair:"))
    assert destroys == repairs == first.iterations
    _assert_valid(single, first)


def test_a_script_without_a_main_guard_runs_several_chains(tmp_path: Path) -> None:
    # the other chains run in fresh interpreters, not multiprocessing children
    # that import the caller's main module again
    script = tmp_path / "unguarded.py"
    script.write_text(
        "from cpfleet.planning.allocation import allocate\n"
        "from cpfleet.planning.heuristic import construct_schedule\n"
        "from cpfleet.planning.improve import improve_schedule\n"
        "from cpfleet.planning.instance import compile_instance\n"
        "from cpfleet.scenarios import load_preset\n"
        "instance = compile_instance(load_preset('problem_1', robots=1))\n"
        "allocation = allocate(instance, seed=0)\n"
        "start = construct_schedule(instance, allocation.groups).schedule\n"
        "r = improve_schedule(instance, start, allowed=allocation.allowed(),"
        " iterations=40, workers=2)\n"
        "print('chains', r.chains, 'failures', len(r.failures))\n"
    )
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["chains", "2", "failures", "0"]


def test_a_failed_chain_process_is_reported_and_chain_0_kept(
    single: Case, monkeypatch: pytest.MonkeyPatch
) -> None:
    def run() -> ImproveResult:
        return improve_schedule(
            single.instance, single.start, allowed=single.allocation.allowed(),
            seed=4, iterations=60, workers=2,
        )  # fmt: skip

    alone = improve_schedule(
        single.instance, single.start, allowed=single.allocation.allowed(), seed=4, iterations=60
    )
    monkeypatch.setattr(improve_module.sys, "executable", "/bin/false")
    result = run()
    assert result.chains == 1
    assert len(result.failures) == 1
    assert "improvement chain 1 failed (exit status 1)" in result.failures[0]
    assert result.makespan == alone.makespan
    assert _routes(result.schedule) == _routes(alone.schedule)
    _assert_valid(single, result)


def test_should_stop_ends_the_other_chains_too(single: Case) -> None:
    polls = [0]

    def should_stop() -> bool:
        polls[0] += 1
        return polls[0] > 30

    result = improve_schedule(
        single.instance, single.start, allowed=single.allocation.allowed(),
        seed=4, iterations=10**7, workers=2, should_stop=should_stop,
    )  # fmt: skip
    # ten million iterations would take hours: every chain was told to stop
    assert result.stopped
    assert result.chains == 2
    assert result.failures == ()
    assert result.iterations < 10**7
    _assert_valid(single, result)


def test_val_accepts_an_improved_plan(single: Case, validate_binary: Path) -> None:
    del validate_binary  # VAL must be installed
    result = improve_schedule(
        single.instance,
        single.start,
        allowed=single.allocation.allowed(),
        seed=5,
        iterations=100,
    )
    assert result.improved
    plan = export_schedule(single.instance, result.schedule).plan
    verdict = val_check_plan(
        domain_path().read_text(), problem_to_pddl(single.instance.mission), plan.to_text(3)
    )
    assert verdict.valid, verdict.reason


def test_route_planner_resumes_to_the_same_route(single: Case) -> None:
    inst = single.instance
    auv = inst.auvs[0].name
    planner = RoutePlanner(inst, auv)
    route = single.start.routes[auv]
    order = [s.group for s in route if s.group is not None]
    must = any(s.kind is StepKind.TRANSMIT for s in route)
    first = planner.stations(order, must)
    assert first.steps is not None and first.failed == -1
    changed = order[:10] + list(reversed(order[10:]))
    fresh = planner.stations(changed, must)
    resumed = planner.stations(changed, must, resume=first, shared=10)
    assert fresh.steps == resumed.steps
    assert fresh.estimate == resumed.estimate
    assert planner.improve_order(order) != [] and sorted(planner.improve_order(order)) == sorted(
        order
    )


def test_route_planner_resumes_the_tries_with_pure_navigations() -> None:
    """problem_6 with 2 AUVs: rexrov1's start route needs pure navigations; an
    order sharing its first 20 visits resumes the wider tries from their states,
    to the fresh route, with less work."""
    case = _case("problem_6", robots=2)
    inst = case.instance
    route = case.start.routes["rexrov1"]
    order = [s.group for s in route if s.group is not None]
    must = any(s.kind is StepKind.TRANSMIT for s in route)
    planner = RoutePlanner(inst, "rexrov1")
    first = planner.stations(order, must)
    assert first.steps is not None and any(s.kind is StepKind.NAVIGATE for s in first.steps)
    assert sorted(first._wide) == [1, 2]
    for shared in (5, 10, 20):
        changed = order[:shared] + list(reversed(order[shared:]))
        fresh = RoutePlanner(inst, "rexrov1").stations(changed, must)
        resumed = planner.stations(changed, must, resume=first, shared=shared)
        assert (resumed.steps, resumed.estimate) == (fresh.steps, fresh.estimate)
        assert resumed.work <= fresh.work
        if fresh._wide:
            assert resumed.work < fresh.work


def test_the_exact_repair_runs_where_its_programmes_are_cheap(demo: Case, single: Case) -> None:
    """Drawn within an allocation without pure navigations; not across AUVs, not
    for routes longer than ``exact_max_visits``."""
    params = ImproveParameters(max_work=40_000)
    within = improve_schedule(
        single.instance, single.start, allowed=single.allocation.allowed(), params=params,
        iterations=10**6,
    )  # fmt: skip
    assert within.operators["repair:exact"].used > 0
    _assert_valid(single, within)
    longest = max(sum(1 for s in r if s.group is not None) for r in single.start.routes.values())
    short = improve_schedule(
        single.instance, single.start, allowed=single.allocation.allowed(), iterations=200,
        params=ImproveParameters(exact_max_visits=longest - 1),
    )  # fmt: skip
    assert "repair:exact" not in short.operators
    across = improve_schedule(
        demo.instance, demo.start, allowed=demo.joint, iterations=200, params=params
    )
    assert "repair:exact" not in across.operators
    assert set(across.operators) == {f"repair:{r}" for r in REPAIR_OPERATORS if r != "exact"} | {
        f"destroy:{d}" for d in DESTROY_OPERATORS
    } | {"local-search", "descent"}


def test_the_descent_ends_the_search_in_the_work_the_rounds_leave(single: Case) -> None:
    """With a work budget, a quarter of it is the relocation descent's, from the best round."""
    budget = 60_000

    def run(share: float, workers: int = 1) -> ImproveResult:
        return improve_schedule(
            single.instance, single.start, allowed=single.allocation.allowed(), seed=4,
            iterations=10**6, workers=workers,
            params=ImproveParameters(max_work=budget, descent_share=share),
        )  # fmt: skip

    rounds_only, with_descent, again = run(0.0), run(0.25), run(0.25)
    assert rounds_only.operators["descent"].used == 0
    descent = with_descent.operators["descent"]
    assert descent.used > 0
    assert descent.accepted == descent.improved >= descent.best
    # the rounds stop at three quarters of the work; the descent at the budget
    assert with_descent.iterations < rounds_only.iterations
    assert budget <= with_descent.work < 1.01 * budget  # one programme is < 1 % of it
    # here the descent finds a move the rounds did not (24 153.6 -> 24 122.6 s)
    assert with_descent.makespan < rounds_only.makespan
    assert (with_descent.makespan, with_descent.trace, with_descent.work) == (
        again.makespan,
        again.trace,
        again.work,
    )
    assert _routes(with_descent.schedule) == _routes(again.schedule)
    _assert_valid(single, with_descent)
    two = [run(0.25, workers=2), run(0.25, workers=2)]
    assert two[0].makespan == two[1].makespan <= with_descent.makespan
    assert _routes(two[0].schedule) == _routes(two[1].schedule)


def test_a_pure_descent_reaches_a_local_optimum_of_single_relocations(single: Case) -> None:
    """``descent_share=1``: no destroy-repair iteration, only the descent; what it
    returns no relocation within the window shortens."""
    params = ImproveParameters(max_work=10**9, descent_share=1.0, descent_window=3)
    result = improve_schedule(
        single.instance, single.start, allowed=single.allocation.allowed(), seed=0,
        iterations=10**6, params=params,
    )  # fmt: skip
    assert result.iterations == 0
    assert result.makespan < result.start_makespan
    assert result.operators["descent"].best > 0
    _assert_valid(single, result)
    # from its own result, the descent takes nothing more
    again = improve_schedule(
        single.instance, result.schedule, allowed=single.allocation.allowed(), seed=0,
        iterations=10**6, params=params,
    )  # fmt: skip
    assert again.operators["descent"].accepted == 0
    assert again.makespan == result.makespan


def test_beside_a_pure_descent_the_other_chains_search(
    single: Case, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``descent_share=1`` with several workers: chain 0 descends, the others run
    the destroy-repair search (the odd ones with fills), not a second descent."""
    started = spy_chain_processes(monkeypatch)
    params = ImproveParameters(max_work=20_000, descent_share=1.0)
    result = improve_schedule(
        single.instance, single.start, allowed=single.allocation.allowed(), seed=0,
        iterations=10**6, workers=3, params=params,
    )  # fmt: skip
    seen = {}
    for i, arguments in started.items():
        chain_params = arguments["params"]
        assert isinstance(chain_params, ImproveParameters)
        seen[i] = (chain_params.descent_share, chain_params.fills)
    assert seen == {1: (0.0, True), 2: (0.0, False)}
    assert result.chains == 1 and result.iterations == 0  # chain 0: the descent alone


def test_a_descent_beside_a_search_is_never_worse_and_reproducible(single: Case) -> None:
    """The descent is chain 0 whatever the workers, so two workers give its plan
    or a shorter one, the same in every run."""

    def run(workers: int) -> ImproveResult:
        return improve_schedule(
            single.instance, single.start, allowed=single.allocation.allowed(), seed=0,
            iterations=10**6, workers=workers,
            params=ImproveParameters(max_work=80_000, descent_share=1.0),
        )  # fmt: skip

    one, two, again = run(1), run(2), run(2)
    assert two.chains == 2
    assert two.makespan <= one.makespan
    assert (two.makespan, two.chain) == (again.makespan, again.chain)
    assert _routes(two.schedule) == _routes(again.schedule)
    if two.chain == 1:  # the search's plan: destroy-repair iterations, no descent
        assert two.iterations > 0 and two.operators["descent"].used == 0
    _assert_valid(single, two)


def test_the_odd_chains_start_from_odd_start(demo: Case, monkeypatch: pytest.MonkeyPatch) -> None:
    better = improve_schedule(
        demo.instance, demo.start, allowed=demo.joint, seed=0, iterations=30
    ).schedule
    started = spy_chain_processes(monkeypatch)
    improve_schedule(
        demo.instance, demo.start, allowed=demo.joint, seed=0, iterations=5, workers=4,
        odd_start=better,
    )  # fmt: skip
    names = [a.name for a in demo.instance.auvs]
    first = {a: tuple(demo.start.routes.get(a, ())) for a in names}
    odd = {a: tuple(better.routes.get(a, ())) for a in names}
    odd_ms = int(export_schedule(demo.instance, better).makespan * 1000)
    starts = {i: (a["routes"], a["start_makespan"]) for i, a in started.items()}
    assert starts[1] == starts[3] == (odd, odd_ms)
    assert starts[2][0] == first


def test_an_odd_chain_that_keeps_its_start_returns_it(demo: Case) -> None:
    """A chain from ``odd_start`` that finds nothing better hands back its own
    start, not ``schedule``: the result is never worse than either start."""
    better = improve_schedule(demo.instance, demo.start, allowed=demo.joint, seed=0, iterations=60)
    assert better.makespan < better.start_makespan
    # a target every start meets: no chain takes an iteration
    result = improve_schedule(
        demo.instance, demo.start, allowed=demo.joint, seed=0, iterations=50, workers=2,
        odd_start=better.schedule, params=ImproveParameters(target=1e9),
    )  # fmt: skip
    assert result.chains == 2 and result.iterations == 0 and result.chain == 1
    assert result.makespan == better.makespan < result.start_makespan
    assert export_schedule(demo.instance, result.schedule).makespan == result.makespan
    assert coverage_problems(demo.instance, result.schedule) == []


def test_the_descent_tries_the_route_that_ends_last_first(
    demo: Case, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Only the last route's moves can shorten the plan at once: the descent's
    first candidate moves a visit of the AUV whose route ends last."""
    seen: list[tuple[str, set[str]]] = []
    evaluate = improve_module._Chain._evaluate

    def spy(self: improve_module._Chain, orders: dict[str, tuple[int, ...]]) -> object:
        if not seen:
            ends = dict(zip(self.names, self.current.ends, strict=True))
            last = max(self.names, key=lambda a: (ends[a], -self.names.index(a)))
            changed = {a for a in self.names if orders[a] != self.current.orders[a]}
            seen.append((last, changed))
        return evaluate(self, orders)

    monkeypatch.setattr(improve_module._Chain, "_evaluate", spy)
    # the start's send stays with rexrov2, so that rexrov2's route ends last
    params = ImproveParameters(max_work=10**9, descent_share=1.0, descent_window=2, hand_send=False)
    result = improve_schedule(
        demo.instance, demo.start, allowed=demo.allocation.allowed(), seed=0,
        iterations=10**6, params=params,
    )  # fmt: skip
    assert seen, "the descent evaluated no candidate"
    last, changed = seen[0]
    assert changed == {last}
    # and the fleet's first AUV is not the last one here, so the order matters
    assert last != demo.instance.auvs[0].name
    _assert_valid(demo, result)
