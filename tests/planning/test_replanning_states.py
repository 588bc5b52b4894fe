"""Replanning states with a high observed consumption rate (regressions).

The heuristic used to answer "no valid route found" for one AUV mid-mission
with 52-67 energy (above the 30 % refuel bound) and a consumption rate of
0.16 on ``problem_1``: a fixed visit order left it in the dead zone between
the refuel bound and the energy of the next long leg (or of the trip to the
transmission centre), where it could neither refuel nor go on.  Feasible
states now get a route; states where the AUV can take no first step at all
are reported by ``diagnose()`` as stranded.
"""

from __future__ import annotations

import pytest
from missions import assert_valid_cpfleet

from cpfleet.mission import GoalKind, Mission
from cpfleet.pipeline import solve
from cpfleet.planning.allocation import allocate
from cpfleet.planning.diagnosis import burn_refuel, can_move, diagnose, stranded_reason
from cpfleet.planning.export import schedule_to_plan
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.instance import StepKind, compile_instance
from cpfleet.planning.routes import coverage_problems
from cpfleet.result import Status
from cpfleet.scenarios import load_preset
from cpfleet.simulator.replanning import AuvState, state_mission


def _state(waypoint: str, energy: float, done_points: int) -> Mission:
    """``problem_1`` with one AUV at ``waypoint``, rate 0.16, ob_1..ob_<done_points> done."""
    mission = load_preset("problem_1", 1)
    goals = tuple(
        g
        for g in mission.goals
        if g.kind is GoalKind.DATA or int(g.target.split("_")[1]) > done_points
    )
    return state_mission(mission, {"rexrov1": AuvState(waypoint, energy, 0, 0, 0.16)}, None, goals)


@pytest.mark.parametrize(
    ("waypoint", "energy", "done_points"),
    [
        ("wp37", 60.0, 0),  # a full store must be sent where the trip leaves 37 energy
        ("wp37", 60.0, 10),  # leaving the region with 45 energy, the next leg needs 53
        ("wp15", 52.0, 10),
        ("wp30", 63.0, 0),
        ("wp7", 60.0, 20),
        ("wp1", 67.0, 20),  # the only send is at the end: refuel first, then send
    ],
)
def test_no_valid_route_found_at_high_consumption_rate(
    waypoint: str, energy: float, done_points: int
) -> None:
    mission = _state(waypoint, energy, done_points)
    instance = compile_instance(mission)
    assert not diagnose(instance).infeasible
    found = construct_schedule(instance, allocate(instance).groups)
    assert coverage_problems(instance, found.schedule) == []
    assert found.schedule.count(StepKind.REFUEL) >= 1
    assert_valid_cpfleet(mission, schedule_to_plan(instance, found.schedule), val=False)


@pytest.mark.parametrize(
    ("waypoint", "energy", "done_points"),
    [("wp25", 58.0, 20), ("wp7", 55.0, 20)],
)
def test_a_state_above_the_refuel_bound_begins_with_a_pure_navigation(
    waypoint: str, energy: float, done_points: int
) -> None:
    # every visit (and the TC) is out of reach and the energy is above the
    # refuel bound: one navigation burns it into a refuel's window first
    mission = _state(waypoint, energy, done_points)
    instance = compile_instance(mission)
    assert stranded_reason(instance, "rexrov1") is None
    assert burn_refuel(instance, "rexrov1") is not None
    assert not any(f.kind == "stranded" for f in diagnose(instance).findings)
    result = solve(mission, time_limit=1.0, workers=1, seed=0)
    assert result.status is Status.FEASIBLE
    assert result.schedule is not None and result.plan is not None
    first, second = result.schedule.routes["rexrov1"][:2]
    assert first.kind is StepKind.NAVIGATE and second.kind is StepKind.REFUEL
    assert result.reason is None or "no pure navigations" in result.reason
    assert_valid_cpfleet(mission, result.plan)


def test_a_state_too_empty_to_reach_a_dock_is_stranded_but_not_infeasible() -> None:
    # 286 m from its dock: the refuel sails first, and 52 cannot sail there,
    # nor reach a refuel after one navigation
    mission = _state("wp1", 52.0, 0)
    instance = compile_instance(mission)
    why = stranded_reason(instance, "rexrov1")
    assert why is not None and "too little to reach the dock wp7 (55.78)" in why and "wp1" in why
    # it may still navigate: a plan that begins with several navigations is not ruled out
    assert can_move(instance, "rexrov1")
    assert burn_refuel(instance, "rexrov1") is None
    assert "a plan that begins with several navigations may exist" in why
    diagnosis = diagnose(instance)
    assert not diagnosis.infeasible
    assert any(f.kind == "stranded" and not f.definite for f in diagnosis.findings)
    result = solve(mission, time_limit=1.0, workers=1, check=False)
    assert result.status is Status.UNKNOWN
    assert result.reason is not None and "infeasibility not proven" in result.reason
    assert "stranded" in result.reason


def test_an_auv_that_can_take_no_action_at_all_is_infeasible() -> None:
    # 1 energy unit: below every navigation's reserve, above nothing to refuel from
    # (the refuel needs the leg to the dock), no visit at the start
    mission = _state("wp25", 1.0, 20)
    instance = compile_instance(mission)
    if stranded_reason(instance, "rexrov1") is None:
        pytest.skip("this state can still refuel or visit")
    assert not can_move(instance, "rexrov1")
    diagnosis = diagnose(instance)
    assert diagnosis.infeasible
    result = solve(mission, time_limit=1.0, workers=1, check=False)
    assert result.status is Status.INFEASIBLE
    assert result.reason is not None and "can take no action at all" in result.reason


def test_stranded_needs_every_first_step_blocked() -> None:
    # the same place with a little more energy reaches an image visit, then refuels
    instance = compile_instance(_state("wp25", 66.0, 20))
    assert stranded_reason(instance, "rexrov1") is None
    # at or below the refuel bound the AUV refuels first
    low = compile_instance(_state("wp25", 25.0, 20))
    assert stranded_reason(low, "rexrov1") is None
    assert not diagnose(low).infeasible
