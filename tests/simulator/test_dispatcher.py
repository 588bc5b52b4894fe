"""Execution with monitoring and replanning."""

from __future__ import annotations

import json
from collections.abc import Callable

import pytest

from cpfleet.exceptions import CpfleetError, CpfleetInputError
from cpfleet.mission import Goal, GoalKind, Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.simulator import (
    ActionStatus,
    AuvState,
    Dispatcher,
    EventKind,
    PlanRequest,
    ReplanPolicy,
    execute,
    heuristic_planner,
    make_disturbances,
    simulate,
    state_mission,
)

CAUSES = {"delay", "energy", "consumption", "condition", "vehicle_lost", "blocked", "request"}


def test_no_deviation_no_replan(small_mission: Mission, small_plan: TimedPlan) -> None:
    report = execute(small_mission, small_plan, planner=heuristic_planner)
    assert report.replans == ()
    assert report.executed_makespan == pytest.approx(report.planned_makespan, abs=0.5)
    assert not report.goals_lost
    assert len(report.plans) == 1


def test_fault_and_current_replanning_saves_the_mission(
    demo_mission: Mission, demo_plan: TimedPlan
) -> None:
    kwargs = {"current": (0.05, 0.0), "faults": ["battery:rexrov2:2.5"]}
    # without replanning the battery runs dry: reported, goals lost
    plain = execute(demo_mission, demo_plan, replan=False, **kwargs)  # type: ignore[arg-type]
    assert plain.simulation.events_of(EventKind.ENERGY_DEPLETED)
    assert plain.goals_lost
    assert plain.replans == ()
    same = simulate(demo_mission, demo_plan, **kwargs)  # type: ignore[arg-type]
    assert len(same.goals_lost) == len(plain.goals_lost)
    # with replanning every goal is achieved and the battery never runs dry
    report = execute(
        demo_mission,
        demo_plan,
        planner=heuristic_planner,
        time_limit=1.0,
        **kwargs,  # type: ignore[arg-type]
    )
    assert not report.goals_lost
    assert not report.simulation.events_of(EventKind.ENERGY_DEPLETED)
    assert min(report.simulation.min_energy.values()) > 0.0
    assert report.adopted_replans >= 1
    assert {r.cause for r in report.replans} <= CAUSES
    assert len(report.plans) == 1 + report.adopted_replans
    # the first replan happens once the fault shows, long before the planned end
    first = report.replans[0]
    assert 0.0 < first.time < report.planned_makespan
    replan_events = report.simulation.events_of(EventKind.REPLAN)
    assert len(replan_events) == report.adopted_replans
    # actions of the first plan after the replan were superseded, not executed
    assert any(a.status is ActionStatus.SUPERSEDED for a in report.simulation.actions)
    for a in report.simulation.actions:
        if a.status is ActionStatus.DONE and a.plan > 0:
            assert a.start is not None and a.start >= first.time - 1e-9


def test_replan_on_demand(small_mission: Mission, small_plan: TimedPlan) -> None:
    report = execute(small_mission, small_plan, planner=heuristic_planner, replan_at=[300.0])
    assert [(r.time, r.cause, r.status) for r in report.replans] == [(300.0, "request", "adopted")]
    # the exploration (180 s .. 381 s) was executing: it finished as planned
    explore = next(a for a in report.simulation.actions if a.action.name == "rexrov_explore_ob")
    assert explore.status is ActionStatus.DONE and explore.plan == 0
    assert explore.end == pytest.approx(float(explore.action.end))
    assert report.replans[0].goals == 2  # image and data remain
    assert not report.goals_lost
    second = [a for a in report.simulation.actions if a.plan == 1]
    assert second and all(a.start is not None and a.start >= 300.0 for a in second)


def test_replan_when_all_goals_are_done_drops_the_rest(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    report = execute(small_mission, small_plan, planner=heuristic_planner, replan_at=[5000.0])
    assert report.replans[0].status == "done"
    assert not report.goals_lost


def test_overrun_triggers_a_delay_replan(small_mission: Mission, small_plan: TimedPlan) -> None:
    policy = ReplanPolicy(delay_threshold=30.0, time_limit=1.0)
    report = execute(
        small_mission,
        small_plan,
        planner=heuristic_planner,
        policy=policy,
        faults=["delay:rexrov_take_image:10"],
    )
    assert report.replans and report.replans[0].cause == "delay"
    # detected while the image was still running: its expected end plus the threshold
    assert report.replans[0].time == pytest.approx(400.964 + 30.0, abs=1e-3)
    assert not report.goals_lost


def test_late_asv_pushes_the_refuel(small_mission: Mission, small_plan: TimedPlan) -> None:
    sim = simulate(small_mission, small_plan, faults=["delay:asv_wamv_navigate:20"])
    refuel = next(a for a in sim.actions if a.action.name == "rexrov_refuelling")
    asv = next(a for a in sim.actions if a.action.name == "asv_wamv_navigate")
    assert asv.end is not None and asv.end > float(refuel.action.start)
    assert refuel.start == pytest.approx(asv.end)  # it waited for the ASV to be deployed
    assert not sim.events_of(EventKind.ASV_ABSENT)
    assert not sim.goals_lost


def test_planner_without_plan_is_reported(small_mission: Mission, small_plan: TimedPlan) -> None:
    def nothing(mission: Mission, request: PlanRequest) -> TimedPlan | None:
        return None

    report = execute(small_mission, small_plan, planner=nothing, replan_at=[300.0])
    assert report.replans[0].status == "failed"
    assert report.simulation.events_of(EventKind.REPLAN_FAILED)
    assert not report.goals_lost  # the old plan went on
    with pytest.raises(CpfleetError, match="no plan"):
        execute(small_mission, None, planner=nothing)


def test_execute_solves_first(demo_mission: Mission) -> None:
    report = execute(demo_mission, None, planner=heuristic_planner)
    assert not report.goals_lost
    assert report.planned_makespan > 0


def test_report_json(small_mission: Mission, small_plan: TimedPlan) -> None:
    report = execute(small_mission, small_plan, planner=heuristic_planner, replan_at=[300.0])
    data = json.loads(report.to_json(actions=True))
    for key in (
        "planned_makespan",
        "executed_makespan",
        "replans",
        "goals_achieved",
        "goals_lost",
        "min_energy_margin",
    ):
        assert key in data
    assert data["replans"] == 1 and data["goals_lost"] == 0 and data["goals_achieved"] == 3
    assert data["replan_log"][0]["cause"] == "request"
    assert data["min_energy_margin"] == pytest.approx(
        min(report.simulation.min_energy.values()) - 10.0, abs=1e-5
    )
    assert len(data["actions"]) == len(report.simulation.actions)


def test_dispatcher_api_misuse(small_mission: Mission, small_plan: TimedPlan) -> None:
    d = Dispatcher(small_mission, small_plan, planner=heuristic_planner)
    with pytest.raises(CpfleetInputError, match="replan time"):
        d.request_replan(-1.0)
    d.run()
    with pytest.raises(CpfleetInputError, match="before run"):
        d.request_replan(10.0)
    with pytest.raises(CpfleetError, match="runs once"):
        d.run()
    with pytest.raises(CpfleetInputError, match="delay_threshold"):
        ReplanPolicy(delay_threshold=0.0)


def test_state_mission(small_mission: Mission) -> None:
    sub = state_mission(
        small_mission,
        {"rexrov1": AuvState("wp1", 26.9764321, 1, 0, consumption_rate=0.123456)},
        "wp2",
        (Goal(GoalKind.DATA, "wp3"),),
        name="small_replan1",
    )
    auv = sub.auv("rexrov1")
    assert auv.start == "wp1" and auv.initial_image_data == 1
    assert auv.energy == pytest.approx(26.976432)
    assert auv.consumption_rate == pytest.approx(0.1235)  # rounded up to 1e-4
    assert sub.asv is not None and sub.asv.start == "wp2"
    assert sub.goals == (Goal(GoalKind.DATA, "wp3"),)
    assert sub.name == "small_replan1"


def test_vehicle_lost_goals_go_to_the_others(demo_mission: Mission, demo_plan: TimedPlan) -> None:
    # rexrov1 empties early: its goals are replanned for rexrov2
    report = execute(
        demo_mission,
        demo_plan,
        planner=heuristic_planner,
        faults=["battery:rexrov1:40@100"],
        policy=ReplanPolicy(time_limit=1.0),
    )
    assert report.simulation.events_of(EventKind.ENERGY_DEPLETED)
    causes = [r.cause for r in report.replans]
    assert "vehicle_lost" in causes or "consumption" in causes
    done_by_2 = {
        a.action.signature
        for a in report.simulation.actions
        if a.status is ActionStatus.DONE and a.action.args[0] == "rexrov2" and a.plan > 0
    }
    assert done_by_2
    assert (
        len(report.goals_lost)
        < len(simulate(demo_mission, demo_plan, faults=["battery:rexrov1:40@100"]).goals_lost)
        or not report.goals_lost
    )


def test_make_disturbances_seed_turns_on_perturbation() -> None:
    assert make_disturbances(seed=1).perturbation is not None
    assert make_disturbances().perturbation is None


def _cutting(stage: str) -> Callable[[Mission, PlanRequest], TimedPlan | None]:
    """The heuristic planner, saying its time limit cut ``stage`` (as a planner whose
    limit cut it)."""

    def planner(mission: Mission, request: PlanRequest) -> TimedPlan | None:
        plan = heuristic_planner(mission, request)
        request.cuts.append(stage)
        return plan

    return planner


def test_a_replan_records_the_stages_its_planner_cut(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    cut_planner = _cutting("improve")
    cut = execute(small_mission, small_plan, planner=cut_planner, replan_at=[300.0])
    whole = execute(small_mission, small_plan, planner=heuristic_planner, replan_at=[300.0])
    assert [r.clock_cuts for r in cut.replans] == [("improve",)]
    assert [r.clock_cuts for r in whole.replans] == [()]  # the heuristic alone cuts nothing
    assert json.loads(cut.to_json())["replan_log"][0]["clock_cuts"] == ["improve"]


def test_a_first_plan_planned_by_execute_keeps_its_cuts(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    cut_planner = _cutting("heuristic")
    planned = execute(small_mission, None, planner=cut_planner, replan=False)
    given = execute(small_mission, small_plan, planner=cut_planner, replan_at=[300.0])
    whole = execute(small_mission, None, planner=heuristic_planner, replan=False)
    assert planned.first_plan_cuts == ("heuristic",)
    assert json.loads(planned.to_json())["first_plan_clock_cuts"] == ["heuristic"]
    assert given.first_plan_cuts == ()  # a given plan was not planned here
    assert [r.clock_cuts for r in given.replans] == [("heuristic",)]
    assert whole.first_plan_cuts == ()
    assert json.loads(whole.to_json())["first_plan_clock_cuts"] == []


def test_the_default_planner_passes_the_solve_s_cuts_on(
    monkeypatch: pytest.MonkeyPatch, small_mission: Mission, small_plan: TimedPlan
) -> None:
    from cpfleet.result import Result, Status
    from cpfleet.simulator.replanning import default_planner

    def solve(mission: Mission, **options: object) -> Result:
        return Result(
            status=Status.FEASIBLE,
            mission=mission.name,
            mode="ga",
            plan=small_plan,
            clock_cuts=("bound", "improve"),
        )

    monkeypatch.setattr("cpfleet.pipeline.solve", solve)
    request = PlanRequest(5.0)
    assert default_planner(small_mission, request) is small_plan
    assert request.cuts == ["bound", "improve"]
    assert PlanRequest(5.0) == PlanRequest(5.0, cuts=["cp-sat"])  # not part of the request


def test_the_simulate_summary_names_a_replan_s_cut(
    capsys: pytest.CaptureFixture[str], small_mission: Mission, small_plan: TimedPlan
) -> None:
    from dataclasses import replace

    from cpfleet.cli.simulate_cmd import _print_summary

    report = execute(small_mission, small_plan, planner=heuristic_planner, replan_at=[300.0])
    data = json.loads(report.to_json())
    for cuts, said in (((), False), (("improve", "cp-sat"), True)):
        record = replace(report.replans[0], clock_cuts=cuts)
        _print_summary(data, replace(report, replans=(record,)), [])
        lines = [x for x in capsys.readouterr().out.splitlines() if "replan at" in x]
        assert len(lines) == 1
        assert ("the time limit cut improve, cp-sat short" in lines[0]) is said
