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

from dataclasses import replace
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from missions import assert_valid_cpfleet

from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.pipeline import solve
from cpfleet.planning.allocation import allocate
from cpfleet.planning.diagnosis import (
    battery_reach,
    burn_refuel,
    can_move,
    diagnose,
    stranded_for_good,
    stranded_reason,
)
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


def test_a_state_too_empty_to_reach_a_dock_is_stranded_for_good() -> None:
    # 286 m from its dock: the refuel sails first, and 52 cannot sail there,
    # nor reach a refuel after one navigation
    mission = _state("wp1", 52.0, 0)
    instance = compile_instance(mission)
    why = stranded_reason(instance, "rexrov1")
    assert why is not None and "too little to reach the dock wp7 (55.78)" in why and "wp1" in why
    # it may still navigate, so the route model alone rules nothing out ...
    assert can_move(instance, "rexrov1")
    assert burn_refuel(instance, "rexrov1") is None
    assert "a plan that begins with several navigations may exist" in why
    # ... but no walk helps: the most it can arrive anywhere with is 52 at wp1,
    # and every dock it can sail near lies beyond its battery or its refuel bound
    reach = battery_reach(instance, "rexrov1")
    assert reach["wp1"] == 52 and reach["wp2"] == Fraction(52) - 8 * Fraction("0.16")
    assert max(reach.values()) == 52 and len(reach) == 7
    for_good = stranded_for_good(instance, "rexrov1")
    assert for_good is not None and "wp9 at least 4.807 short of the refuel to wp7" in for_good
    diagnosis = diagnose(instance)
    assert diagnosis.infeasible
    assert any(f.kind == "stranded" and f.definite for f in diagnosis.findings)
    result = solve(mission, time_limit=1.0, workers=1, check=False)
    assert result.status is Status.INFEASIBLE
    assert result.reason is not None and "no plan that sails first exists either" in result.reason
    assert "several navigations may exist" not in result.reason


def _two_legs_to_burn(energy: float) -> Mission:
    """One AUV at wp0 with ``energy`` (rate 0.25, refuel bound 30): a dock 8 m away,
    wp1 40 m away, the goals 170 m away (out of reach until a refuel)."""
    return Mission(
        name="burn",
        waypoints=(
            Waypoint("wp0", 0, 0),
            Waypoint("wp1", 0, 40),
            Waypoint("wp2", 8, 0),
            Waypoint("wp3", 170, 0),
            Waypoint("wp4", -60, 0),
        ),
        observation_points=(ObservationPoint("ob_1", "wp3"),),
        docks=(DockingPoint("wp2"),),
        transmission_centre=TransmissionCentre("wp4"),
        auvs=(
            AUV(
                "rexrov1",
                "wp0",
                initial_energy=energy,
                consumption_rate=0.25,
                camera="rexrov1_camera",
            ),
        ),
        asv=ASV("wamv1", "wp2"),
        goals=(Goal(GoalKind.IMAGE, "ob_1"),),
    )


def test_a_stranded_auv_that_two_navigations_bring_into_a_refuel_window_proves_nothing() -> None:
    # 50 at wp0: above the refuel bound, one navigation leaves 40 (wp1) or 48
    # (the dock), both above it, and the goal needs 170 * 0.25 + 10 = 52.5 to
    # reach; wp0 -> wp1 -> wp0 burns 20 and refuels from wp0 at 30
    instance = compile_instance(_two_legs_to_burn(50.0))
    assert stranded_reason(instance, "rexrov1") is not None
    assert burn_refuel(instance, "rexrov1") is None
    assert can_move(instance, "rexrov1")
    assert stranded_for_good(instance, "rexrov1") is None
    diagnosis = diagnose(instance)
    assert not diagnosis.infeasible
    assert any(f.kind == "stranded" and not f.definite for f in diagnosis.findings)


def test_a_stranded_auv_with_no_refuel_nor_visit_in_any_walk_is_stranded_for_good() -> None:
    # the dock moved 283 m away: its refuel needs 70.7 from wp0 but at most 30
    # (the refuel bound), and 30 at wp0 reaches wp1 (20) and the TC (15) only
    mission = _two_legs_to_burn(30.0)
    far = mission.replace(
        waypoints=(*mission.waypoints[:2], Waypoint("wp2", 200, 200), *mission.waypoints[3:])
    )
    instance = compile_instance(far)
    assert stranded_reason(instance, "rexrov1") is not None
    assert can_move(instance, "rexrov1")
    assert battery_reach(instance, "rexrov1") == {"wp0": 30, "wp1": 20, "wp4": 15}
    why = stranded_for_good(instance, "rexrov1")
    assert why is not None
    assert "no waypoint it can sail to has a refuel whose window it could enter" in why
    assert "at ob_1[image] at least" not in why and "can sail to no visit it could perform" in why
    assert diagnose(instance).infeasible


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


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    points=st.lists(
        st.tuples(st.integers(-60, 60), st.integers(-60, 60)), min_size=3, max_size=6, unique=True
    ),
    energy=st.integers(5, 60),
    rate=st.sampled_from(["0.1", "0.25", "0.5"]),
)
def test_battery_reach_is_the_most_energy_any_walk_arrives_with(
    points: list[tuple[int, int]], energy: int, rate: str
) -> None:
    # every walk of navigations from the start, brute force (a walk that comes
    # back to a waypoint arrives with less than it had there, so simple paths
    # give the most), against Dijkstra's labels
    names = [f"wp{i}" for i in range(len(points))]
    mission = _two_legs_to_burn(float(energy))
    mission = mission.replace(
        waypoints=tuple(Waypoint(n, x, y) for n, (x, y) in zip(names, points, strict=True)),
        observation_points=(ObservationPoint("ob_1", names[-1]),),
        docks=(DockingPoint(names[1]),),
        transmission_centre=TransmissionCentre(names[2]),
        auvs=(replace(mission.auvs[0], consumption_rate=float(rate)),),
        asv=ASV("wamv1", names[1]),
    )
    instance = compile_instance(mission)
    drain = Fraction(rate)
    reserve = Fraction(10)
    best: dict[str, Fraction] = {}

    def walk(here: str, e: Fraction, seen: frozenset[str]) -> None:
        best[here] = max(best.get(here, e), e)
        for w in names:
            if w in seen:
                continue
            need = instance.distance(here, w) * drain
            if e >= need + reserve - Fraction(1, 10**6):
                walk(w, e - need, seen | {w})

    walk("wp0", Fraction(energy), frozenset({"wp0"}))
    assert battery_reach(instance, "rexrov1") == best


def _far_tc(images: int, targets: int = 0) -> Mission:
    """One AUV (rate 0.5) by a dock at wp1 with ``images`` image goals west of it, and
    the TC 100 m east: the AUV arrives there with 52.5 at most (from its start), and
    from there no refuel window (the dock's needs 50, the bound is 30) nor any other
    waypoint is within reach.  The last ``targets`` observation points have a
    target goal instead of the image."""
    points = [Waypoint("wp0", 5, 0), Waypoint("wp1", 0, 0), Waypoint("wp2", 100, 0)]
    points += [Waypoint(f"wp{3 + i}", -10 * (i % 3), 10 + 10 * (i // 3)) for i in range(images)]
    return Mission(
        name="far_tc",
        waypoints=tuple(points),
        observation_points=tuple(
            ObservationPoint(f"ob_{i + 1}", f"wp{3 + i}") for i in range(images)
        ),
        docks=(DockingPoint("wp1"),),
        transmission_centre=TransmissionCentre("wp2"),
        auvs=(AUV("rexrov1", "wp0", consumption_rate=0.5, camera="rexrov1_camera"),),
        asv=ASV("wamv1", "wp1"),
        goals=(
            *(
                Goal(GoalKind.IMAGE if i < images - targets else GoalKind.TARGET, f"ob_{i + 1}")
                for i in range(images)
            ),
            Goal(GoalKind.DATA, "wp2"),
        ),
    )


def test_no_refuel_after_a_send_bounds_the_takes_by_the_store() -> None:
    # 6 images, a store of 5: the sixth needs a send first, and after any send
    # the AUV can never refuel (nor reach an observation point) again
    diagnosis = diagnose(compile_instance(_far_tc(6)))
    assert diagnosis.infeasible
    (stores,) = [f for f in diagnosis.findings if f.kind == "stores"]
    assert stores.definite and "at most 5 of the mission's 6 image goals" in stores.message
    result = solve(_far_tc(6), time_limit=1.0, workers=1, check=False)
    assert result.status is Status.INFEASIBLE


def test_a_target_goal_takes_an_image_into_the_bound_of_the_stores() -> None:
    # 4 images and 2 targets: identifying a target stores an image, so the store
    # of 5 needs a send before the sixth take, after which nothing is in reach
    mission = _far_tc(6, targets=2)
    diagnosis = diagnose(compile_instance(mission))
    assert diagnosis.infeasible
    (stores,) = [f for f in diagnosis.findings if f.kind == "stores"]
    assert stores.definite
    assert "at most 5 of the mission's 6 image and target goals" in stores.message
    # 3 images and 2 targets fit the store: planned, and valid
    mission = _far_tc(5, targets=2)
    assert not any(f.kind == "stores" for f in diagnose(compile_instance(mission)).findings)
    result = solve(mission, time_limit=2.0, workers=1, seed=0)
    assert result.status is Status.FEASIBLE and result.plan is not None
    assert_valid_cpfleet(mission, result.plan)


def test_a_store_that_holds_every_take_before_the_send_is_not_bounded() -> None:
    # 5 images fit the store: take them, sail to the TC, send the full store (no
    # refuel needed)
    mission = _far_tc(5)
    assert not any(f.kind == "stores" for f in diagnose(compile_instance(mission)).findings)
    result = solve(mission, time_limit=2.0, workers=1, seed=0)
    assert result.status is Status.FEASIBLE and result.plan is not None
    assert_valid_cpfleet(mission, result.plan)
