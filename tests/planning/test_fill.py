"""Fills: extra takes that top a store up so that it can be sent.

The domain lets ``rexrov_take_image`` and ``rexrov_take_sample_data`` repeat
at any observation point, and a send needs its store at least full, so a
store the visits leave short can still be sent.
"""

from __future__ import annotations

import dataclasses
import json
from fractions import Fraction
from pathlib import Path

import pytest
from missions import assert_valid_cpfleet, line_mission, spy_chain_processes

from cpfleet import simulate, solve
from cpfleet.mission import Goal, GoalKind
from cpfleet.planning.diagnosis import diagnose, fill_gain
from cpfleet.planning.export import schedule_to_plan
from cpfleet.planning.heuristic import RoutePlanner, construct_schedule
from cpfleet.planning.improve import ImproveParameters, improve_schedule
from cpfleet.planning.instance import PlanningInstance, StepKind, compile_instance
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Step
from cpfleet.result import Result
from cpfleet.scenarios import load_preset
from cpfleet.schemas import report_schema


@pytest.fixture
def short() -> PlanningInstance:
    # the visits add 5 image units, the store holds 6: no visit order fills it
    return compile_instance(line_mission(image_capacity=6))


def goal(inst: PlanningInstance, i: int) -> Step:
    return Step.goal(i, inst.groups[i].waypoint)


def test_a_fill_tops_the_store_up_for_the_send(short: PlanningInstance) -> None:
    route = (*(goal(short, i) for i in range(5)), Step.fill("wp24", image=1))
    ev = evaluate_route(short, "rexrov1", (*route, Step.transmit("wp20", image=True, sample=False)))
    assert ev.feasible, ev.reason
    assert ev.image_levels[-3:] == (5, 6, 0)
    # the take drains action_energy (0.2)
    assert ev.energy_after[5] == ev.energy_after[4] - Fraction("0.2")


def test_a_send_without_the_fill_is_refused(short: PlanningInstance) -> None:
    route = (*(goal(short, i) for i in range(5)), Step.transmit("wp20", image=True, sample=False))
    ev = evaluate_route(short, "rexrov1", route)
    assert not ev.feasible and "needs a full store, has 5/6" in (ev.reason or "")


@pytest.mark.parametrize(
    ("fill", "message"),
    [
        (Step.fill("wp0", image=1), "cannot take images at wp0"),  # no observation point
        (Step.fill("wp24", sample=1), "cannot take samples at wp24"),  # no perception sensor
        (Step.fill("wp24", image=2), "image store 5/6 cannot take 2 more"),
    ],
)
def test_a_fill_the_domain_or_the_store_forbids_is_refused(
    short: PlanningInstance, fill: Step, message: str
) -> None:
    ev = evaluate_route(short, "rexrov1", (*(goal(short, i) for i in range(5)), fill))
    assert not ev.feasible
    assert ev.failed_step == 5
    assert message in (ev.reason or "")


def test_a_fill_step_takes_something() -> None:
    with pytest.raises(ValueError, match="at least one image or sample"):
        Step.fill("wp24")
    with pytest.raises(ValueError, match="takes no extra"):
        Step(StepKind.GOAL, "wp24", group=0, fill_image=1)
    assert str(Step.fill("wp24", image=2, sample=1)) == "fill[2 image+1 sample]@wp24"


def test_a_mission_whose_visits_cannot_fill_a_store_is_planned_with_a_fill(
    short: PlanningInstance, validate_binary: Path
) -> None:
    # before fills, cpfleet reported such a mission infeasible (no store to send)
    assert not [f for f in diagnose(short).findings if f.kind == "data"]
    res = construct_schedule(short, {"rexrov1": [g.index for g in short.groups]})
    route = res.schedule.routes["rexrov1"]
    fills = [s for s in route if s.kind is StepKind.FILL]
    assert len(fills) == 1 and fills[0].fill_image >= 1
    plan = schedule_to_plan(short, res.schedule)
    takes = [a for a in plan.actions if a.name == "rexrov_take_image"]
    assert len(takes) == 4 + fills[0].fill_image  # one per image goal, then the fill's
    assert_valid_cpfleet(short.mission, plan)


def test_the_pipeline_plans_it_and_its_report_keeps_the_fill(short: PlanningInstance) -> None:
    result = solve(short.mission, time_limit=5, seed=0, workers=1)
    assert result.has_plan and result.plan_valid is True
    assert result.schedule is not None
    assert result.schedule.count(StepKind.FILL) >= 1
    report = json.loads(json.dumps(result.to_dict()))
    again = Result.from_dict(report)
    assert again.schedule == result.schedule
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.Draft202012Validator(report_schema()).validate(report)
    fills = [s for r in report["routes"].values() for s in r if s["kind"] == "fill"]
    assert fills and all(s["fill_image"] + s["fill_sample"] >= 1 for s in fills)


def test_the_simulator_executes_a_plan_with_a_fill(short: PlanningInstance) -> None:
    res = construct_schedule(short, {"rexrov1": [g.index for g in short.groups]})
    run = simulate(short.mission, schedule_to_plan(short, res.schedule))
    assert not run.goals_lost


def test_a_sender_that_can_take_no_data_anywhere_is_definitely_infeasible() -> None:
    # explore goals only and an AUV that is not capable: no take is possible
    mission = line_mission(image_capacity=6)
    goals = tuple(g for g in mission.goals if g.kind in (GoalKind.EXPLORE, GoalKind.DATA))
    auvs = tuple(dataclasses.replace(a, capable=False) for a in mission.auvs)
    inst = compile_instance(mission.replace(goals=goals, auvs=auvs))
    data = [f for f in diagnose(inst).findings if f.kind == "data"]
    assert len(data) == 1 and data[0].definite
    assert "nor take images or samples where they are" in data[0].message


def test_explore_goals_alone_let_a_capable_auv_fill_a_store() -> None:
    mission = line_mission(image_capacity=6)
    goals = tuple(g for g in mission.goals if g.kind in (GoalKind.EXPLORE, GoalKind.DATA))
    inst = compile_instance(mission.replace(goals=goals))
    assert inst.fills_a_store("rexrov1", [g.index for g in inst.groups])
    assert not [f for f in diagnose(inst).findings if f.kind == "data"]


def test_a_sender_that_could_take_data_only_away_from_its_goals_is_not_definite() -> None:
    # rexrov1 may send and act at ob_1's waypoint, where no goal is; rexrov2
    # does the goals but may not act at the TC
    mission = line_mission(auvs=2, image_capacity=6)
    goals = tuple(
        g
        for g in mission.goals
        if g.kind is GoalKind.DATA or (g.kind is GoalKind.EXPLORE and g.target != "ob_1")
    )
    names = frozenset(mission.waypoint_names)
    can_act = {
        "rexrov1": frozenset({"wp0", "wp11", "wp20", "wp21"}),
        "rexrov2": names - {"wp20"},
    }
    inst = compile_instance(mission.replace(goals=goals, can_act=can_act))
    assert not inst.fills_a_store("rexrov1", [g.index for g in inst.groups])
    data = [f for f in diagnose(inst).findings if f.kind == "data"]
    assert len(data) == 1 and not data[0].definite


def test_a_route_that_needs_no_fill_gets_none() -> None:
    # fills come in only where the stores are what no route fits
    inst = compile_instance(load_preset("problem_1", robots=1))
    res = construct_schedule(inst, {"rexrov1": [g.index for g in inst.groups]})
    assert res.schedule.count(StepKind.FILL) == 0
    assert res.schedule.count(StepKind.TRANSMIT) >= 1


def test_a_planner_with_fills_finds_no_longer_a_route() -> None:
    # a tiny order (no front is thinned): the programme with fills explores
    # every route of the one without, and more
    mission = line_mission(image_capacity=2)
    auvs = tuple(
        dataclasses.replace(a, perception_sensor=f"{a.name}_perception", sample_capacity=2)
        for a in mission.auvs
    )
    goals = (*mission.goals, Goal(GoalKind.SAMPLE, "ob_2"), Goal(GoalKind.SAMPLE, "ob_3"))
    inst = compile_instance(mission.replace(auvs=auvs, goals=goals))
    groups = sorted(
        (g.index for g in inst.groups if inst.option("rexrov1", g.index) is not None),
        key=lambda g: (inst.groups[g].waypoint, g),
    )
    plain = RoutePlanner(inst, "rexrov1").stations(groups, True)
    filled = RoutePlanner(inst, "rexrov1", fills=True).stations(groups, True)
    assert plain.steps is not None and filled.steps is not None
    assert not any(s.kind is StepKind.FILL for s in plain.steps)
    assert filled.estimate <= plain.estimate
    for steps in (plain.steps, filled.steps):
        assert evaluate_route(inst, "rexrov1", steps).feasible


def test_the_odd_chains_of_the_search_plan_with_fills(monkeypatch: pytest.MonkeyPatch) -> None:
    started = spy_chain_processes(monkeypatch)
    inst = compile_instance(load_preset("problem_1", robots=1))
    start = construct_schedule(inst, {"rexrov1": [g.index for g in inst.groups]}).schedule
    result = improve_schedule(inst, start, seed=0, iterations=5, workers=4)
    seen = {}
    for i, arguments in started.items():
        params = arguments["params"]
        assert isinstance(params, ImproveParameters)
        seen[i] = params.fills
    assert seen == {1: True, 2: False, 3: True}
    assert result.chains == 1  # the spies ran nothing: chain 0 alone, without fills


def test_fills_void_cp_sat_proofs_only_where_they_may_help() -> None:
    # a data goal and a capable AUV with a camera: a fill may help
    mission = line_mission(image_capacity=6)
    reason = fill_gain(compile_instance(mission))
    assert reason is not None and "rexrov1 may top a store up" in reason
    # no AUV can take data: no fill
    auvs = tuple(dataclasses.replace(a, capable=False) for a in mission.auvs)
    explore = tuple(g for g in mission.goals if g.kind in (GoalKind.EXPLORE, GoalKind.DATA))
    assert fill_gain(compile_instance(mission.replace(auvs=auvs, goals=explore))) is None
    # no data goal and no store the visits could fill: no send is ever needed
    quiet = line_mission(image_capacity=6, data_goal=False)
    assert fill_gain(compile_instance(quiet)) is None
    # no data goal, but the visits overflow the store: sends are forced
    assert fill_gain(compile_instance(line_mission(image_capacity=2, data_goal=False)))
